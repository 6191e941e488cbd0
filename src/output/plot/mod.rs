//! Charts as SVG and PNG: line charts, scatters and histograms, drawn with `plotters`.
//!
//! The module formats data it is handed; it computes nothing about the valve. A caller builds
//! one of three plain chart descriptions and renders it:
//!
//! ```no_run
//! use bmac::output::plot::{write_chart, Chart, LineChart, RefLine, Series};
//! let travel: Vec<(f64, f64)> = vec![(0.0, 0.0), (1.0, 1.2), (2.0, 3.1)];
//! let chart = LineChart::new("Tip travel", "time (s)", "tip travel (mm)")
//!     .with_series(Series::line("tip travel", travel))
//!     .with_hline(RefLine::new(3.0, "gap 3 mm"))
//!     .with_vline(RefLine::new(1.79, "actuation 1.79 s"));
//! let files = write_chart("plots".as_ref(), "tip_travel", &Chart::Line(chart), false)?;
//! # Ok::<(), bmac::output::plot::PlotError>(())
//! ```
//!
//! - [`LineChart`]: named [`Series`] (line, markers or both; solid or dashed), optional log
//!   axes, vertical and horizontal [`RefLine`]s (e.g. the gap and the actuation time).
//! - [`ScatterChart`]: [`ScatterPoint`]s in a [`Category`] (normal, greyed infeasible,
//!   highlighted selected), each with an optional text label (e.g. a Pareto front).
//! - [`HistogramChart`]: values in equal bins, with vertical marker lines (e.g. percentiles).
//!
//! [`render_svg`] and [`render_png`] return the file contents; [`write_chart`] writes
//! `STEM.svg` and `STEM.png` through [`crate::files::write_atomic`]. Every chart has a title,
//! axis labels (put the unit in them) and a legend in a panel to the right of the plot, so the
//! legend never hides data. Axis ranges are the data's (plus the reference lines) with a 5 %
//! margin, unless the caller fixes them; log axes are widened to whole decades.
//!
//! Degenerate data never panics: non-finite points, and points that are not positive on a
//! log axis, are skipped; a series left empty is dropped from the plot and the legend; a chart
//! with nothing left to draw is [`PlotError::NoData`]; all-equal values get a range around the
//! value.
//!
//! Text: PNG glyphs come only from DejaVu Sans compiled into the binary (the `dejavu` crate),
//! registered once with `plotters`' `ab_glyph` text backend; `plotters` is built without its
//! `ttf` feature, so no system font is ever looked up. SVG files name the family
//! `sans-serif` and leave the glyphs to the viewer.
//!
//! The module is in three parts: the chart descriptions and [`write_chart`] here, `prepare`
//! (validate, drop what cannot be drawn, fix the ranges; no drawing library there) and
//! `render` (drawing with `plotters`, SVG and PNG encoding).

use std::path::{Path, PathBuf};

use crate::files::atomic::WriteError;

mod prepare;
mod render;

pub use render::{render_png, render_svg};

/// Default size of a rendered chart in pixels (width, height); [`write_chart`] uses it.
pub const DEFAULT_SIZE: (u32, u32) = (960, 600);

/// Smallest and largest accepted PNG width or height.
pub const MIN_SIZE: u32 = 240;
/// Largest accepted PNG width or height.
pub const MAX_SIZE: u32 = 8192;

/// Font family name the embedded font is registered under.
pub(super) const FAMILY: &str = "sans-serif";

/// Why a chart was not rendered or written.
#[derive(Debug, thiserror::Error)]
pub enum PlotError {
    /// Nothing to draw: every series is empty after skipping non-finite points (and points that
    /// are not positive on a log axis).
    #[error("chart \"{0}\" has no plottable data (empty, non-finite, or not positive on a log axis)")]
    NoData(String),
    /// The chart description or the requested size is not usable.
    #[error("invalid chart: {0}")]
    Invalid(String),
    /// The embedded font could not be registered.
    #[error("cannot register the embedded font")]
    Font,
    /// The drawing library failed.
    #[error("drawing failed: {0}")]
    Render(String),
    /// PNG encoding failed.
    #[error("PNG encoding failed: {0}")]
    Png(String),
    /// Writing a file failed (or it exists and overwriting was not allowed).
    #[error(transparent)]
    Write(#[from] WriteError),
}

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Rgb(pub u8, pub u8, pub u8);

/// Series colours, in order (the "tab10" palette).
pub const PALETTE: [Rgb; 10] = [
    Rgb(31, 119, 180),
    Rgb(255, 127, 14),
    Rgb(44, 160, 44),
    Rgb(214, 39, 40),
    Rgb(148, 103, 189),
    Rgb(140, 86, 75),
    Rgb(227, 119, 194),
    Rgb(127, 127, 127),
    Rgb(188, 189, 34),
    Rgb(23, 190, 207),
];

/// Reference-line colours, in order (dark, distinct from the series palette's first entries).
pub(super) const REF_PALETTE: [Rgb; 4] = [Rgb(40, 40, 40), Rgb(178, 34, 34), Rgb(46, 139, 87), Rgb(106, 61, 154)];

/// One axis: its label (with the unit, e.g. `"time (s)"`), log or linear, optional fixed range.
#[derive(Debug, Clone, PartialEq)]
pub struct Axis {
    /// Axis description, with the unit.
    pub label: String,
    /// Logarithmic (base 10) axis. Points that are not positive are skipped.
    pub log: bool,
    /// Fixed range `(min, max)`; `None` fits the data with a margin.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    /// A linear axis fitted to the data.
    pub fn new(label: impl Into<String>) -> Self {
        Axis { label: label.into(), log: false, range: None }
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Draw {
    /// Lines between consecutive points.
    Line,
    /// A marker at each point.
    Markers,
    /// Both.
    LineAndMarkers,
}

/// A named series of a line chart.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text.
    pub name: String,
    /// Points `(x, y)`, drawn in the given order.
    pub points: Vec<(f64, f64)>,
    /// Line, markers or both.
    pub draw: Draw,
    /// Dashed line (ignored for markers only).
    pub dashed: bool,
    /// Colour; `None` takes the next one of [`PALETTE`].
    pub colour: Option<Rgb>,
}

impl Series {
    /// A solid line.
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { name: name.into(), points, draw: Draw::Line, dashed: false, colour: None }
    }
    /// Markers only.
    pub fn markers(name: impl Into<String>, points: Vec<(f64, f64)>) -> Self {
        Series { draw: Draw::Markers, ..Series::line(name, points) }
    }
    /// The same series, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }
    /// The same series, drawn as `draw`.
    pub fn drawn(mut self, draw: Draw) -> Self {
        self.draw = draw;
        self
    }
    /// The same series in a fixed colour.
    pub fn coloured(mut self, colour: Rgb) -> Self {
        self.colour = Some(colour);
        self
    }
}

/// A labelled reference line: vertical at `x = value` or horizontal at `y = value`, dashed,
/// listed in the legend.
#[derive(Debug, Clone, PartialEq)]
pub struct RefLine {
    /// Position on its axis.
    pub value: f64,
    /// Legend text (e.g. `"gap 3 mm"`).
    pub label: String,
    /// Colour; `None` takes the next reference colour.
    pub colour: Option<Rgb>,
}

impl RefLine {
    /// A reference line at `value`.
    pub fn new(value: f64, label: impl Into<String>) -> Self {
        RefLine { value, label: label.into(), colour: None }
    }
}

/// A line chart: several named series, reference lines, a legend.
#[derive(Debug, Clone, PartialEq)]
pub struct LineChart {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// Series, drawn in order (later on top).
    pub series: Vec<Series>,
    /// Vertical reference lines (`x = value`).
    pub vlines: Vec<RefLine>,
    /// Horizontal reference lines (`y = value`).
    pub hlines: Vec<RefLine>,
}

impl LineChart {
    /// An empty chart with linear axes.
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        LineChart {
            title: title.into(),
            x: Axis::new(x_label),
            y: Axis::new(y_label),
            series: Vec::new(),
            vlines: Vec::new(),
            hlines: Vec::new(),
        }
    }
    /// Add a series.
    pub fn with_series(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }
    /// Add a vertical reference line.
    pub fn with_vline(mut self, line: RefLine) -> Self {
        self.vlines.push(line);
        self
    }
    /// Add a horizontal reference line.
    pub fn with_hline(mut self, line: RefLine) -> Self {
        self.hlines.push(line);
        self
    }
    /// Logarithmic x axis.
    pub fn log_x(mut self) -> Self {
        self.x.log = true;
        self
    }
    /// Logarithmic y axis.
    pub fn log_y(mut self) -> Self {
        self.y.log = true;
        self
    }
}

/// The category of a scatter point, which sets its look and its legend entry.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// An ordinary point (filled blue circle).
    Normal,
    /// Greyed out (hollow light-grey circle), e.g. an infeasible design.
    Infeasible,
    /// Highlighted (large red circle with a black ring), e.g. the selected design.
    Selected,
}

/// A point of a scatter chart.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterPoint {
    /// Horizontal coordinate.
    pub x: f64,
    /// Vertical coordinate.
    pub y: f64,
    /// Look and legend entry.
    pub category: Category,
    /// Text drawn beside the point.
    pub label: Option<String>,
}

impl ScatterPoint {
    /// A point without a label.
    pub fn new(x: f64, y: f64, category: Category) -> Self {
        ScatterPoint { x, y, category, label: None }
    }
    /// The same point with a label.
    pub fn labelled(mut self, label: impl Into<String>) -> Self {
        self.label = Some(label.into());
        self
    }
}

/// A scatter chart of categorised points.
#[derive(Debug, Clone, PartialEq)]
pub struct ScatterChart {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis.
    pub x: Axis,
    /// Vertical axis.
    pub y: Axis,
    /// The points. Infeasible ones are drawn first, selected ones last.
    pub points: Vec<ScatterPoint>,
    /// Legend text of the categories `[normal, infeasible, selected]`; a category with no
    /// point has no legend entry.
    pub category_labels: [String; 3],
    /// Lines drawn under the points (e.g. the Pareto front through its points), each with a
    /// legend entry; one of fewer than two plottable points is dropped.
    pub lines: Vec<Series>,
}

impl ScatterChart {
    /// An empty scatter with linear axes and the legend texts "designs", "infeasible",
    /// "selected".
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        ScatterChart {
            title: title.into(),
            x: Axis::new(x_label),
            y: Axis::new(y_label),
            points: Vec::new(),
            category_labels: ["designs".into(), "infeasible".into(), "selected".into()],
            lines: Vec::new(),
        }
    }
    /// Add a point.
    pub fn with_point(mut self, point: ScatterPoint) -> Self {
        self.points.push(point);
        self
    }
}

/// A histogram of values in equal bins, with optional vertical marker lines.
#[derive(Debug, Clone, PartialEq)]
pub struct HistogramChart {
    /// Title above the chart.
    pub title: String,
    /// Horizontal axis description, with the unit.
    pub x_label: String,
    /// Vertical axis description (default "count").
    pub y_label: String,
    /// Legend text of the bars.
    pub name: String,
    /// The values; non-finite ones are skipped.
    pub values: Vec<f64>,
    /// Number of equal bins between the smallest and largest value (at least 1).
    pub bins: usize,
    /// Vertical marker lines (e.g. percentiles).
    pub markers: Vec<RefLine>,
}

impl HistogramChart {
    /// A histogram of `values` in `bins` bins, y axis "count".
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        name: impl Into<String>,
        values: Vec<f64>,
        bins: usize,
    ) -> Self {
        HistogramChart {
            title: title.into(),
            x_label: x_label.into(),
            y_label: "count".into(),
            name: name.into(),
            values,
            bins,
            markers: Vec::new(),
        }
    }
    /// Add a vertical marker line.
    pub fn with_marker(mut self, line: RefLine) -> Self {
        self.markers.push(line);
        self
    }
}

/// Any chart this module draws.
#[derive(Debug, Clone, PartialEq)]
pub enum Chart {
    /// A line chart.
    Line(LineChart),
    /// A scatter chart.
    Scatter(ScatterChart),
    /// A histogram.
    Histogram(HistogramChart),
}

impl Chart {
    /// The chart's title.
    pub fn title(&self) -> &str {
        match self {
            Chart::Line(c) => &c.title,
            Chart::Scatter(c) => &c.title,
            Chart::Histogram(c) => &c.title,
        }
    }
}

impl From<LineChart> for Chart {
    fn from(c: LineChart) -> Self {
        Chart::Line(c)
    }
}
impl From<ScatterChart> for Chart {
    fn from(c: ScatterChart) -> Self {
        Chart::Scatter(c)
    }
}
impl From<HistogramChart> for Chart {
    fn from(c: HistogramChart) -> Self {
        Chart::Histogram(c)
    }
}

/// Write `DIR/STEM.svg` and `DIR/STEM.png` (at [`DEFAULT_SIZE`]) atomically; refuses to replace
/// existing files unless `overwrite`. Both are rendered before either is written. Returns the
/// paths written, SVG first.
pub fn write_chart(dir: &Path, stem: &str, chart: &Chart, overwrite: bool) -> Result<Vec<PathBuf>, PlotError> {
    if stem.is_empty() || stem.contains(['/', '\\']) || stem.starts_with('.') {
        return Err(PlotError::Invalid(format!("file stem {stem:?} must be a plain, non-hidden file name")));
    }
    let svg = render_svg(chart)?;
    let png_bytes = render_png(chart, DEFAULT_SIZE.0, DEFAULT_SIZE.1)?;
    let svg_path = dir.join(format!("{stem}.svg"));
    let png_path = dir.join(format!("{stem}.png"));
    if !overwrite {
        for p in [&svg_path, &png_path] {
            if crate::files::occupied(p) {
                return Err(WriteError::Exists(p.clone()).into());
            }
        }
    }
    crate::files::write_atomic(&svg_path, svg.as_bytes(), overwrite)?;
    crate::files::write_atomic(&png_path, &png_bytes, overwrite)?;
    Ok(vec![svg_path, png_path])
}

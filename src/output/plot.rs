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

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use crate::files::atomic::WriteError;

/// Default size of a rendered chart in pixels (width, height); [`write_chart`] uses it.
pub const DEFAULT_SIZE: (u32, u32) = (960, 600);

/// Smallest and largest accepted PNG width or height.
pub const MIN_SIZE: u32 = 240;
/// Largest accepted PNG width or height.
pub const MAX_SIZE: u32 = 8192;

/// Font family name the embedded font is registered under.
const FAMILY: &str = "sans-serif";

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

impl Rgb {
    fn colour(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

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
const REF_PALETTE: [Rgb; 4] = [Rgb(40, 40, 40), Rgb(178, 34, 34), Rgb(46, 139, 87), Rgb(106, 61, 154)];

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

/// The chart as an SVG document of [`DEFAULT_SIZE`].
pub fn render_svg(chart: &Chart) -> Result<String, PlotError> {
    let prepared = prepare(chart)?;
    ensure_font()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, DEFAULT_SIZE).into_drawing_area();
        draw(&root, &prepared)?;
        root.present().map_err(render_err)?;
    }
    Ok(out)
}

/// The chart as a PNG file of `width` × `height` pixels (each in [`MIN_SIZE`]..=[`MAX_SIZE`]).
pub fn render_png(chart: &Chart, width: u32, height: u32) -> Result<Vec<u8>, PlotError> {
    if !(MIN_SIZE..=MAX_SIZE).contains(&width) || !(MIN_SIZE..=MAX_SIZE).contains(&height) {
        return Err(PlotError::Invalid(format!(
            "PNG size {width}x{height} is outside {MIN_SIZE}..={MAX_SIZE} pixels per side"
        )));
    }
    let prepared = prepare(chart)?;
    ensure_font()?;
    let mut rgb = vec![0u8; width as usize * height as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut rgb, (width, height)).into_drawing_area();
        draw(&root, &prepared)?;
        root.present().map_err(render_err)?;
    }
    let mut png_bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(&mut png_bytes, width, height);
        encoder.set_color(png::ColorType::Rgb);
        encoder.set_depth(png::BitDepth::Eight);
        let mut writer = encoder.write_header().map_err(|e| PlotError::Png(e.to_string()))?;
        writer.write_image_data(&rgb).map_err(|e| PlotError::Png(e.to_string()))?;
        writer.finish().map_err(|e| PlotError::Png(e.to_string()))?;
    }
    Ok(png_bytes)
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

// ---------------------------------------------------------------------------------------------
// Preparation: validate, drop what cannot be drawn, fix the ranges. No drawing library here.

/// A legend entry's sample.
#[derive(Debug, Clone, Copy)]
enum Sample {
    Line { dashed: bool, marker: bool },
    Marker,
    Category(Category),
    Bar,
}

#[derive(Debug, Clone)]
struct LegendEntry {
    label: String,
    colour: Rgb,
    sample: Sample,
}

/// Something to draw in data coordinates.
#[derive(Debug, Clone)]
enum Item {
    Series { points: Vec<(f64, f64)>, colour: Rgb, line: bool, dashed: bool, markers: bool },
    VLine { x: f64, colour: Rgb },
    HLine { y: f64, colour: Rgb },
    Scatter { points: Vec<(f64, f64, Option<String>)>, category: Category },
    Bars { bars: Vec<(f64, f64, f64)>, colour: Rgb },
}

#[derive(Debug, Clone)]
struct Prepared {
    title: String,
    x_label: String,
    y_label: String,
    x_log: bool,
    y_log: bool,
    x_range: (f64, f64),
    y_range: (f64, f64),
    items: Vec<Item>,
    legend: Vec<LegendEntry>,
}

impl Prepared {
    /// A chart's drawing plan; the axis ranges fit the `(xs, ys)` values unless an axis fixes its own.
    fn new(
        title: &str,
        (x, y): (&Axis, &Axis),
        (xs, ys): (Vec<f64>, Vec<f64>),
        items: Vec<Item>,
        legend: Vec<LegendEntry>,
    ) -> Result<Self, PlotError> {
        Ok(Prepared {
            title: title.to_string(),
            x_label: x.label.clone(),
            y_label: y.label.clone(),
            x_log: x.log,
            y_log: y.log,
            x_range: fit_range(x.range, x.log, xs.into_iter(), "x")?,
            y_range: fit_range(y.range, y.log, ys.into_iter(), "y")?,
            items,
            legend,
        })
    }
}

fn usable(v: f64, log: bool) -> bool {
    v.is_finite() && (!log || v > 0.0)
}

/// Range of `values` (already filtered) widened by a margin, or fixed by the axis.
fn fit_range(
    axis_range: Option<(f64, f64)>,
    log: bool,
    values: impl Iterator<Item = f64>,
    what: &str,
) -> Result<(f64, f64), PlotError> {
    if let Some((lo, hi)) = axis_range {
        if !(usable(lo, log) && usable(hi, log) && lo < hi) {
            return Err(PlotError::Invalid(format!(
                "fixed {what} range ({lo}, {hi}) must be finite, increasing{}",
                if log { " and positive on a log axis" } else { "" }
            )));
        }
        return Ok((lo, hi));
    }
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return Err(PlotError::Invalid(format!("no {what} values")));
    }
    if log {
        let (mut a, mut b) = (lo.log10(), hi.log10());
        if b - a < 1e-12 {
            a -= 0.5;
            b += 0.5;
        }
        let m = 0.05 * (b - a);
        let (a, b) = (a - m, b + m);
        // Labelled ticks sit on whole decades: with fewer than two inside, widen to decades.
        let (a, b) = if b.floor() - a.ceil() >= 1.0 { (a, b) } else { (a.floor(), b.ceil()) };
        Ok((10f64.powf(a), 10f64.powf(b)))
    } else {
        let span = hi - lo;
        let scale = lo.abs().max(hi.abs());
        if span <= 1e-12 * scale || span == 0.0 {
            let half = if scale > 0.0 { 0.05 * scale } else { 1.0 };
            return Ok((lo - half, hi + half));
        }
        let m = 0.05 * span;
        Ok((lo - m, hi + m))
    }
}

fn prepare(chart: &Chart) -> Result<Prepared, PlotError> {
    match chart {
        Chart::Line(c) => prepare_line(c),
        Chart::Scatter(c) => prepare_scatter(c),
        Chart::Histogram(c) => prepare_histogram(c),
    }
}

fn prepare_line(c: &LineChart) -> Result<Prepared, PlotError> {
    let (xl, yl) = (c.x.log, c.y.log);
    let mut items = Vec::new();
    let mut legend = Vec::new();
    let mut xs = Vec::new();
    let mut ys = Vec::new();
    let mut palette = PALETTE.iter().cycle();
    for s in &c.series {
        let colour = s.colour.unwrap_or_else(|| *palette.next().expect("cycle"));
        let points: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|&(x, y)| usable(x, xl) && usable(y, yl)).collect();
        if points.is_empty() {
            continue;
        }
        xs.extend(points.iter().map(|p| p.0));
        ys.extend(points.iter().map(|p| p.1));
        // A single point cannot show as a line: give it a marker.
        let line = s.draw != Draw::Markers && points.len() > 1;
        let markers = s.draw != Draw::Line || points.len() == 1;
        legend.push(LegendEntry {
            label: s.name.clone(),
            colour,
            sample: if line { Sample::Line { dashed: s.dashed, marker: markers } } else { Sample::Marker },
        });
        items.push(Item::Series { points, colour, line, dashed: s.dashed, markers });
    }
    if items.is_empty() {
        return Err(PlotError::NoData(c.title.clone()));
    }
    reference_lines(c, &mut items, &mut legend, &mut xs, &mut ys);
    Prepared::new(&c.title, (&c.x, &c.y), (xs, ys), items, legend)
}

/// The chart's vertical and horizontal reference lines, dashed, each with a legend entry; the
/// values join the points that set the axis ranges.
fn reference_lines(
    c: &LineChart,
    items: &mut Vec<Item>,
    legend: &mut Vec<LegendEntry>,
    xs: &mut Vec<f64>,
    ys: &mut Vec<f64>,
) {
    let mut refs = REF_PALETTE.iter().cycle();
    let lines = c.vlines.iter().map(|v| (v, true)).chain(c.hlines.iter().map(|h| (h, false)));
    for (r, vertical) in lines {
        let colour = r.colour.unwrap_or_else(|| *refs.next().expect("cycle"));
        if !usable(r.value, if vertical { c.x.log } else { c.y.log }) {
            continue;
        }
        if vertical {
            xs.push(r.value);
            items.push(Item::VLine { x: r.value, colour });
        } else {
            ys.push(r.value);
            items.push(Item::HLine { y: r.value, colour });
        }
        let sample = Sample::Line { dashed: true, marker: false };
        legend.push(LegendEntry { label: r.label.clone(), colour, sample });
    }
}

fn prepare_scatter(c: &ScatterChart) -> Result<Prepared, PlotError> {
    let (xl, yl) = (c.x.log, c.y.log);
    let mut items = Vec::new();
    let mut legend = Vec::new();
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for s in &c.lines {
        let points: Vec<(f64, f64)> =
            s.points.iter().copied().filter(|&(x, y)| usable(x, xl) && usable(y, yl)).collect();
        if points.len() < 2 {
            continue;
        }
        xs.extend(points.iter().map(|p| p.0));
        ys.extend(points.iter().map(|p| p.1));
        let colour = s.colour.unwrap_or(PALETTE[0]);
        items.push(Item::Series { points, colour, line: true, dashed: s.dashed, markers: false });
        legend.push(LegendEntry {
            label: s.name.clone(),
            colour,
            sample: Sample::Line { dashed: s.dashed, marker: false },
        });
    }
    for category in [Category::Infeasible, Category::Normal, Category::Selected] {
        let points: Vec<(f64, f64, Option<String>)> = c
            .points
            .iter()
            .filter(|p| p.category == category && usable(p.x, xl) && usable(p.y, yl))
            .map(|p| (p.x, p.y, p.label.clone()))
            .collect();
        if points.is_empty() {
            continue;
        }
        xs.extend(points.iter().map(|p| p.0));
        ys.extend(points.iter().map(|p| p.1));
        let label_index = match category {
            Category::Normal => 0,
            Category::Infeasible => 1,
            Category::Selected => 2,
        };
        items.push(Item::Scatter { points, category });
        legend.push(LegendEntry {
            label: c.category_labels[label_index].clone(),
            colour: category_colour(category),
            sample: Sample::Category(category),
        });
    }
    if !items.iter().any(|i| matches!(i, Item::Scatter { .. })) {
        return Err(PlotError::NoData(c.title.clone()));
    }
    // Legend order: normal, infeasible, then the lines and selected.
    legend.sort_by_key(|e| match e.sample {
        Sample::Category(Category::Normal) => 0,
        Sample::Category(Category::Infeasible) => 1,
        _ => 2,
    });
    Prepared::new(&c.title, (&c.x, &c.y), (xs, ys), items, legend)
}

fn prepare_histogram(c: &HistogramChart) -> Result<Prepared, PlotError> {
    if c.bins == 0 || c.bins > 10_000 {
        return Err(PlotError::Invalid(format!("histogram \"{}\" needs 1..=10000 bins, not {}", c.title, c.bins)));
    }
    let values: Vec<f64> = c.values.iter().copied().filter(|v| v.is_finite()).collect();
    if values.is_empty() {
        return Err(PlotError::NoData(c.title.clone()));
    }
    let lo = values.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = values.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let scale = lo.abs().max(hi.abs());
    let (edge_lo, width, bins) = if hi - lo <= 1e-12 * scale || hi == lo {
        // All equal: one bar centred on the value.
        let w = if scale > 0.0 { 0.1 * scale } else { 1.0 };
        (lo - 0.5 * w, w, 1)
    } else {
        (lo, (hi - lo) / c.bins as f64, c.bins)
    };
    let mut counts = vec![0u64; bins];
    for v in &values {
        let k = (((v - edge_lo) / width).floor().max(0.0) as usize).min(bins - 1);
        counts[k] += 1;
    }
    let colour = PALETTE[0];
    let bars: Vec<(f64, f64, f64)> = counts
        .iter()
        .enumerate()
        .filter(|(_, &n)| n > 0)
        .map(|(k, &n)| (edge_lo + k as f64 * width, edge_lo + (k + 1) as f64 * width, n as f64))
        .collect();
    let max_count = counts.iter().copied().max().unwrap_or(1) as f64;
    let mut items = vec![Item::Bars { bars, colour }];
    let mut legend = vec![LegendEntry { label: c.name.clone(), colour, sample: Sample::Bar }];
    let mut xs = vec![edge_lo, edge_lo + bins as f64 * width];
    let mut refs = REF_PALETTE.iter().cycle();
    for m in &c.markers {
        let colour = m.colour.unwrap_or_else(|| *refs.next().expect("cycle"));
        if m.value.is_finite() {
            xs.push(m.value);
            items.push(Item::VLine { x: m.value, colour });
            legend.push(LegendEntry {
                label: m.label.clone(),
                colour,
                sample: Sample::Line { dashed: true, marker: false },
            });
        }
    }
    let x_range = fit_range(None, false, xs.into_iter(), "x")?;
    Ok(Prepared {
        title: c.title.clone(),
        x_label: c.x_label.clone(),
        y_label: c.y_label.clone(),
        x_log: false,
        y_log: false,
        x_range,
        y_range: (0.0, max_count * 1.08),
        items,
        legend,
    })
}

fn category_colour(c: Category) -> Rgb {
    match c {
        Category::Normal => PALETTE[0],
        Category::Infeasible => Rgb(170, 170, 170),
        Category::Selected => Rgb(214, 39, 40),
    }
}

// ---------------------------------------------------------------------------------------------
// Drawing.

fn ensure_font() -> Result<(), PlotError> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FAMILY, FontStyle::Normal, dejavu::sans::regular()).is_ok()
            && plotters::style::register_font(FAMILY, FontStyle::Bold, dejavu::sans::bold()).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(PlotError::Font)
    }
}

fn render_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Render(e.to_string())
}

/// Sizes in pixels for a drawing area, scaled from a 960 × 600 design.
#[derive(Debug, Clone, Copy)]
struct Metrics {
    title: f64,
    desc: f64,
    tick: f64,
    legend: f64,
    line: u32,
    marker: i32,
    pad: i32,
}

impl Metrics {
    fn for_size(w: u32, h: u32) -> Self {
        let s = (w as f64 / 960.0).min(h as f64 / 600.0).clamp(0.3, 8.0);
        Metrics {
            title: 26.0 * s,
            desc: 19.0 * s,
            tick: 15.0 * s,
            legend: 16.0 * s,
            line: (2.0 * s).round().max(1.0) as u32,
            marker: (4.0 * s).round().max(2.0) as i32,
            pad: (10.0 * s).round().max(3.0) as i32,
        }
    }
}

/// Tick label text for a value on an axis spanning `span` with about `n` labels.
fn tick_formatter(range: (f64, f64), log: bool, n: usize) -> impl Fn(&f64) -> String {
    let span = (range.1 - range.0).abs();
    let magnitude = range.0.abs().max(range.1.abs());
    let step = span / n.max(1) as f64;
    move |v: &f64| {
        let v = *v;
        if log {
            return general(v);
        }
        if v.abs() < step * 1e-6 {
            return "0".into();
        }
        if !(1e-3..1e5).contains(&magnitude) {
            let digits = (magnitude.log10().floor() - step.log10().floor()).clamp(0.0, 6.0) as usize;
            return trim_exp(&format!("{:.*e}", digits, v));
        }
        let decimals = (-(step.log10().floor())).clamp(0.0, 9.0) as usize;
        format!("{:.*}", decimals, v)
    }
}

/// A compact general format with up to 3 significant digits (log-axis ticks).
fn general(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if (1e-3..1e5).contains(&a) {
        let decimals = (2.0 - a.log10().floor()).max(0.0) as usize;
        let s = format!("{:.*}", decimals, v);
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        trim_exp(&format!("{:.2e}", v))
    }
}

/// `1.50e-5` → `1.5e-5`, `1.00e3` → `1e3`.
fn trim_exp(s: &str) -> String {
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => format!("{}e{}", m.trim_end_matches('0').trim_end_matches('.'), e),
        _ => s.to_string(),
    }
}

fn text_width<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, text: &str, size: f64) -> Result<u32, PlotError> {
    let style = (FAMILY, size).into_text_style(area);
    area.estimate_text_size(text, &style).map(|(w, _)| w).map_err(render_err)
}

/// Ellipsise `text` to fit in `max_w` pixels.
fn fit_text<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    text: &str,
    size: f64,
    max_w: u32,
) -> Result<String, PlotError> {
    if text_width(area, text, size)? <= max_w {
        return Ok(text.to_string());
    }
    let chars: Vec<char> = text.chars().collect();
    let mut n = chars.len();
    while n > 0 {
        n -= 1;
        let candidate: String = chars[..n].iter().collect::<String>() + "…";
        if text_width(area, &candidate, size)? <= max_w {
            return Ok(candidate);
        }
    }
    Ok("…".into())
}

fn draw<DB: DrawingBackend>(root: &DrawingArea<DB, Shift>, p: &Prepared) -> Result<(), PlotError> {
    root.fill(&WHITE).map_err(render_err)?;
    let (w, h) = root.dim_in_pixel();
    let m = Metrics::for_size(w, h);
    let title_font = (FAMILY, m.title).into_font().style(FontStyle::Bold);
    let title = fit_text(root, &p.title, m.title, w.saturating_sub(2 * m.pad as u32))?;
    let body = root.titled(&title, title_font).map_err(render_err)?;

    // Legend panel on the right, as wide as its longest entry (at most 40 % of the width).
    let sample_w = (m.legend * 2.2) as i32;
    let max_panel = (w as f64 * 0.4) as u32;
    let mut text_w = 0;
    for e in &p.legend {
        text_w = text_w.max(text_width(&body, &e.label, m.legend)?);
    }
    let panel_w = (text_w + sample_w as u32 + 4 * m.pad as u32).min(max_panel);
    let (plot_area, legend_area) = body.split_horizontally(w - panel_w);

    let n_labels = 8;
    let x_fmt = tick_formatter(p.x_range, p.x_log, n_labels);
    let y_fmt = tick_formatter(p.y_range, p.y_log, n_labels);
    // Label areas sized from the widest tick label the axis can show.
    let mut y_tick_w = 0;
    for k in 0..=16 {
        let v = if p.y_log {
            p.y_range.0 * (p.y_range.1 / p.y_range.0).powf(k as f64 / 16.0)
        } else {
            p.y_range.0 + (p.y_range.1 - p.y_range.0) * k as f64 / 16.0
        };
        y_tick_w = y_tick_w.max(text_width(&plot_area, &y_fmt(&v), m.tick)?);
    }
    let y_area = y_tick_w as f64 + m.desc * 1.6 + 2.0 * m.pad as f64;
    let x_area = m.tick * 1.3 + m.desc * 1.4 + m.pad as f64 / 2.0;

    let frame = Frame { p, m, x_fmt: &x_fmt, y_fmt: &y_fmt, x_area, y_area, n_labels };
    match (p.x_log, p.y_log) {
        (false, false) => frame.plot(&plot_area, lin(p.x_range), lin(p.y_range))?,
        (true, false) => frame.plot(&plot_area, (p.x_range.0..p.x_range.1).log_scale(), lin(p.y_range))?,
        (false, true) => frame.plot(&plot_area, lin(p.x_range), (p.y_range.0..p.y_range.1).log_scale())?,
        (true, true) => {
            frame.plot(&plot_area, (p.x_range.0..p.x_range.1).log_scale(), (p.y_range.0..p.y_range.1).log_scale())?
        }
    }
    draw_legend(&legend_area, p, m, sample_w, panel_w)?;
    Ok(())
}

fn lin(r: (f64, f64)) -> RangedCoordf64 {
    (r.0..r.1).into()
}

struct Frame<'a> {
    p: &'a Prepared,
    m: Metrics,
    x_fmt: &'a dyn Fn(&f64) -> String,
    y_fmt: &'a dyn Fn(&f64) -> String,
    x_area: f64,
    y_area: f64,
    n_labels: usize,
}

impl Frame<'_> {
    fn plot<DB, X, Y>(&self, area: &DrawingArea<DB, Shift>, x: X, y: Y) -> Result<(), PlotError>
    where
        DB: DrawingBackend,
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let (p, m) = (self.p, self.m);
        let mut chart = ChartBuilder::on(area)
            .margin_top(m.pad)
            .margin_right(m.pad)
            .margin_left(m.pad / 2)
            .x_label_area_size(self.x_area as i32)
            .y_label_area_size(self.y_area as i32)
            .build_cartesian_2d(x, y)
            .map_err(render_err)?;
        chart
            .configure_mesh()
            .x_labels(self.n_labels)
            .y_labels(self.n_labels)
            .x_label_formatter(self.x_fmt)
            .y_label_formatter(self.y_fmt)
            .x_desc(p.x_label.as_str())
            .y_desc(p.y_label.as_str())
            .label_style((FAMILY, m.tick))
            .axis_desc_style((FAMILY, m.desc))
            .bold_line_style(BLACK.mix(0.12))
            .light_line_style(BLACK.mix(0.04))
            .axis_style(BLACK.stroke_width(1))
            .draw()
            .map_err(render_err)?;

        for item in &p.items {
            self.draw_item(&mut chart, item)?;
        }
        Ok(())
    }

    fn draw_item<DB, CT>(&self, chart: &mut ChartContext<DB, CT>, item: &Item) -> Result<(), PlotError>
    where
        DB: DrawingBackend,
        CT: CoordTranslate<From = (f64, f64)>,
    {
        let (p, m) = (self.p, self.m);
        let ((x0, x1), (y0, y1)) = (p.x_range, p.y_range);
        let dash = (m.line as f64 * 4.0).max(4.0) as u32;
        let gap = (m.line as f64 * 3.0).max(3.0) as u32;
        match item {
            Item::Series { points, colour, line, dashed, markers } => {
                let style = colour.colour().stroke_width(m.line);
                if *line && *dashed {
                    chart
                        .draw_series(DashedLineSeries::new(points.iter().copied(), dash, gap, style))
                        .map_err(render_err)?;
                } else if *line {
                    chart.draw_series(LineSeries::new(points.iter().copied(), style)).map_err(render_err)?;
                }
                if *markers {
                    let filled = colour.colour().filled();
                    chart
                        .draw_series(points.iter().map(|&pt| Circle::new(pt, m.marker, filled)))
                        .map_err(render_err)?;
                }
            }
            Item::VLine { x, colour } => {
                let style = colour.colour().stroke_width(m.line);
                chart
                    .draw_series(DashedLineSeries::new([(*x, y0), (*x, y1)], dash * 2, gap, style))
                    .map_err(render_err)?;
            }
            Item::HLine { y, colour } => {
                let style = colour.colour().stroke_width(m.line);
                chart
                    .draw_series(DashedLineSeries::new([(x0, *y), (x1, *y)], dash * 2, gap, style))
                    .map_err(render_err)?;
            }
            Item::Scatter { points, category } => {
                self.draw_scatter_points(chart, points, *category)?;
                self.draw_point_labels(chart, points)?;
            }
            Item::Bars { bars, colour } => {
                let fill = colour.colour().mix(0.55).filled();
                let edge = colour.colour().stroke_width(1);
                let rect = |&(a, b, n): &(f64, f64, f64), s: ShapeStyle| Rectangle::new([(a, 0.0), (b, n)], s);
                chart.draw_series(bars.iter().map(|bar| rect(bar, fill))).map_err(render_err)?;
                chart.draw_series(bars.iter().map(|bar| rect(bar, edge))).map_err(render_err)?;
            }
        }
        Ok(())
    }

    /// Normal points filled, infeasible ones hollow, selected ones large with a black ring.
    fn draw_scatter_points<DB, CT>(
        &self,
        chart: &mut ChartContext<DB, CT>,
        points: &[(f64, f64, Option<String>)],
        category: Category,
    ) -> Result<(), PlotError>
    where
        DB: DrawingBackend,
        CT: CoordTranslate<From = (f64, f64)>,
    {
        let m = self.m;
        let c = category_colour(category).colour();
        let (radius, style) = match category {
            Category::Normal => (m.marker, c.filled()),
            Category::Infeasible => (m.marker, c.stroke_width(m.line)),
            Category::Selected => (m.marker * 2, c.filled()),
        };
        chart.draw_series(points.iter().map(|pt| Circle::new((pt.0, pt.1), radius, style))).map_err(render_err)?;
        if category == Category::Selected {
            let ring = BLACK.stroke_width(m.line);
            chart.draw_series(points.iter().map(|pt| Circle::new((pt.0, pt.1), radius, ring))).map_err(render_err)?;
        }
        Ok(())
    }

    /// Labels beside their points, to the left in the right quarter of the plot.
    fn draw_point_labels<DB, CT>(
        &self,
        chart: &mut ChartContext<DB, CT>,
        points: &[(f64, f64, Option<String>)],
    ) -> Result<(), PlotError>
    where
        DB: DrawingBackend,
        CT: CoordTranslate<From = (f64, f64)>,
    {
        let (p, m) = (self.p, self.m);
        let (x0, x1) = p.x_range;
        let font = (FAMILY, m.tick).into_font().color(&BLACK.mix(0.85));
        let right_quarter =
            |x: f64| if p.x_log { (x / x0).ln() > 0.75 * (x1 / x0).ln() } else { x > x0 + 0.75 * (x1 - x0) };
        let offset = m.marker * 2 + m.pad / 2;
        for (px, py, label) in points {
            if let Some(text) = label {
                let left = right_quarter(*px);
                let style = font.clone().pos(Pos::new(if left { HPos::Right } else { HPos::Left }, VPos::Bottom));
                let dx = if left { -offset } else { offset };
                let element = EmptyElement::at((*px, *py)) + Text::new(text.clone(), (dx, -offset / 2), style);
                chart.draw_series(std::iter::once(element)).map_err(render_err)?;
            }
        }
        Ok(())
    }
}

fn draw_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    p: &Prepared,
    m: Metrics,
    sample_w: i32,
    panel_w: u32,
) -> Result<(), PlotError> {
    let row = (m.legend * 1.6) as i32;
    let top = m.pad * 2;
    let x_sample = m.pad;
    let x_text = x_sample + sample_w + m.pad;
    let max_text = (panel_w as i32 - x_text - m.pad).max(10) as u32;
    let n = p.legend.len() as i32;
    // A light frame around the entries.
    area.draw(&Rectangle::new(
        [(m.pad / 2, top - row / 2), (panel_w as i32 - m.pad / 2, top + n * row - row / 2)],
        BLACK.mix(0.25).stroke_width(1),
    ))
    .map_err(render_err)?;
    for (i, e) in p.legend.iter().enumerate() {
        let yc = top + i as i32 * row;
        draw_sample(area, e, m, (x_sample, x_sample + sample_w), yc)?;
        let label = fit_text(area, &e.label, m.legend, max_text)?;
        let style = (FAMILY, m.legend).into_font().color(&BLACK).pos(Pos::new(HPos::Left, VPos::Center));
        area.draw(&Text::new(label, (x_text, yc), style)).map_err(render_err)?;
    }
    Ok(())
}

/// The legend sample of entry `e` between x = `sx0` and `sx1` at height `yc`.
fn draw_sample<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    e: &LegendEntry,
    m: Metrics,
    (sx0, sx1): (i32, i32),
    yc: i32,
) -> Result<(), PlotError> {
    let c = e.colour.colour();
    let dash = (m.line as i32 * 4).max(4);
    match e.sample {
        Sample::Line { dashed, marker } => {
            let style = c.stroke_width(m.line);
            if dashed {
                let mut x = sx0;
                while x < sx1 {
                    let xe = (x + dash).min(sx1);
                    area.draw(&PathElement::new(vec![(x, yc), (xe, yc)], style)).map_err(render_err)?;
                    x += dash * 2 - dash / 4;
                }
            } else {
                area.draw(&PathElement::new(vec![(sx0, yc), (sx1, yc)], style)).map_err(render_err)?;
            }
            if marker {
                area.draw(&Circle::new(((sx0 + sx1) / 2, yc), m.marker, c.filled())).map_err(render_err)?;
            }
        }
        Sample::Marker => {
            area.draw(&Circle::new(((sx0 + sx1) / 2, yc), m.marker, c.filled())).map_err(render_err)?;
        }
        Sample::Category(cat) => {
            let centre = ((sx0 + sx1) / 2, yc);
            match cat {
                Category::Normal => area.draw(&Circle::new(centre, m.marker, c.filled())),
                Category::Infeasible => area.draw(&Circle::new(centre, m.marker, c.stroke_width(m.line))),
                Category::Selected => area
                    .draw(&Circle::new(centre, m.marker * 2, c.filled()))
                    .and_then(|_| area.draw(&Circle::new(centre, m.marker * 2, BLACK.stroke_width(m.line)))),
            }
            .map_err(render_err)?;
        }
        Sample::Bar => {
            let hh = (m.legend * 0.45) as i32;
            area.draw(&Rectangle::new([(sx0, yc - hh), (sx1, yc + hh)], c.mix(0.55).filled())).map_err(render_err)?;
            area.draw(&Rectangle::new([(sx0, yc - hh), (sx1, yc + hh)], c.stroke_width(1))).map_err(render_err)?;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_labels_are_tidy() {
        let f = tick_formatter((0.0, 10.0), false, 8);
        assert_eq!(f(&2.0), "2");
        let f = tick_formatter((0.0, 0.3), false, 8);
        assert_eq!(f(&0.05), "0.05");
        let f = tick_formatter((0.0, 3e-5), false, 8);
        assert_eq!(f(&1.5e-5), "1.5e-5");
        assert_eq!(f(&0.0), "0");
        assert_eq!(general(0.001), "0.001");
        assert_eq!(general(200.0), "200");
        assert_eq!(general(1e-6), "1e-6");
        assert_eq!(general(2.5e7), "2.5e7");
    }

    #[test]
    fn ranges_get_margins_and_degenerate_ranges_a_width() {
        let (a, b) = fit_range(None, false, [0.0, 10.0].into_iter(), "x").unwrap();
        assert!(a < 0.0 && b > 10.0 && a > -1.0 && b < 11.0);
        let (a, b) = fit_range(None, false, [5.0, 5.0].into_iter(), "x").unwrap();
        assert!(a < 5.0 && b > 5.0);
        let (a, b) = fit_range(None, false, [0.0].into_iter(), "x").unwrap();
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = fit_range(None, true, [2.0, 8.0].into_iter(), "x").unwrap();
        assert_eq!((a, b), (1.0, 10.0));
        let (a, b) = fit_range(None, true, [1.0, 1.0].into_iter(), "x").unwrap();
        assert!(a < 1.0 && b > 1.0);
        assert!(fit_range(Some((1.0, 1.0)), false, std::iter::empty(), "x").is_err());
        assert!(fit_range(Some((0.0, 1.0)), true, std::iter::empty(), "x").is_err());
    }
}

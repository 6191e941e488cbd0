//! Rendering: a prepared chart drawn with `plotters` into SVG text or an RGB bitmap encoded as
//! PNG, text in the embedded font only.

use std::sync::OnceLock;

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use plotters::style::FontStyle;

use super::prepare::{category_colour, prepare, Item, LegendEntry, Prepared, Sample};
use super::{Category, Chart, PlotError, Rgb, DEFAULT_SIZE, FAMILY, MAX_SIZE, MIN_SIZE};

impl Rgb {
    fn colour(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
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
}

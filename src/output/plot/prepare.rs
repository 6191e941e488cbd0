//! Preparation: validate a chart description, drop what cannot be drawn, fix the ranges. No
//! drawing library here; [`super::render`] draws what this gives.

use super::{
    Axis, Category, Chart, Draw, HistogramChart, LineChart, PlotError, Rgb, ScatterChart, PALETTE, REF_PALETTE,
};

/// A legend entry's sample.
#[derive(Debug, Clone, Copy)]
pub(super) enum Sample {
    Line { dashed: bool, marker: bool },
    Marker,
    Category(Category),
    Bar,
}

#[derive(Debug, Clone)]
pub(super) struct LegendEntry {
    pub(super) label: String,
    pub(super) colour: Rgb,
    pub(super) sample: Sample,
}

/// Something to draw in data coordinates.
#[derive(Debug, Clone)]
pub(super) enum Item {
    Series { points: Vec<(f64, f64)>, colour: Rgb, line: bool, dashed: bool, markers: bool },
    VLine { x: f64, colour: Rgb },
    HLine { y: f64, colour: Rgb },
    Scatter { points: Vec<(f64, f64, Option<String>)>, category: Category },
    Bars { bars: Vec<(f64, f64, f64)>, colour: Rgb },
}

#[derive(Debug, Clone)]
pub(super) struct Prepared {
    pub(super) title: String,
    pub(super) x_label: String,
    pub(super) y_label: String,
    pub(super) x_log: bool,
    pub(super) y_log: bool,
    pub(super) x_range: (f64, f64),
    pub(super) y_range: (f64, f64),
    pub(super) items: Vec<Item>,
    pub(super) legend: Vec<LegendEntry>,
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

pub(super) fn prepare(chart: &Chart) -> Result<Prepared, PlotError> {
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

pub(super) fn category_colour(c: Category) -> Rgb {
    match c {
        Category::Normal => PALETTE[0],
        Category::Infeasible => Rgb(170, 170, 170),
        Category::Selected => Rgb(214, 39, 40),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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

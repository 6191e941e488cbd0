//! The plots of one run (`bmac run --plot DIR`), as SVG and PNG through [`crate::output::plot`]:
//!
//! | file stem | what |
//! |---|---|
//! | `tip_travel` | tip travel against time, the gap line, the actuation time marked |
//! | `front` | the front position along the path against time, with the Lucas–Washburn curve |
//! | `shapes` | the strip's centreline (x against z) at several times, equal axis scales, the gap line |
//! | `saturation` | the paper's saturation along the path at several times |
//!
//! Formatting only: every curve is data handed in ([`RunPlotData`]), converted to millimetres
//! and labelled; nothing about the valve is computed here.

use std::path::{Path, PathBuf};

use crate::flow::hsmac::FlowSnapshot;
use crate::output::plot::{write_chart, Chart, Draw, LineChart, PlotError, RefLine, Rgb, Series};
use crate::sim::frames::StripFrame;
use crate::sim::SeriesRow;

/// File stems of the charts [`write_run_plots`] writes (each as `.svg` and `.png`).
pub const PLOT_STEMS: [&str; 4] = ["tip_travel", "front", "shapes", "saturation"];

/// The shape chart's plot area at the default 960 × 600 chart, for equal axis scales: the plot
/// module puts the legend in a panel on the right as wide as its longest entry (about 6.8 px
/// a character plus 75 px, at most 40 % of the width), and the y tick labels, margins, title
/// and x labels take about 80 px across and 93 px down (measured on the rendered PNGs).
fn shape_plot_aspect(longest_label: usize) -> f64 {
    let panel = (6.8 * longest_label as f64 + 75.0).min(0.4 * 960.0);
    (960.0 - panel - 80.0) / (600.0 - 93.0)
}

/// Everything the run's plots show. Lengths in metres and times in seconds (plotted in mm and s).
#[derive(Debug, Clone)]
pub struct RunPlotData<'a> {
    /// The design's name, in the titles.
    pub design: &'a str,
    /// Time series of the run (tip travel, front), in time order.
    pub series: &'a [SeriesRow],
    /// The reference front positions `(time, position along the path)`, e.g. the exact
    /// Lucas–Washburn front.
    pub reference_front: &'a [(f64, f64)],
    /// Legend name of the run's front model, e.g. "HSMAC".
    pub front_model: &'a str,
    /// Legend name of the reference front.
    pub reference_name: &'a str,
    /// Frames for the shape chart, in time order.
    pub frames: &'a [&'a StripFrame],
    /// Flow fields for the saturation chart, in time order.
    pub fields: &'a [FlowSnapshot],
    /// The valve's gap (the travel of the tip's facing corner that closes it), m.
    pub gap: f64,
    /// Height of the pad's near face above the flat strip's mid-plane, m (the gap above the
    /// facing surface).
    pub pad_height: f64,
    /// Actuation time, s, if the valve closes.
    pub actuation_time: Option<f64>,
    /// Where the strip starts along the path (the delay channel's length), m.
    pub strip_start: f64,
    /// Path length (channel and strip), m.
    pub path_length: f64,
    /// Time range of the time charts, s (the data's range if `None`).
    pub time_range: Option<(f64, f64)>,
}

/// A time, s, with three significant digits for labels.
pub fn fmt_seconds(t: f64) -> String {
    let a = t.abs();
    let s = if a == 0.0 {
        "0".to_string()
    } else if a >= 100.0 {
        format!("{t:.0}")
    } else if a >= 10.0 {
        format!("{t:.1}")
    } else if a >= 1.0 {
        format!("{t:.2}")
    } else if a >= 0.01 {
        format!("{t:.3}")
    } else {
        format!("{t:.2e}")
    };
    format!("{s} s")
}

/// A length, m, in mm with up to three decimals, trailing zeros dropped.
fn fmt_mm(v: f64) -> String {
    let s = format!("{:.3}", v * 1e3);
    let s = s.trim_end_matches('0').trim_end_matches('.');
    format!("{s} mm")
}

fn in_range(t: f64, range: Option<(f64, f64)>) -> bool {
    range.is_none_or(|(a, b)| t >= a && t <= b)
}

fn with_time_range(mut chart: LineChart, range: Option<(f64, f64)>) -> LineChart {
    chart.x.range = range;
    chart
}

/// The travel's approach to its maximum: the first time the tip travel reaches this fraction
/// of its largest value in the plotted series.
const APPROACH: f64 = 0.99;
/// Events closer to the start than this fraction of the time axis get a log time axis.
const SQUASHED: f64 = 0.1;

/// The time axis of the tip travel: from 0 to 1.25 × the later of the actuation and the
/// travel's approach to its maximum (within the data's range), so that both events are framed;
/// a log axis over the same end, from a twentieth of the earliest event (or the first sample),
/// when the earliest event would sit in the first tenth of a linear axis. Returns
/// `(range, log)`.
fn travel_axis(d: &RunPlotData, travel: &[(f64, f64)]) -> (Option<(f64, f64)>, bool) {
    let largest = travel.iter().map(|p| p.1).fold(f64::NEG_INFINITY, f64::max);
    let approach = travel.iter().find(|p| largest > 0.0 && p.1 >= APPROACH * largest).map(|p| p.0);
    let events: Vec<f64> = d.actuation_time.into_iter().chain(approach).filter(|t| *t > 0.0).collect();
    let (Some(first), Some(last)) = (events.iter().copied().reduce(f64::min), events.iter().copied().reduce(f64::max))
    else {
        return (d.time_range, false);
    };
    let data_end = d.time_range.map_or(f64::INFINITY, |r| r.1);
    let end = (1.25 * last).min(data_end);
    if first >= SQUASHED * end {
        return (Some((0.0, end)), false);
    }
    let first_sample = travel.iter().map(|p| p.0).find(|t| *t > 0.0).unwrap_or(first);
    (Some(((first / 20.0).max(first_sample), end)), true)
}

/// Tip travel against time, with the gap and the actuation time, on a time axis that frames the
/// actuation and the travel's approach to its maximum ([`travel_axis`]).
pub fn tip_travel_chart(d: &RunPlotData) -> LineChart {
    let travel: Vec<(f64, f64)> =
        d.series.iter().filter(|r| in_range(r.time, d.time_range)).map(|r| (r.time, r.tip_travel * 1e3)).collect();
    let (range, log) = travel_axis(d, &travel);
    let title = match d.actuation_time {
        Some(t) => format!("{}: tip travel (closes at {})", d.design, fmt_seconds(t)),
        None => format!("{}: tip travel (does not close)", d.design),
    };
    let mut chart = LineChart::new(title, "time (s)", "tip travel toward the tape side (mm)")
        .with_series(Series::line("tip travel (facing corner)", travel))
        .with_hline(RefLine::new(d.gap * 1e3, format!("gap {}", fmt_mm(d.gap))));
    if let Some(t) = d.actuation_time {
        chart = chart
            .with_series(Series::markers("tip reaches the gap", vec![(t, d.gap * 1e3)]).coloured(Rgb(214, 39, 40)))
            .with_vline(RefLine::new(t, format!("actuation {}", fmt_seconds(t))));
    }
    if log {
        chart = chart.log_x();
        chart.x.label = "time (s, log scale)".into();
    }
    with_time_range(chart, range)
}

/// Front position along the path against time, with the reference (Lucas–Washburn) curve.
pub fn front_chart(d: &RunPlotData) -> LineChart {
    let front: Vec<(f64, f64)> =
        d.series.iter().filter(|r| in_range(r.time, d.time_range)).map(|r| (r.time, r.front_position * 1e3)).collect();
    let reference: Vec<(f64, f64)> =
        d.reference_front.iter().filter(|p| in_range(p.0, d.time_range)).map(|&(t, s)| (t, s * 1e3)).collect();
    let chart =
        LineChart::new(format!("{}: wetting front", d.design), "time (s)", "front position along the path (mm)");
    // A model whose front is the reference (the reduced model's exact Lucas–Washburn front) is
    // drawn once, not as two identical curves.
    let mut chart = if same_curve(&front, &reference) {
        chart.with_series(Series::line(format!("front = {}", d.reference_name), front))
    } else {
        chart
            .with_series(Series::line(format!("front ({})", d.front_model), front))
            .with_series(Series::line(d.reference_name.to_string(), reference).dashed())
    };
    if d.strip_start > 0.0 {
        chart =
            chart.with_hline(RefLine::new(d.strip_start * 1e3, format!("strip starts ({})", fmt_mm(d.strip_start))));
    }
    chart = chart.with_hline(RefLine::new(d.path_length * 1e3, format!("strip tip ({})", fmt_mm(d.path_length))));
    if let Some(t) = d.actuation_time {
        chart = chart.with_vline(RefLine::new(t, format!("actuation {}", fmt_seconds(t))));
    }
    with_time_range(chart, d.time_range)
}

/// Whether two curves agree to 1e-9 of their range at every time they share (and share at
/// least two).
fn same_curve(a: &[(f64, f64)], b: &[(f64, f64)]) -> bool {
    let scale = a.iter().chain(b).map(|p| p.1.abs()).fold(0.0, f64::max).max(f64::MIN_POSITIVE);
    let mut shared = 0;
    for p in a {
        if let Some(q) = b.iter().find(|q| q.0 == p.0) {
            if (p.1 - q.1).abs() > 1e-9 * scale {
                return false;
            }
            shared += 1;
        }
    }
    shared >= 2
}

/// The centreline (the mid-plane) at each frame's time (x along the undeformed strip, z toward
/// the tape), with equal scales on both axes and the pad's near face (the gap above the flat
/// strip's facing surface, half the laminate above the mid-plane).
pub fn shapes_chart(d: &RunPlotData) -> LineChart {
    let mut chart = LineChart::new(
        format!("{}: centreline shapes", d.design),
        "x along the undeformed strip (mm)",
        "z toward the tape side (mm)",
    );
    let (mut x0, mut x1, mut z0, mut z1) = (0.0f64, 0.0f64, 0.0f64, d.pad_height * 1e3);
    for f in d.frames {
        let points: Vec<(f64, f64)> = f.stations.iter().map(|s| (s.x * 1e3, s.z * 1e3)).collect();
        for &(x, z) in &points {
            (x0, x1, z0, z1) = (x0.min(x), x1.max(x), z0.min(z), z1.max(z));
        }
        let actuation = d.actuation_time == Some(f.time);
        let name = if actuation {
            format!("t = {} (actuation)", fmt_seconds(f.time))
        } else {
            format!("t = {}", fmt_seconds(f.time))
        };
        let mut series = Series::line(name, points);
        if actuation {
            series = series.coloured(Rgb(0, 0, 0)).dashed();
        }
        chart = chart.with_series(series);
    }
    let label = format!("pad, gap {}", fmt_mm(d.gap));
    let mut gap = RefLine::new(d.pad_height * 1e3, label);
    gap.colour = Some(Rgb(127, 127, 127));
    chart = chart.with_hline(gap);
    // Equal scales: widen the narrower span around its centre to the plot area's aspect.
    let longest = chart
        .series
        .iter()
        .map(|s| s.name.chars().count())
        .chain(chart.hlines.iter().map(|l| l.label.chars().count()))
        .max()
        .unwrap_or(0);
    let aspect = shape_plot_aspect(longest);
    let (mut w, mut h) = ((x1 - x0).max(1e-9) * 1.08, (z1 - z0).max(1e-9) * 1.08);
    if w / h > aspect {
        h = w / aspect;
    } else {
        w = h * aspect;
    }
    let (xc, zc) = (0.5 * (x0 + x1), 0.5 * (z0 + z1));
    chart.x.range = Some((xc - 0.5 * w, xc + 0.5 * w));
    chart.y.range = Some((zc - 0.5 * h, zc + 0.5 * h));
    chart
}

/// Saturation along the path at each field time.
pub fn saturation_chart(d: &RunPlotData) -> LineChart {
    let mut chart = LineChart::new(
        format!("{}: saturation along the path", d.design),
        "position along the path (mm)",
        "saturation (liquid fraction of the pores)",
    );
    for f in d.fields {
        let points: Vec<(f64, f64)> = f.centres.iter().zip(&f.saturation).map(|(&x, &a)| (x * 1e3, a)).collect();
        chart = chart.with_series(Series::line(format!("t = {}", fmt_seconds(f.time)), points).drawn(Draw::Line));
    }
    if d.strip_start > 0.0 {
        chart =
            chart.with_vline(RefLine::new(d.strip_start * 1e3, format!("strip starts ({})", fmt_mm(d.strip_start))));
    }
    chart.x.range = Some((0.0, d.path_length * 1e3 * 1.02));
    chart.y.range = Some((-0.04, 1.08));
    chart
}

/// Write the four charts of [`PLOT_STEMS`] into `dir` (created if needed) as SVG and PNG;
/// replaces existing files only with `overwrite`. A chart with nothing to draw (a run that
/// failed before its first sample) is skipped. Returns the files written.
pub fn write_run_plots(dir: &Path, d: &RunPlotData, overwrite: bool) -> Result<Vec<PathBuf>, PlotError> {
    std::fs::create_dir_all(dir)
        .map_err(|source| PlotError::Write(crate::files::atomic::WriteError::Io { path: dir.to_path_buf(), source }))?;
    let charts: [(&str, Chart); 4] = [
        (PLOT_STEMS[0], tip_travel_chart(d).into()),
        (PLOT_STEMS[1], front_chart(d).into()),
        (PLOT_STEMS[2], shapes_chart(d).into()),
        (PLOT_STEMS[3], saturation_chart(d).into()),
    ];
    let mut files = Vec::new();
    for (stem, chart) in &charts {
        match write_chart(dir, stem, chart, overwrite) {
            Ok(written) => files.extend(written),
            Err(PlotError::NoData(_)) => {}
            Err(e) => return Err(e),
        }
    }
    Ok(files)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(time: f64, tip_travel: f64) -> SeriesRow {
        SeriesRow {
            time,
            front_position: 0.0,
            wetted_length: 0.0,
            tip_travel,
            front_point_travel: 0.0,
            midplane_travel: tip_travel,
        }
    }

    fn data<'a>(series: &'a [SeriesRow], actuation: f64, front: &'a [(f64, f64)]) -> RunPlotData<'a> {
        RunPlotData {
            design: "d",
            series,
            reference_front: front,
            front_model: "reduced model",
            reference_name: "Lucas-Washburn (exact)",
            frames: &[],
            fields: &[],
            gap: 1e-3,
            pad_height: 1.1e-3,
            actuation_time: Some(actuation),
            strip_start: 0.0,
            path_length: 0.02,
            time_range: Some((0.0, 100.0)),
        }
    }

    /// Issue 20: the time axis ran to 1.25 x the full-wetting time whatever the events, so an
    /// actuation at 0.32 s sat against the y-axis. A travel `1 - exp(-t/τ)` reaches 99 % of its
    /// largest value (at t = 100) at τ ln 100 = 4.6 τ: with τ = 2 and the actuation at 3 s the
    /// axis is linear to 1.25 x 9.2 = 11.5 s; with the actuation at 0.05 s (in the first tenth)
    /// it is a log axis from 0.05 / 20 (or the first sample) to the same end.
    #[test]
    fn the_time_axis_frames_the_actuation_and_the_approach_to_the_maximum() {
        let series: Vec<SeriesRow> =
            (0..=2000).map(|k| k as f64 * 0.05).map(|t| row(t, 1.0 - (-t / 2.0).exp())).collect();
        let largest = 1.0 - (-50.0f64).exp();
        let approach = series.iter().find(|r| r.tip_travel >= 0.99 * largest).unwrap().time;
        assert!((approach - 2.0 * 100f64.ln()).abs() < 0.05, "{approach}");
        let linear = tip_travel_chart(&data(&series, 3.0, &[]));
        assert!(!linear.x.log);
        assert_eq!(linear.x.range, Some((0.0, 1.25 * approach)));
        let log = tip_travel_chart(&data(&series, 0.07, &[]));
        assert!(log.x.log && log.x.label.contains("log"));
        assert_eq!(log.x.range, Some((0.05, 1.25 * approach)), "from the first sample after 0");
    }

    /// The reduced model's front is the Lucas-Washburn curve: drawn once, not twice.
    #[test]
    fn a_front_equal_to_its_reference_is_drawn_once() {
        let series: Vec<SeriesRow> =
            (0..=10).map(|k| SeriesRow { front_position: (k as f64).sqrt() * 1e-3, ..row(k as f64, 0.0) }).collect();
        let same: Vec<(f64, f64)> = series.iter().map(|r| (r.time, r.front_position)).collect();
        let chart = front_chart(&data(&series, 3.0, &same));
        assert_eq!(chart.series.len(), 1);
        assert_eq!(chart.series[0].name, "front = Lucas-Washburn (exact)");
        let other: Vec<(f64, f64)> = same.iter().map(|&(t, s)| (t, 1.01 * s)).collect();
        assert_eq!(front_chart(&data(&series, 3.0, &other)).series.len(), 2);
    }

    #[test]
    fn labels_are_short() {
        assert_eq!(fmt_seconds(1.789123), "1.79 s");
        assert_eq!(fmt_seconds(47.93), "47.9 s");
        assert_eq!(fmt_seconds(300.0), "300 s");
        assert_eq!(fmt_seconds(0.0), "0 s");
        assert_eq!(fmt_seconds(0.25), "0.250 s");
        assert_eq!(fmt_mm(3e-3), "3 mm");
        assert_eq!(fmt_mm(2.5e-3), "2.5 mm");
    }
}

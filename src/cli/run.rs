//! `bmac run DESIGN.toml`: plan the run (model choice and budgets), check the outputs can be
//! written, run it once recording what was asked for, write the outputs, print the report.
//!
//! The outputs share one recording: the series, field and frame times of `--series`,
//! `--fields`, `--vtk` and `--plot` are merged into one request, and each output takes back
//! exactly its own times (the CSV files are the same with or without `--vtk`/`--plot`).

use std::path::PathBuf;

use clap::Args;

use super::{load_catalog, to_json, Cli, CliError, Format, Outcome};
use crate::design::apply::KeyedDesign;
use crate::files::atomic::check_writable;
use crate::files::folder::check_folder;
use crate::files::{occupied, write_atomic};
use crate::materials::section::seed_groups;
use crate::output::animation::{self, AnimationOptions, FrameSpacing};
use crate::output::json::{RobustReport, RunReport};
use crate::output::run_plots::{self, RunPlotData, PLOT_STEMS};
use crate::output::vtk::Compression;
use crate::output::vtk_size;
use crate::output::{csv, table::run_summary};
use crate::sim::{self, FlowModel, Recording, Request, RunOptions, RunResult, ValveSpec};

/// Arguments of `bmac run`.
#[derive(Debug, Args)]
pub struct RunArgs {
    /// The design file.
    pub design: PathBuf,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Write the time series (time, front, wetted length, tip and front-point travel) to a CSV file.
    #[arg(long, value_name = "FILE.csv")]
    pub series: Option<PathBuf>,
    /// Number of intervals of the time series.
    #[arg(long, default_value_t = 400, value_name = "N")]
    pub series_samples: usize,
    /// Write pressure, saturation and Darcy velocity per cell at `--field-times` to a CSV file.
    #[arg(long, value_name = "FILE.csv", requires = "field_times")]
    pub fields: Option<PathBuf>,
    /// Times of the fields, s, comma-separated (e.g. 8,24,32,48).
    #[arg(long, value_name = "T1,T2,...", value_delimiter = ',')]
    pub field_times: Vec<f64>,
    /// Stop the full model at actuation (for sweeps that need only the actuation time); the
    /// maximum travel is then the largest up to actuation, and the series ends there.
    #[arg(long)]
    pub stop_at_actuation: bool,
    /// Write a VTK animation into this folder: `strip.pvd` (open it in ParaView or pyvista),
    /// one `strip_NNNNNN.vtu` per frame, and the pad the tip closes on, `strip_pad.vtu`.
    #[arg(long, value_name = "DIR")]
    pub vtk: Option<PathBuf>,
    /// Number of animation frames, evenly spaced over [0, --vtk-until], both ends included
    /// [default: 100]. The actuation time is always added as a frame when the valve closes.
    #[arg(long, value_name = "N", requires = "vtk", conflicts_with = "vtk_every")]
    pub vtk_frames: Option<usize>,
    /// A frame every SECONDS from 0 to --vtk-until, instead of --vtk-frames.
    #[arg(long, value_name = "SECONDS", requires = "vtk")]
    pub vtk_every: Option<f64>,
    /// End of the animation, s [default: the design's t_end_s].
    #[arg(long, value_name = "SECONDS", requires = "vtk")]
    pub vtk_until: Option<f64>,
    /// Compress the `.vtu` arrays with zlib (smaller files, slower to write; every client
    /// reads both).
    #[arg(long, requires = "vtk")]
    pub vtk_zlib: bool,
    /// Write plots into this folder, each as SVG and PNG: tip travel, front position with the
    /// Lucas-Washburn curve, centreline shapes, and saturation along the path.
    #[arg(long, value_name = "DIR")]
    pub plot: Option<PathBuf>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// Default number of animation frames.
pub const DEFAULT_VTK_FRAMES: usize = 100;
/// Shapes and saturation profiles in the plots: this many intervals over the wetting.
const PLOT_PROFILES: usize = 6;
/// Samples of the plotted time series.
const PLOT_SAMPLES: usize = 400;
/// zlib level of `--vtk-zlib` (one constant, kept with the size estimator that encodes with it).
pub use crate::output::vtk_size::ZLIB_LEVEL as VTK_ZLIB_LEVEL;

/// The times each output asks for, and the merged request.
#[derive(Debug, Clone, PartialEq, Default)]
struct Times {
    /// `--series` rows.
    csv_series: Vec<f64>,
    /// `--fields` snapshots.
    csv_fields: Vec<f64>,
    /// `--vtk` frames (the actuation frame comes on top).
    vtk_frames: Vec<f64>,
    /// The plots' time axis, shapes and saturation profiles.
    plot: Option<PlotTimes>,
}

#[derive(Debug, Clone, PartialEq, Default)]
struct PlotTimes {
    range: (f64, f64),
    series: Vec<f64>,
    shapes: Vec<f64>,
    fields: Vec<f64>,
}

/// Sorted union of time lists, exact duplicates dropped.
fn union(lists: &[&[f64]]) -> Vec<f64> {
    let mut out: Vec<f64> = lists.iter().flat_map(|l| l.iter().copied()).collect();
    out.sort_by(f64::total_cmp);
    out.dedup();
    out
}

fn contains(sorted: &[f64], t: f64) -> bool {
    sorted.binary_search_by(|x| x.total_cmp(&t)).is_ok()
}

/// `n + 1` evenly spaced times over `[a, b]`.
fn spaced(a: f64, b: f64, n: usize) -> Vec<f64> {
    (0..=n).map(|k| a + (b - a) * k as f64 / n as f64).collect()
}

/// The plots' times: from the exact Lucas–Washburn front of the design's path (the flow
/// layer's closed form), the time the strip starts to wet and the time it is wet through, so
/// that the shapes and profiles spread over the wetting and the time axis ends soon after it
/// (not at a `t_end` that may be minutes later). The same front is the reference curve.
fn plot_times(spec: &ValveSpec) -> PlotTimes {
    let t_end = spec.t_end;
    let model = sim::ReducedModel::new(spec);
    let front = model.front();
    let wet = front.full_wet_time();
    let t_wet = if wet.is_finite() && wet > 0.0 { wet.min(t_end) } else { t_end };
    let start = front.time_at(spec.path.strip_start());
    let t_start = if start.is_finite() && start < t_wet { start } else { 0.0 };
    let end = if wet.is_finite() { (1.25 * wet).min(t_end) } else { t_end };
    PlotTimes {
        range: (0.0, end),
        // Rows packed around the actuation too, for a log time axis (`run_plots::tip_travel_chart`).
        series: Request::series_with_event(end, PLOT_SAMPLES, predicted_actuation(spec)),
        shapes: spaced(t_start, t_wet, PLOT_PROFILES),
        fields: spaced(0.0, t_wet, PLOT_PROFILES),
    }
}

/// The reduced model's actuation time of `spec` (the reduced model's own, and a close guess of
/// the full model's), to pack the `--series` rows around before the run.
fn predicted_actuation(spec: &ValveSpec) -> Option<f64> {
    sim::reduced::events(&sim::ReducedModel::new(spec), spec.gap, spec.t_end).actuation_time
}

/// The times of every output; the `--series` rows are packed around `actuation`.
fn times(args: &RunArgs, spec: &ValveSpec, actuation: Option<f64>) -> Result<Times, CliError> {
    let t_end = spec.t_end;
    if args.series_samples == 0 {
        return Err(CliError::Usage("--series-samples must be at least 1, but is 0".into()));
    }
    if let Some(bad) = args.field_times.iter().find(|t| !(t.is_finite() && **t >= 0.0 && **t <= t_end)) {
        return Err(CliError::Usage(format!("--field-times must lie in [0, t_end_s = {t_end}], but one is {bad}")));
    }
    let vtk_frames = if args.vtk.is_some() {
        vtk_frame_times(t_end, args.vtk_until, args.vtk_every, args.vtk_frames)?
    } else {
        Vec::new()
    };
    Ok(Times {
        csv_series: if args.series.is_some() {
            Request::series_with_event(t_end, args.series_samples, actuation)
        } else {
            Vec::new()
        },
        csv_fields: union(&[&args.field_times]),
        vtk_frames,
        plot: args.plot.is_some().then(|| plot_times(spec)),
    })
}

/// The animation's frame times of a design simulated to `t_end`: `--vtk-every` seconds, or
/// `--vtk-frames` (default [`DEFAULT_VTK_FRAMES`]) evenly spaced, over `[0, --vtk-until]`
/// (default `t_end`). What `bmac run --vtk` and `bmac sweep rank --vtk-top` take.
pub fn vtk_frame_times(
    t_end: f64,
    until: Option<f64>,
    every: Option<f64>,
    frames: Option<usize>,
) -> Result<Vec<f64>, CliError> {
    let until = until.unwrap_or(t_end);
    if !(until.is_finite() && until > 0.0 && until <= t_end) {
        return Err(CliError::Usage(format!("--vtk-until must lie in (0, t_end_s = {t_end}], but is {until}")));
    }
    let spacing = match every {
        Some(dt) => FrameSpacing::Every(dt),
        None => FrameSpacing::Count(frames.unwrap_or(DEFAULT_VTK_FRAMES)),
    };
    animation::frame_times(until, spacing).map_err(|e| CliError::Usage(format!("--vtk: {e}")))
}

fn options(args: &RunArgs, times: &Times) -> RunOptions {
    let none = PlotTimes::default();
    let plot = times.plot.as_ref().unwrap_or(&none);
    RunOptions {
        stop_at_actuation: args.stop_at_actuation,
        request: Request {
            series_times: union(&[&times.csv_series, &plot.series]),
            field_times: union(&[&times.csv_fields, &plot.fields]),
            frame_times: union(&[&times.vtk_frames, &plot.shapes]),
            frame_at_actuation: args.vtk.is_some() || args.plot.is_some(),
        },
    }
}

/// Check every output can be written, before solving.
fn check_outputs(args: &RunArgs, stem: &str) -> Result<(), CliError> {
    for path in args.series.iter().chain(args.fields.iter()) {
        check_writable(path, args.force)?;
    }
    if let Some(dir) = &args.vtk {
        check_folder(dir, args.force, |d| animation::animation_files(d, stem))?;
    }
    if let Some(dir) = &args.plot {
        check_folder(dir, args.force, |d| {
            PLOT_STEMS
                .iter()
                .flat_map(|s| [d.join(format!("{s}.svg")), d.join(format!("{s}.png"))])
                .filter(|p| occupied(p))
                .collect()
        })?;
    }
    Ok(())
}

/// The series and fields CSVs that were asked for, each with only its own times.
fn csv_bytes(
    args: &RunArgs,
    times: &Times,
    recording: &Recording,
    from: csv::Provenance,
) -> Result<[Option<Vec<u8>>; 2], CliError> {
    let series = args.series.as_ref().map(|_| {
        let rows: Vec<_> = recording.series.iter().filter(|r| contains(&times.csv_series, r.time)).copied().collect();
        csv::series_csv(&rows, from).map_err(|e| CliError::Failed(format!("cannot format the series: {e}")))
    });
    let fields = args.fields.as_ref().map(|_| {
        let fields: Vec<_> = recording.fields.iter().filter(|f| contains(&times.csv_fields, f.time)).cloned().collect();
        csv::fields_csv(&fields, from).map_err(|e| CliError::Failed(format!("cannot format the fields: {e}")))
    });
    Ok([series.transpose()?, fields.transpose()?])
}

/// Write the series and fields CSVs that were asked for, each with only its own times.
fn write_csvs(args: &RunArgs, times: &Times, recording: &Recording, from: csv::Provenance) -> Result<(), CliError> {
    let [series, fields] = csv_bytes(args, times, recording, from)?;
    for (path, bytes) in [(&args.series, series), (&args.fields, fields)] {
        if let (Some(path), Some(bytes)) = (path, bytes) {
            write_atomic(path, &bytes, args.force)?;
        }
    }
    Ok(())
}

/// The `--series` and `--fields` files that `bmac run` with `args` writes for `design`, as
/// bytes (the design file, `--vtk` and `--plot` of `args` are not used): the same times, the
/// same run, the same actuation row. What the Python API's `Result.series()` and
/// `Result.fields(times)` read.
pub fn csv_outputs(design: &crate::design::Design, args: &RunArgs) -> Result<[Option<Vec<u8>>; 2], CliError> {
    let spec = &design.spec;
    let predicted = args.series.as_ref().and_then(|_| predicted_actuation(spec));
    let mut times = times(args, spec, predicted)?;
    let options = options(args, &times);
    let (result, mut recording) = sim::plan(spec, &options)?.run(&options);
    if args.series.is_some() {
        actuation_row(spec, &result, &mut recording, &mut times.csv_series)?;
    }
    csv_bytes(args, &times, &recording, csv::Provenance { design_hash: &design.inputs.hash() })
}

/// The recorded frames of the animation: the `--vtk` times and the actuation.
fn vtk_frames<'a>(times: &Times, recording: &'a Recording, actuation: Option<f64>) -> Vec<&'a sim::frames::StripFrame> {
    recording.frames.iter().filter(|f| contains(&times.vtk_frames, f.time) || actuation == Some(f.time)).collect()
}

/// The `.vtu` files that `bmac run --vtk DIR` with `args` writes for `design` (its
/// `--vtk-frames`, `--vtk-every`, `--vtk-until` and `--vtk-zlib`), in memory: `(time, bytes)`
/// of each frame in time order, and the pad's. The same run, frames and budget. What the
/// Python API's `bmac.animation` reads.
pub fn animation_vtus(design: &crate::design::Design, args: &RunArgs) -> Result<animation::VtuFiles, CliError> {
    let spec = &design.spec;
    let times = times(args, spec, None)?;
    let options = options(args, &times);
    let plan = sim::plan(spec, &options)?;
    vtk_size::check_animation_budget(spec.beam_nodes + 1, times.vtk_frames.len() + 1, args.vtk_zlib, 1)
        .map_err(|e| CliError::Usage(e.to_string()))?;
    let (result, recording) = plan.run(&options);
    let compression = if args.vtk_zlib { Compression::Zlib { level: VTK_ZLIB_LEVEL } } else { Compression::None };
    let frames = vtk_frames(&times, &recording, result.actuation_time);
    animation::run_animation_vtus(spec, result.actuation_time, &frames, &AnimationOptions::new(compression, false))
        .map_err(CliError::from)
}

/// Write the VTK animation, if asked for; returns the summary lines.
fn write_vtk(
    args: &RunArgs,
    spec: &ValveSpec,
    times: &Times,
    recording: &Recording,
    actuation: Option<f64>,
    options: &AnimationOptions,
) -> Result<Vec<String>, CliError> {
    let Some(dir) = &args.vtk else { return Ok(Vec::new()) };
    let frames = vtk_frames(times, recording, actuation);
    if frames.is_empty() {
        return Ok(vec!["vtk animation     none: the run stopped before its first frame".to_string()]);
    }
    let summary = animation::write_run_animation(dir, spec, actuation, &frames, options).map_err(CliError::from)?;
    if args.force {
        animation::remove_stale_frames(&summary, &options.vtk.stem)
            .map_err(|e| CliError::Failed(format!("cannot remove old frames in {}: {e}", dir.display())))?;
    }
    let (first, last) = (summary.frames[0].0, summary.frames[summary.frames.len() - 1].0);
    let mut notes = vec![format!(
        "vtk animation     {} frames, t = {} .. {}: {}",
        summary.frames.len(),
        run_plots::fmt_seconds(first),
        run_plots::fmt_seconds(last),
        summary.pvd.display()
    )];
    let after = times.vtk_frames.iter().filter(|&&t| t > last).count();
    if after > 0 {
        notes.push(format!(
            "                  {after} later requested times have no frame: the run ended before them (it stopped at actuation with --stop-at-actuation, or failed)"
        ));
    }
    Ok(notes)
}

/// Write the run's plots, if asked for; returns the summary lines.
fn write_plots(
    args: &RunArgs,
    design: &crate::design::Design,
    times: &Times,
    recording: &Recording,
    result: &RunResult,
) -> Result<Vec<String>, CliError> {
    let (Some(dir), Some(pt)) = (&args.plot, &times.plot) else { return Ok(Vec::new()) };
    let spec = &design.spec;
    let actuation = result.actuation_time;
    let frames: Vec<_> =
        recording.frames.iter().filter(|f| contains(&pt.shapes, f.time) || actuation == Some(f.time)).collect();
    let fields: Vec<_> = recording.fields.iter().filter(|f| contains(&pt.fields, f.time)).cloned().collect();
    // The reference curve is the exact front of the design's path (with the curled strip's
    // head), drawn beside the model's.
    let model = sim::ReducedModel::new(spec);
    let front = model.front();
    let reference: Vec<(f64, f64)> = pt.series.iter().map(|&t| (t, front.position_at(t))).collect();
    let data = RunPlotData {
        design: &design.name,
        series: &recording.series,
        reference_front: &reference,
        front_model: match result.flow_model {
            FlowModel::Hsmac => "HSMAC, full model",
            FlowModel::WashburnExact => "reduced model",
        },
        reference_name: "Lucas-Washburn (exact)",
        frames: &frames,
        fields: &fields,
        gap: spec.gap,
        pad_height: spec.pad_height(),
        actuation_time: actuation,
        strip_start: spec.path.strip_start(),
        path_length: spec.path.length(),
        time_range: Some(pt.range),
    };
    let files = run_plots::write_run_plots(dir, &data, args.force).map_err(CliError::from)?;
    Ok(vec![format!("plots             {} files in {}", files.len(), dir.display())])
}

/// The full model closes at its own time, near the reduced model's the rows were packed
/// around: a second run, stopped at actuation, records the row at exactly that time, which is
/// added to `recording` and `csv_series` (the series times do not change the solution, so the
/// second run closes at the same time; if it did not, no row is added).
fn actuation_row(
    spec: &ValveSpec,
    result: &RunResult,
    recording: &mut Recording,
    csv_series: &mut Vec<f64>,
) -> Result<(), CliError> {
    let Some(t) = result.actuation_time.filter(|t| !contains(csv_series, *t)) else { return Ok(()) };
    let request = Request { series_times: vec![t], ..Request::default() };
    let options = RunOptions { stop_at_actuation: true, request };
    let (again, rows) = sim::plan(spec, &options)?.run(&options);
    let Some(row) = rows.series.into_iter().find(|r| r.time == t && again.actuation_time == Some(t)) else {
        return Ok(());
    };
    recording.series.insert(recording.series.partition_point(|r| r.time < t), row);
    csv_series.insert(csv_series.partition_point(|x| *x < t), t);
    Ok(())
}

/// Run the command: plan (model choice and budgets), check every output can be written, run
/// once recording what the outputs need, write them, print the report.
pub fn execute(cli: &Cli, args: &RunArgs) -> Result<Outcome, CliError> {
    let catalog = load_catalog(cli)?;
    let design = crate::design::load(&args.design, &catalog)?;
    let spec = &design.spec;
    let predicted = args.series.as_ref().and_then(|_| predicted_actuation(spec));
    let mut times = times(args, spec, predicted)?;
    let options = options(args, &times);
    let plan = sim::plan(spec, &options)?;
    if args.vtk.is_some() {
        // The frames asked for and the actuation frame, of the beam nodes and the front.
        vtk_size::check_animation_budget(spec.beam_nodes + 1, times.vtk_frames.len() + 1, args.vtk_zlib, 1)
            .map_err(|e| CliError::Usage(e.to_string()))?;
    }
    let compression = if args.vtk_zlib { Compression::Zlib { level: VTK_ZLIB_LEVEL } } else { Compression::None };
    let anim_options = AnimationOptions::new(compression, args.force);
    check_outputs(args, &anim_options.vtk.stem)?;
    let (mut result, mut recording) = plan.run(&options);
    if args.series.is_some() {
        actuation_row(spec, &result, &mut recording, &mut times.csv_series)?;
    }
    let (report, robust_error) = report(&design, &catalog, &mut result, &options);
    write_csvs(args, &times, &recording, csv::Provenance { design_hash: &report.design_hash })?;
    let mut notes = write_vtk(args, spec, &times, &recording, result.actuation_time, &anim_options)?;
    notes.extend(write_plots(args, &design, &times, &recording, &result)?);
    let stdout = match args.format {
        Format::Text => {
            let mut s = run_summary(&report);
            for n in &notes {
                s.push_str(n);
                s.push('\n');
            }
            s
        }
        Format::Json => to_json(&report),
    };
    let error = (!result.status.is_ok())
        .then(|| {
            CliError::Failed(format!(
                "the run failed: {}",
                result.status.detail().unwrap_or_else(|| result.status.name().into())
            ))
        })
        .or(robust_error);
    Ok(Outcome { stdout, error })
}

/// The report of a finished run of `design`, as `bmac run` prints it: the design's
/// `implausible-value` warnings put before the run's, its `[target]`, and its `[robustness]`
/// samples run (when it has the table and the nominal run is ok). The error is a failed
/// sample's. What `bmac run` and the Python API's `bmac.run` report.
pub fn report(
    design: &crate::design::Design,
    catalog: &crate::design::Catalog,
    result: &mut RunResult,
    options: &RunOptions,
) -> (RunReport, Option<CliError>) {
    let spec = &design.spec;
    result.warnings.splice(0..0, crate::design::plausible::warnings(&design.inputs));
    let hash = design.inputs.hash();
    let mut report = RunReport::new(&design.name, &hash, spec, result, &seed_groups(&spec.laminate, spec.strip_length))
        .with_target(design.target);
    let robust_error = robust_report(design, catalog, (result, options), &hash, &mut report);
    (report, robust_error)
}

/// Run the design's `[robustness]` samples (when it has the table and its nominal run is ok)
/// into the report; a failed sample is the command's error (the nominal report still prints).
fn robust_report(
    design: &crate::design::Design,
    catalog: &crate::design::Catalog,
    (nominal, options): (&RunResult, &RunOptions),
    hash: &str,
    report: &mut RunReport,
) -> Option<CliError> {
    let r = design.robustness.as_ref().filter(|_| nominal.status.is_ok())?;
    let started = std::time::Instant::now();
    let keyed = KeyedDesign { design, catalog };
    // p_in_window counts the samples inside the [target] window, as a sweep does.
    let target = design.target.filter(|t| t.window_s.is_some());
    let window = target.map(|t| move |x: f64| t.in_window(Some(x)));
    let window = window.as_ref().map(|w| w as &(dyn Fn(f64) -> bool + Sync));
    // The stream of (seed, stream_id), by default of (seed, design hash).
    let stream = r.stream_id.as_deref().unwrap_or(hash);
    match crate::robust::evaluate(&keyed, &design.inputs, (nominal, options), r, stream, window) {
        Ok(summary) => {
            report.robustness = Some(RobustReport::new(r, &summary, started.elapsed().as_secs_f64()));
            None
        }
        Err(e) => Some(CliError::Failed(e.to_string())),
    }
}

//! What `bmac sweep rank` writes besides its table: a VTK animation of each of the top
//! designs (`--vtk-top K DIR`, one folder per design named by rank and case id), and the Pareto
//! scatter of the first two objectives (`--plot DIR`), infeasible cases greyed, the selected
//! design marked.

use std::path::Path;

use super::Loaded;
use crate::cli::run::VTK_ZLIB_LEVEL;
use crate::cli::CliError;
use crate::output::animation::{self, AnimationOptions};
use crate::output::plot::{self, Category, ScatterChart, ScatterPoint, Series};
use crate::output::vtk::Compression;
use crate::sim::{self, Request, RunOptions};
use crate::sweep::base::case_inputs;
use crate::sweep::objectives::Objective;
use crate::sweep::run::Ranked;

/// The frames of the `--vtk-top` animations: `--vtk-frames`, `--vtk-every`, `--vtk-until`
/// and `--vtk-zlib`, as `bmac run` takes them.
#[derive(Debug, Clone, Copy, Default)]
pub struct TopFrames {
    pub frames: Option<usize>,
    pub every: Option<f64>,
    pub until: Option<f64>,
    pub zlib: bool,
}

/// Largest total size of the animations one `sweep rank --vtk-top` writes, bytes (1 GiB).
pub const MAX_TOP_ANIMATION_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// The spec of case `case_index` of `loaded`'s plan.
fn case_spec(loaded: &Loaded, case_index: u64) -> Result<sim::ValveSpec, CliError> {
    let keyed = crate::design::apply::KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let inputs = case_inputs(&keyed, &loaded.plan, case_index)
        .map_err(|m| CliError::Failed(format!("case {case_index}: {m}")))?;
    Ok(inputs.spec())
}

/// Each of the first `k` ranked designs: its folder name, its spec and its run options.
type TopDesign = (String, sim::ValveSpec, RunOptions);

/// The first `k` ranked designs with their frame times, refused together (exit 2) when their
/// animations would be over [`MAX_TOP_ANIMATION_BYTES`].
fn top_designs(loaded: &Loaded, ranked: &Ranked, k: usize, frames: &TopFrames) -> Result<Vec<TopDesign>, CliError> {
    let (index, id) = (ranked.columns.position("case_index"), ranked.columns.position("case_id"));
    let (Some(index), Some(id)) = (index, id) else {
        return Err(CliError::Usage("the results have no case_index and case_id columns".into()));
    };
    let mut designs = Vec::new();
    let mut bytes = 0.0;
    for row in ranked.top.iter().take(k) {
        let case_index: u64 = row.fields[index]
            .parse()
            .map_err(|_| CliError::Failed(format!("bad case_index `{}`", row.fields[index])))?;
        let spec = case_spec(loaded, case_index)?;
        let times = crate::cli::run::vtk_frame_times(spec.t_end, frames.until, frames.every, frames.frames)?;
        // The frames asked for and the actuation frame, of the beam nodes and the front.
        bytes += crate::output::vtk_size::animation_bytes(spec.beam_nodes + 1, times.len() + 1, frames.zlib);
        let options = RunOptions {
            request: Request { frame_times: times, frame_at_actuation: true, ..Request::default() },
            ..RunOptions::default()
        };
        sim::plan(&spec, &options)?; // its work and memory budgets, before any design runs
        designs.push((format!("rank-{:02}-{}", row.position, row.fields[id]), spec, options));
    }
    if bytes > MAX_TOP_ANIMATION_BYTES {
        return Err(CliError::Usage(format!(
            "the {} --vtk-top animations need about {:.0} MB, over the limit of {:.0} MB for one command; ask for fewer frames (--vtk-frames, --vtk-every, --vtk-until), fewer designs (--vtk-top K), or compress them (--vtk-zlib, about 7 times smaller)",
            designs.len(),
            bytes / 1e6,
            MAX_TOP_ANIMATION_BYTES / 1e6
        )));
    }
    Ok(designs)
}

/// Write the animations of the first `k` ranked designs under `dir` (each checked, with the
/// budget for all of them together, before any is solved); returns the folders.
pub fn write_top_animations(
    loaded: &Loaded,
    ranked: &Ranked,
    (k, dir): (usize, &Path),
    frames: &TopFrames,
    force: bool,
) -> Result<Vec<String>, CliError> {
    let compression = if frames.zlib { Compression::Zlib { level: VTK_ZLIB_LEVEL } } else { Compression::None };
    let mut folders = Vec::new();
    for (name, spec, options) in top_designs(loaded, ranked, k, frames)? {
        let (result, recording) = sim::plan(&spec, &options)?.run(&options);
        let folder = dir.join(name);
        let frames: Vec<_> = recording.frames.iter().collect();
        let anim = AnimationOptions::new(compression, force);
        animation::write_run_animation(&folder, &spec, result.actuation_time, &frames, &anim)?;
        folders.push(folder.display().to_string());
    }
    Ok(folders)
}

/// An objective's axis label with its direction, e.g. `actuation_error_s (min: lower is better)`.
fn direction_label(name: &str, sense: crate::sweep::metrics::Sense) -> String {
    match sense {
        crate::sweep::metrics::Sense::Min => format!("{name} (min: lower is better)"),
        crate::sweep::metrics::Sense::Max => format!("{name} (max: higher is better)"),
    }
}

/// Write the Pareto scatter of the first two objectives (or the first against the case
/// index) of every ranked row; returns the files.
pub fn write_pareto_plot(
    ranked: &Ranked,
    objectives: &[Objective],
    dir: &Path,
    force: bool,
) -> Result<Vec<String>, CliError> {
    let column = |i: usize| objectives.get(i).map(|o| (ranked.columns.metric(o.metric), o.metric.name(), o.sense));
    let Some((x_col, x_name, x_sense)) = column(0) else {
        return Err(CliError::Usage("--plot needs an objective".into()));
    };
    let (y_col, y_name, y_label) = match column(1) {
        Some((col, name, sense)) => (col, name, direction_label(name, sense)),
        None => (ranked.columns.position("case_index").unwrap_or(0), "case_index", "case_index".to_string()),
    };
    let title = format!("Pareto front: {x_name} against {y_name}");
    let mut chart = ScatterChart::new(title, direction_label(x_name, x_sense), y_label);
    chart.category_labels =
        ["Pareto front (rank 1)".into(), "dominated (rank 2 or more) or infeasible".into(), "selected".into()];
    let selected = ranked.selected().map(|r| r.position);
    let mut front = Vec::new();
    for row in &ranked.top {
        let (Ok(x), Ok(y)) = (row.fields[x_col].parse::<f64>(), row.fields[y_col].parse::<f64>()) else { continue };
        if row.rank == Some(1) {
            front.push((x, y));
        }
        let category = match (Some(row.position) == selected, row.rank) {
            (true, _) => Category::Selected,
            (false, Some(1)) => Category::Normal,
            (false, _) => Category::Infeasible,
        };
        chart.points.push(ScatterPoint::new(x, y, category));
    }
    if objectives.len() >= 2 {
        // The front through its points in order of the first objective.
        front.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.total_cmp(&b.1)));
        chart.lines.push(Series::line("Pareto front", front));
    }
    for name in ["pareto.svg", "pareto.png"] {
        crate::files::atomic::check_writable(&dir.join(name), force).or_else(|e| match e {
            crate::files::atomic::WriteError::Io { .. } => std::fs::create_dir_all(dir)
                .map_err(|source| crate::files::atomic::WriteError::Io { path: dir.to_path_buf(), source }),
            exists => Err(exists),
        })?;
    }
    let files = plot::write_chart(dir, "pareto", &chart.into(), force)?;
    Ok(files.iter().map(|p| p.display().to_string()).collect())
}

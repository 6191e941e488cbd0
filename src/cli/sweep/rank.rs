//! `bmac sweep rank`: saved results ranked by the sweep's (or the flags') objectives,
//! constraints and rule, with the best cases exported, animated or plotted on request.

use std::path::{Path, PathBuf};

use crate::cli::{to_json, Cli, CliError};
use crate::output::sweep_reports::RankReport;
use crate::sweep::results::push_csv_text;
use crate::sweep::run::{self, PipelineError, Ranked};
use crate::sweep::{self, Constraint, Metric, Objective, SelectRule};

use super::{check_fresh, load_for, ranked_text, recorded_sweep, Loaded, RankArgs, RuleFlag, TableFormat};

pub(super) fn rank(cli: &Cli, args: &RankArgs) -> Result<String, CliError> {
    let recorded = if args.sweep.is_none() { recorded_sweep(&args.results) } else { None };
    let path = args.sweep.clone().or_else(|| if args.objectives.is_empty() { recorded.clone() } else { None });
    let loaded = match &path {
        Some(p) => Some(load_for(cli, p, &args.results)?.0),
        None => None,
    };
    let retarget = rank_check(cli, args, loaded.as_ref(), recorded.as_deref())?;
    let objectives = rank_objectives(args, loaded.as_ref())?;
    let constraints: Vec<Constraint> = loaded.as_ref().map(|l| l.sweep.constraints.clone()).unwrap_or_default();
    let rule = rank_rule(args, loaded.as_ref(), &objectives)?;
    let vtk_top = k_dir_arg("--vtk-top", &args.vtk_top, loaded.is_some())?;
    let export_top = k_dir_arg("--export-top", &args.export_top, loaded.is_some())?;
    // The plot shows the first PLOT_ROWS ranked rows (every row of any but the largest
    // sweeps: feasible ones first); the table, its own count.
    let table = if args.top == 0 { usize::MAX } else { args.top };
    let tops = vtk_top.as_ref().map_or(0, |v| v.0).max(export_top.as_ref().map_or(0, |v| v.0));
    let wanted = table.max(tops).max(if args.plot.is_some() { PLOT_ROWS } else { 0 });
    let wanted = if wanted == usize::MAX { 0 } else { wanted };
    let ranked = match retarget {
        None => run::rank_file(&args.results, &objectives, &constraints, &rule, wanted),
        Some(target) => rank_retargeted(&args.results, target, |rows| {
            run::rank_file(rows, &objectives, &constraints, &rule, wanted)
        }),
    }
    .map_err(CliError::from)?;
    let mut notes = Vec::new();
    if let (Some((k, dir)), Some(l)) = (&vtk_top, &loaded) {
        let frames = super::outputs::TopFrames {
            frames: args.vtk_frames,
            every: args.vtk_every,
            until: args.vtk_until,
            zlib: args.vtk_zlib,
        };
        for folder in super::outputs::write_top_animations(l, &ranked, (*k, dir), &frames, args.force)? {
            notes.push(format!("animation: {folder}"));
        }
    }
    if let (Some((k, dir)), Some(l)) = (&export_top, &loaded) {
        let cases = top_cases(&ranked, *k)?;
        for file in super::export::export_top(l, &args.results, &cases, dir, args.force)? {
            notes.push(format!("design: {file}"));
        }
    }
    if let Some(dir) = &args.plot {
        for file in super::outputs::write_pareto_plot(&ranked, &objectives, dir, args.force)? {
            notes.push(format!("plot: {file}"));
        }
    }
    let ranked = run::Ranked { top: ranked.top.into_iter().take(table).collect(), ..ranked };
    let text = rank_output(args, &ranked, &objectives, &constraints, &rule)?;
    Ok(if notes.is_empty() { text } else { format!("{text}\n{}\n", notes.join("\n")) })
}

/// What to tell a user whose rows are stale.
pub(super) const STALE_RANK: &str = "pass --sweep SWEEP.toml to re-rank these rows on purpose with its objectives, constraints and [target] (actuation_error_s and in_window are recomputed from the rows' times), or rerun the sweep";

/// Check the rows against the sweep that ranks them. Without `--sweep`, the sweep file
/// recorded beside them must be the one that wrote them (exit 2, saying what changed,
/// otherwise). With `--sweep FILE` the rows are re-ranked on purpose: a warning says what
/// changed, and when FILE's target is not the rows' one, the target to measure them against
/// again is returned (`Some(target)`). `p_in_window` cannot be recounted from the rows.
pub(super) fn rank_check(
    cli: &Cli,
    args: &RankArgs,
    loaded: Option<&Loaded>,
    recorded: Option<&Path>,
) -> Result<Option<Option<sweep::Target>>, CliError> {
    if args.sweep.is_none() {
        match (loaded, recorded) {
            (Some(l), _) => check_fresh(&args.results, l, STALE_RANK)?,
            // --objective without --sweep: the recorded sweep still says whether the rows'
            // actuation_error_s and in_window hold (a recorded file that no longer loads is
            // not this command's to judge).
            (None, Some(p)) => {
                if let Ok((l, _)) = load_for(cli, p, &args.results) {
                    check_fresh(&args.results, &l, STALE_RANK)?;
                }
            }
            (None, None) => {}
        }
        return Ok(None);
    }
    let Some(l) = loaded else { return Ok(None) };
    let changes = super::sidecar::changes_since(&args.results, l);
    if changes.is_empty() {
        return Ok(None);
    }
    eprintln!(
        "WARNING: re-ranking {} with {} on purpose: {}",
        args.results.display(),
        l.path.display(),
        changes.join("; ")
    );
    let super::sidecar::RecordedHashes::Hashes(rows) = super::sidecar::recorded_hashes(&args.results) else {
        return Ok(None);
    };
    if rows.target == l.sweep.target {
        return Ok(None);
    }
    let mut metrics = l.sweep.objectives.iter().map(|o| o.metric).chain(l.sweep.constraints.iter().map(|c| c.metric));
    if metrics.any(|m| m == Metric::PInWindow) {
        return Err(CliError::Usage(format!(
            "{} ranks by `p_in_window`, which counts the [robustness] samples inside target +- window: the rows counted them against another target, and the samples are not in the rows; rerun the sweep",
            l.path.display()
        )));
    }
    Ok(Some(l.sweep.target))
}

/// Rank the rows of `results` measured against `target`: through a copy with
/// `actuation_error_s` and `in_window` recomputed ([`crate::sweep::retarget`]), removed after.
pub(super) fn rank_retargeted(
    results: &Path,
    target: Option<sweep::Target>,
    rank: impl FnOnce(&Path) -> Result<Ranked, PipelineError>,
) -> Result<Ranked, PipelineError> {
    let nanos = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_nanos()).unwrap_or(0);
    let ext = results.extension().and_then(|e| e.to_str()).unwrap_or("csv");
    let copy = std::env::temp_dir().join(format!("bmac-rank-{}-{nanos}.{ext}", std::process::id()));
    let ranked = crate::sweep::retarget::retarget(results, &copy, target).and_then(|_| rank(&copy));
    let _ = std::fs::remove_file(&copy);
    ranked
}

/// The objectives: `--objective metric:min|max`, or the sweep file's.
pub(super) fn rank_objectives(args: &RankArgs, loaded: Option<&Loaded>) -> Result<Vec<Objective>, CliError> {
    Ok(if args.objectives.is_empty() {
        match loaded {
            Some(l) => l.sweep.objectives.clone(),
            None => {
                return Err(CliError::Usage(
                    "rank by the sweep file's objectives (--sweep SWEEP.toml) or give --objective metric:min|max"
                        .into(),
                ))
            }
        }
    } else {
        args.objectives
            .iter()
            .map(|o| o.parse::<Objective>().map_err(|e| CliError::Usage(format!("--objective {o}: {e}"))))
            .collect::<Result<_, _>>()?
    })
}

/// The selection rule: `--rule` (knee needs two objectives, weighted one weight each), or the
/// sweep file's when its objectives are used; `--weights` only with `--rule weighted`.
pub(super) fn rank_rule(
    args: &RankArgs,
    loaded: Option<&Loaded>,
    objectives: &[Objective],
) -> Result<SelectRule, CliError> {
    let rule = match (args.rule, loaded) {
        (None, Some(l)) if args.objectives.is_empty() => l.sweep.select.clone(),
        (None, _) | (Some(RuleFlag::Lexicographic), _) => SelectRule::Lexicographic,
        (Some(RuleFlag::Knee), _) => {
            if objectives.len() < 2 {
                return Err(CliError::Usage(format!(
                    "--rule knee needs at least 2 objectives, but there are {}",
                    objectives.len()
                )));
            }
            SelectRule::Knee
        }
        (Some(RuleFlag::Weighted), _) => {
            if args.weights.len() != objectives.len() || args.weights.iter().any(|w| !(w.is_finite() && *w >= 0.0)) {
                return Err(CliError::Usage(format!(
                    "--rule weighted needs --weights with one weight >= 0 per objective ({}), but has {:?}",
                    objectives.len(),
                    args.weights
                )));
            }
            SelectRule::Weighted(args.weights.clone())
        }
    };
    if !args.weights.is_empty() && !matches!(rule, SelectRule::Weighted(_)) {
        return Err(CliError::Usage("--weights are for --rule weighted".into()));
    }
    Ok(rule)
}

/// `--vtk-top K DIR` or `--export-top K DIR` (`flag`), which need the sweep file to rebuild
/// the designs.
pub(super) fn k_dir_arg(flag: &str, values: &[String], have_sweep: bool) -> Result<Option<(usize, PathBuf)>, CliError> {
    let parsed = match values {
        [k, dir] => Some((
            k.parse::<usize>()
                .map_err(|_| CliError::Usage(format!("{flag} K DIR: K must be a count, but is `{k}`")))?,
            PathBuf::from(dir),
        )),
        _ => None,
    };
    if parsed.is_some() && !have_sweep {
        return Err(CliError::Usage(format!(
            "{flag} needs the sweep file (--sweep SWEEP.toml) to rebuild the designs"
        )));
    }
    Ok(parsed)
}

/// The first `k` ranked rows as (position, case_index, case_id).
pub(super) fn top_cases(ranked: &Ranked, k: usize) -> Result<Vec<(usize, u64, String)>, CliError> {
    let (Some(index), Some(id)) = (ranked.columns.position("case_index"), ranked.columns.position("case_id")) else {
        return Err(CliError::Usage("the results have no case_index and case_id columns".into()));
    };
    ranked
        .top
        .iter()
        .take(k)
        .map(|row| {
            let case_index = row.fields[index]
                .parse()
                .map_err(|_| CliError::Failed(format!("bad case_index `{}`", row.fields[index])))?;
            Ok((row.position, case_index, row.fields[id].clone()))
        })
        .collect()
}

/// Rows of a results file the Pareto plot shows at most.
pub const PLOT_ROWS: usize = 20_000;

pub(super) fn rank_output(
    args: &RankArgs,
    ranked: &run::Ranked,
    objectives: &[Objective],
    constraints: &[Constraint],
    rule: &SelectRule,
) -> Result<String, CliError> {
    Ok(match args.format {
        TableFormat::Text => {
            let mut out = format!("{}: {} rows, {} feasible\n\n", args.results.display(), ranked.rows, ranked.feasible);
            out.push_str(&ranked_text(ranked, objectives, constraints, rule));
            out
        }
        TableFormat::Csv => {
            let mut out = String::from("position,score");
            for n in &ranked.columns.names {
                out.push(',');
                push_csv_text(&mut out, n);
            }
            // Added after the row's columns, so that scripts reading by position keep working.
            out.push_str(",tied_with_best\n");
            for r in &ranked.top {
                out.push_str(&format!("{},{}", r.position, r.score.map(|s| s.to_string()).unwrap_or_default()));
                for f in &r.fields {
                    out.push(',');
                    push_csv_text(&mut out, f);
                }
                out.push_str(&format!(",{}\n", r.tied_with_best));
            }
            out
        }
        TableFormat::Json => {
            to_json(&RankReport::new(args.results.display().to_string(), ranked, (objectives, constraints, rule)))
        }
    })
}

//! `bmac sweep merge`: shard results joined, repeated cases dropped, the ranks recomputed over
//! the union, and the plan's missing cases listed.

use crate::cli::{to_json, Cli, CliError, Format, Outcome};
use crate::output::sweep_reports::{MergeReport, MissingCase};
use crate::sweep::run::{self, MergeSettings};
use crate::sweep::Sweep;

use super::{check_fresh, load_for, ranked_text, record_sweep, sweep_for, MergeArgs};

pub(super) fn merge(cli: &Cli, args: &MergeArgs) -> Result<Outcome, CliError> {
    let sweep_path = sweep_for(&args.sweep, &args.parts[0])?;
    let (loaded, saltelli) = load_for(cli, &sweep_path, &args.parts[0])?;
    for part in &args.parts {
        check_fresh(
            part,
            &loaded,
            "merge the parts with the sweep file and base design they ran, or rerun the stale parts",
        )?;
    }
    let ids = loaded.ids();
    let s = &loaded.sweep;
    let summary = run::merge(&MergeSettings {
        plan: &loaded.plan,
        ids: &ids,
        inputs: &args.parts,
        out: &args.out,
        force: args.force,
        objectives: &s.objectives,
        constraints: &s.constraints,
        rule: &s.select,
        top: args.top,
    })
    .map_err(CliError::from)?;
    record_sweep(&args.out, &loaded, saltelli)?;
    let missing = summary.missing.len();
    let stdout = match args.format {
        Format::Json => {
            let (selected, ranked) = MergeReport::rows(&summary.ranked);
            to_json(&MergeReport {
                complete: missing == 0,
                duplicates: summary.duplicates,
                files: summary.files,
                missing: (summary.missing.iter())
                    .map(|(k, id)| MissingCase { case_id: id.clone(), case_index: *k })
                    .collect(),
                out: args.out.display().to_string(),
                plan_cases: summary.plan_cases,
                ranked,
                rows: summary.rows,
                schema: "bmac.sweep-merge/1",
                selected,
            })
        }
        Format::Text => merge_text(args, &summary, s),
    };
    let error = (missing > 0).then(|| {
        CliError::Failed(format!(
            "{missing} of the plan's {} cases are missing from the inputs (listed above)",
            summary.plan_cases
        ))
    });
    Ok(Outcome { stdout, error })
}

/// What `bmac sweep merge` prints as text: the counts, the missing cases and the ranked table.
pub(super) fn merge_text(args: &MergeArgs, summary: &run::MergeSummary, s: &Sweep) -> String {
    let mut out = format!(
        "merged {} file(s) into {}: {} rows of the plan's {} cases, {} repeated row(s) dropped, {} feasible\n",
        summary.files,
        args.out.display(),
        summary.rows,
        summary.plan_cases,
        summary.duplicates,
        summary.ranked.feasible
    );
    let missing = summary.missing.len();
    if missing > 0 {
        out.push_str(&format!("missing {missing} case(s) (case_index case_id):\n"));
        for (k, id) in &summary.missing {
            out.push_str(&format!("{k} {id}\n"));
        }
    } else {
        out.push_str("complete: every case of the plan is present\n");
    }
    out.push('\n');
    out.push_str(&ranked_text(&summary.ranked, &s.objectives, &s.constraints, &s.select));
    out
}

//! `bmac sweep export RESULTS CASE_ID --out DESIGN.toml` and `bmac sweep rank --export-top K
//! DIR`: a case of a sweep as a complete design file. The base design's text (its comments
//! and layout kept) with the case's values set, the sweep's `[target]`, and the sweep's
//! `[robustness]` with `stream_id` set to the case id (so `bmac run` draws the samples the
//! sweep drew), under comments naming the sweep, the case and the date. The file is checked
//! before it is written: it must resolve to exactly the inputs the sweep ran the case with.

use std::path::{Path, PathBuf};

use clap::Args;
use toml_edit::{DocumentMut, Item, Table, Value};

use super::{check_fresh, load_for, sweep_for, Loaded};
use crate::cli::{Cli, CliError};
use crate::design::apply::KeyedDesign;
use crate::design::robustness::Robustness;
use crate::design::SourceFile;
use crate::files::atomic::check_writable;
use crate::files::write_atomic;
use crate::sweep::base::case_inputs;
use crate::sweep::run::for_each_row;
use crate::sweep::{ParamValue, Target};

/// Arguments of `bmac sweep export`.
#[derive(Debug, Args)]
pub struct ExportArgs {
    /// A results file of `bmac sweep run` or `merge`.
    pub results: PathBuf,
    /// The case to export: its `case_id` (16 hex digits) as the results list it.
    pub case_id: String,
    /// The design file to write.
    #[arg(long, value_name = "DESIGN.toml")]
    pub out: PathBuf,
    /// The sweep file the results came from; by default the one recorded beside them.
    #[arg(long, value_name = "SWEEP.toml")]
    pub sweep: Option<PathBuf>,
    /// Overwrite an existing design file.
    #[arg(long)]
    pub force: bool,
}

/// What to tell a user whose rows are stale.
const STALE_EXPORT: &str =
    "an exported case would not reproduce its row: rerun the sweep, or export from the sweep file and base design that wrote the rows";

/// Run `bmac sweep export`.
pub fn export(cli: &Cli, args: &ExportArgs) -> Result<String, CliError> {
    let sweep_path = sweep_for(&args.sweep, &args.results)?;
    let (loaded, _) = load_for(cli, &sweep_path, &args.results)?;
    check_fresh(&args.results, &loaded, STALE_EXPORT)?;
    check_writable(&args.out, args.force)?;
    let case_index = find_case(&loaded, &args.results, &args.case_id)?;
    let text = case_design(&loaded, case_index, &args.case_id, &args.out)?;
    write_atomic(&args.out, text.as_bytes(), args.force)?;
    Ok(format!(
        "wrote {}: case {} (case_index {case_index}) of {}; `bmac run {}` gives the row's metrics\n",
        args.out.display(),
        args.case_id,
        loaded.path.display(),
        args.out.display()
    ))
}

/// The case index of the row of `results` whose case id is `case_id` (every row is checked
/// against the plan on the way).
pub(super) fn find_case(loaded: &Loaded, results: &Path, case_id: &str) -> Result<u64, CliError> {
    let ids = loaded.ids();
    let mut found = None;
    for_each_row(results, (&loaded.plan, &ids), &mut |_, info| {
        if info.case_id.eq_ignore_ascii_case(case_id.as_bytes()) {
            found = Some(info.case_index);
        }
        Ok(())
    })
    .map_err(CliError::from)?;
    found.ok_or_else(|| {
        CliError::Usage(format!(
            "{} has no row with case_id `{case_id}` (a case id is the 16 hex digits of the first column)",
            results.display()
        ))
    })
}

/// Write the designs of the first `k` ranked cases into `dir` as `rank-01-CASEID.toml`, …
/// (all checked writable first); returns the files.
pub fn export_top(
    loaded: &Loaded,
    results: &Path,
    cases: &[(usize, u64, String)],
    dir: &Path,
    force: bool,
) -> Result<Vec<String>, CliError> {
    check_fresh(results, loaded, STALE_EXPORT)?;
    let files: Vec<PathBuf> = cases.iter().map(|(pos, _, id)| dir.join(format!("rank-{pos:02}-{id}.toml"))).collect();
    for f in &files {
        check_writable(f, force).or_else(|e| match e {
            crate::files::atomic::WriteError::Io { .. } => Ok(()),
            exists => Err(exists),
        })?;
    }
    std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
    let mut out = Vec::new();
    for ((_, k, id), file) in cases.iter().zip(&files) {
        let text = case_design(loaded, *k, id, file)?;
        write_atomic(file, text.as_bytes(), force)?;
        out.push(file.display().to_string());
    }
    Ok(out)
}

/// The design file of case `k` (id `case_id`) of `loaded`, checked to resolve to the case's
/// inputs; `out` names it in errors.
fn case_design(loaded: &Loaded, k: u64, case_id: &str, out: &Path) -> Result<String, CliError> {
    let base = loaded.sweep.base_path(&loaded.path);
    let base_text = std::fs::read_to_string(&base)
        .map_err(|e| CliError::Failed(format!("cannot read the base design {}: {e}", base.display())))?;
    let mut doc: DocumentMut = base_text
        .parse()
        .map_err(|e| CliError::Failed(format!("cannot edit the base design {}: {e}", base.display())))?;
    let case = loaded.plan.case(k);
    for (p, v) in loaded.plan.params().iter().zip(&case.values) {
        set_key(&mut doc, &p.key, v).map_err(|m| CliError::Failed(format!("{}: `{}`: {m}", base.display(), p.key)))?;
    }
    set_target(&mut doc, loaded.sweep.target);
    set_robustness(&mut doc, loaded.sweep.robustness.as_ref(), case_id);
    let text = format!("{}{doc}", header(loaded, k, case_id, &base));
    verify(loaded, k, &text, out)?;
    Ok(text)
}

/// The comments at the top of an exported design.
fn header(loaded: &Loaded, k: u64, case_id: &str, base: &Path) -> String {
    let abs = |p: &Path| std::fs::canonicalize(p).unwrap_or_else(|_| p.to_path_buf()).display().to_string();
    format!(
        "# Case {case_id} (case_index {k}) of the sweep {}\n\
         # (sweep_sha256 {}), exported by bmac {} on {} UTC:\n\
         # the base design {} (design_hash {})\n\
         # with the case's values set, the sweep's [target], and the sweep's [robustness] with the\n\
         # case id as its stream_id (the sweep's samples). `bmac run` on it gives the row's metrics.\n",
        abs(&loaded.path),
        loaded.sweep_sha256,
        env!("CARGO_PKG_VERSION"),
        utc_now(),
        abs(base),
        loaded.design.inputs.hash()
    )
}

/// Check that `text` resolves to exactly the inputs the sweep ran case `k` with, and carries
/// the sweep's target and robustness.
fn verify(loaded: &Loaded, k: u64, text: &str, out: &Path) -> Result<(), CliError> {
    let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let inputs = case_inputs(&keyed, &loaded.plan, k).map_err(|m| CliError::Failed(format!("case {k}: {m}")))?;
    let file = SourceFile::new(out.display().to_string(), text.to_string());
    let design = crate::design::parse(&file, &loaded.catalog)?;
    let same_robustness = match (&design.robustness, &loaded.sweep.robustness) {
        (Some(a), Some(b)) => Robustness { stream_id: None, ..a.clone() } == *b,
        (a, b) => a.is_none() && b.is_none(),
    };
    if design.inputs.hash() != inputs.hash() || design.target != loaded.sweep.target || !same_robustness {
        return Err(CliError::Failed(format!(
            "the design written for case {k} does not resolve to the case as the sweep ran it (design_hash {} against {}): a bug, please report it",
            design.inputs.hash(),
            inputs.hash()
        )));
    }
    Ok(())
}

/// Set the dotted `key` (`strip.length_mm`, `feed.channel[1].length_mm`, `paper.grade`) to
/// `value` in the design text, noting the base's value in a trailing comment.
fn set_key(doc: &mut DocumentMut, key: &str, value: &ParamValue) -> Result<(), String> {
    let (table, name): (&mut dyn toml_edit::TableLike, &str) = match key.strip_prefix("feed.channel[") {
        Some(rest) => {
            let (i, name) = rest.split_once("].").ok_or("not a channel key")?;
            let i: usize = i.parse().map_err(|_| "not a channel index")?;
            let channels = doc
                .get_mut("feed")
                .and_then(|f| f.get_mut("channel"))
                .and_then(Item::as_array_of_tables_mut)
                .ok_or("the base design has no [[feed.channel]]")?;
            (channels.get_mut(i).ok_or("the base design has no such channel")?, name)
        }
        None => {
            let (section, name) = key.split_once('.').ok_or("not a dotted key")?;
            let item = doc.entry(section).or_insert_with(toml_edit::table);
            (item.as_table_like_mut().ok_or("not a table in the base design")?, name)
        }
    };
    let was = table.get(name).and_then(Item::as_value).map(|v| v.to_string().trim().to_string());
    let mut v = match value {
        ParamValue::Number(x) if matches!(key, "solver.cells" | "solver.beam_nodes") => Value::from(*x as i64),
        ParamValue::Number(x) => Value::from(*x),
        ParamValue::Name(n) => Value::from(n.as_str()),
    };
    let note = match was {
        Some(w) => format!("   # the case's value (the base design has {w})"),
        None => "   # the case's value (the base design leaves it to its default)".into(),
    };
    v.decor_mut().set_suffix(note);
    table.insert(name, Item::Value(v));
    Ok(())
}

/// `[target]`: the sweep's (or its base design's) in force; none when neither has one.
fn set_target(doc: &mut DocumentMut, target: Option<Target>) {
    doc.remove("target");
    if let Some(t) = target {
        let mut table = Table::new();
        table.insert("actuation_time_s", toml_edit::value(t.actuation_time_s));
        if let Some(w) = t.window_s {
            table.insert("window_s", toml_edit::value(w));
        }
        table.decor_mut().set_prefix("\n# The target the sweep measured the case against.\n");
        doc.insert("target", Item::Table(table));
    }
}

/// `[robustness]`: the sweep's, drawing the stream of the case id; none when the sweep has
/// none (a sweep runs its base design's `[robustness]` only through its own).
fn set_robustness(doc: &mut DocumentMut, r: Option<&Robustness>, case_id: &str) {
    doc.remove("robustness");
    let Some(r) = r else { return };
    let mut table = Table::new();
    table.insert("samples", toml_edit::value(i64::from(r.samples)));
    table.insert("distribution", toml_edit::value(r.distribution.name()));
    table.insert("seed", toml_edit::value(r.seed as i64));
    table.insert("stream_id", toml_edit::value(case_id));
    table.insert("streams", toml_edit::value(r.streams.name()));
    let mut sd = Table::new();
    for s in &r.spreads {
        sd.insert(&s.key, toml_edit::value(s.relative_sd));
    }
    table.insert("relative_sd", Item::Table(sd));
    table
        .decor_mut()
        .set_prefix("\n# The sweep's spreads; stream_id draws the samples the sweep drew for this case.\n");
    doc.insert("robustness", Item::Table(table));
}

/// The current UTC date and time, `YYYY-MM-DD HH:MM:SS`.
fn utc_now() -> String {
    let secs = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map(|d| d.as_secs()).unwrap_or(0);
    let (days, rest) = ((secs / 86_400) as i64, secs % 86_400);
    // Civil date from days since 1970-01-01 (H. Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!("{year:04}-{month:02}-{day:02} {:02}:{:02}:{:02}", rest / 3600, rest % 3600 / 60, rest % 60)
}

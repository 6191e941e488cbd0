//! `bmac sensitivity SWEEP.toml`: Sobol first-order and total indices of the actuation time,
//! the maximum travel and `p_closes` with respect to the sweep's `range` parameters, over
//! `N (k + 2)` runs of the base design.

use std::path::PathBuf;

use clap::Args;

use super::sweep::load;
use super::{to_json, Cli, CliError, Format, Outcome};
use crate::design::apply::KeyedDesign;
use crate::output::atomic::check_writable;
use crate::output::{sensitivity as table, write_atomic};
use crate::robust::sensitivity::{factors, run};

/// Arguments of `bmac sensitivity`.
#[derive(Debug, Args)]
pub struct SensitivityArgs {
    /// The sweep file; its `[[vary]]` entries with `range` are the parameters.
    pub sweep: PathBuf,
    /// Rows N of the Saltelli design (N (k + 2) runs); default 1024.
    #[arg(long, value_name = "N", default_value_t = 1024)]
    pub samples: u32,
    /// Write `sensitivity.csv` and `sensitivity.json` into this folder.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Output format.
    #[arg(long, value_enum, default_value_t = Format::Text)]
    pub format: Format,
    /// Worker threads (default: every core); the indices are the same for any number.
    #[arg(long, value_name = "T")]
    pub threads: Option<usize>,
    /// Overwrite existing output files.
    #[arg(long)]
    pub force: bool,
}

/// The largest N: the Sobol points have indices below 2¹⁶.
const MAX_ROWS: u32 = 1 << 16;

/// Run the command.
pub fn execute(cli: &Cli, args: &SensitivityArgs) -> Result<Outcome, CliError> {
    if !(2..=MAX_ROWS).contains(&args.samples) {
        return Err(CliError::Usage(format!("--samples must lie in [2, {MAX_ROWS}], but is {}", args.samples)));
    }
    let threads = match args.threads {
        Some(0) => return Err(CliError::Usage("--threads must be at least 1, but is 0".into())),
        Some(n) => n,
        None => std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1),
    };
    let loaded = load(cli, &args.sweep)?;
    let factors = factors(&loaded.sweep);
    if factors.is_empty() || 2 * factors.len() > sobol_burley::NUM_DIMENSIONS as usize {
        return Err(CliError::Usage(format!(
            "{}: sensitivity needs 1 to {} [[vary]] entries with `range = [lo, hi]`, but has {}",
            args.sweep.display(),
            sobol_burley::NUM_DIMENSIONS / 2,
            factors.len()
        )));
    }
    let files = args.out.as_ref().map(|d| (d.join("sensitivity.csv"), d.join("sensitivity.json")));
    if let (Some(dir), Some((c, j))) = (&args.out, &files) {
        std::fs::create_dir_all(dir).map_err(|e| CliError::Failed(format!("cannot create {}: {e}", dir.display())))?;
        check_writable(c, args.force)?;
        check_writable(j, args.force)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|e| CliError::Usage(format!("cannot start {threads} threads: {e}")))?;
    let keyed = KeyedDesign { design: &loaded.design, catalog: &loaded.catalog };
    let started = std::time::Instant::now();
    let result =
        pool.install(|| run(&keyed, &factors, args.samples, u64::from(loaded.sweep.seed))).map_err(CliError::Failed)?;
    let wall = started.elapsed().as_secs_f64();
    let doc = table::json(&result, wall);
    if let Some((c, j)) = &files {
        write_atomic(c, &table::csv(&result), args.force)?;
        write_atomic(j, to_json(&doc).as_bytes(), args.force)?;
    }
    Ok(Outcome::from(match args.format {
        Format::Text => table::text(&result, wall),
        Format::Json => to_json(&doc),
    }))
}

//! The Sobol index table of `bmac sensitivity`: text, CSV and JSON (formatting only). An
//! index that does not exist (an output that does not vary) is an empty field, `null`, `-`.

use serde::Serialize;

use crate::sweep::sensitivity::Sensitivity;

/// One row as JSON and CSV show it. Field names are a contract.
#[derive(Debug, Clone, Serialize)]
pub struct IndexJson {
    pub output: &'static str,
    pub parameter: String,
    pub s1: Option<f64>,
    pub s1_ci95: [Option<f64>; 2],
    pub st: Option<f64>,
    pub st_ci95: [Option<f64>; 2],
}

/// `{"indices": [...], ...}`.
#[derive(Debug, Clone, Serialize)]
pub struct SensitivityJson {
    pub indices: Vec<IndexJson>,
    pub samples: u32,
    pub runs: u64,
    /// Independent randomised-QMC replicates the intervals come from (1: no intervals).
    pub replicates: u32,
    pub warnings: Vec<String>,
    pub wall_time_s: f64,
}

fn finite(x: f64) -> Option<f64> {
    x.is_finite().then_some(x)
}

/// The JSON document of `s`, which took `wall_time_s`.
pub fn json(s: &Sensitivity, wall_time_s: f64) -> SensitivityJson {
    let indices = s
        .rows
        .iter()
        .map(|r| {
            let e = &r.estimate;
            IndexJson {
                output: r.output,
                parameter: r.parameter.clone(),
                s1: finite(e.s1),
                s1_ci95: e.s1_ci95.map(finite),
                st: finite(e.st),
                st_ci95: e.st_ci95.map(finite),
            }
        })
        .collect();
    SensitivityJson {
        indices,
        samples: s.samples,
        runs: s.runs,
        replicates: s.replicates,
        warnings: s.warnings.clone(),
        wall_time_s,
    }
}

/// The CSV file: `output,parameter,s1,s1_lo,s1_hi,st,st_lo,st_hi`, numbers in shortest
/// round-trip form.
pub fn csv(s: &Sensitivity) -> Vec<u8> {
    let mut out = String::from("output,parameter,s1,s1_ci95_lo,s1_ci95_hi,st,st_ci95_lo,st_ci95_hi\n");
    let num = |x: f64| finite(x).map(|v| format!("{v}")).unwrap_or_default();
    for r in &s.rows {
        let e = &r.estimate;
        let cells = [e.s1, e.s1_ci95[0], e.s1_ci95[1], e.st, e.st_ci95[0], e.st_ci95[1]].map(num);
        out.push_str(&format!("{},{},{}\n", r.output, r.parameter, cells.join(",")));
    }
    out.into_bytes()
}

/// The table `bmac sensitivity` prints: per output, the parameters by total index.
pub fn text(s: &Sensitivity, wall_time_s: f64) -> String {
    let mut out = format!(
        "Sobol indices over N = {} rows ({} model runs, {:.3} s); 95 % intervals from {} independent replicates\n",
        s.samples, s.runs, wall_time_s, s.replicates
    );
    let f = |x: f64| finite(x).map(|v| format!("{v:.3}")).unwrap_or_else(|| "-".into());
    let width = s.rows.iter().map(|r| r.parameter.len()).max().unwrap_or(9).max(9);
    out.push_str(&format!(
        "{:<18} {:<width$} {:>6} {:>17} {:>6} {:>17}\n",
        "output", "parameter", "S1", "S1 95 %", "ST", "ST 95 %"
    ));
    for r in &s.rows {
        let e = &r.estimate;
        out.push_str(&format!(
            "{:<18} {:<width$} {:>6} {:>17} {:>6} {:>17}\n",
            r.output,
            r.parameter,
            f(e.s1),
            format!("[{}, {}]", f(e.s1_ci95[0]), f(e.s1_ci95[1])),
            f(e.st),
            format!("[{}, {}]", f(e.st_ci95[0]), f(e.st_ci95[1]))
        ));
    }
    for w in &s.warnings {
        out.push_str(&format!("WARNING: {w}\n"));
    }
    out
}

/// The `bmac.sensitivity-shard/1` JSON of `bmac sensitivity --shard I/N`: what one shard
/// ran, and the commands that finish the study. Fields in alphabetical order (the order the
/// report has always had).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ShardJson {
    /// The command that finishes the study once every shard has run.
    pub next: String,
    /// Runs in the whole Saltelli design.
    pub plan_runs: u64,
    /// Runs found done from an earlier call (`--resume`).
    pub resumed: u64,
    /// Rows in the runs file.
    pub rows: u64,
    /// The runs file.
    pub runs_file: String,
    /// `bmac.sensitivity-shard/1`.
    pub schema: &'static str,
    /// The shard, `[I, N]`.
    pub shard: [u64; 2],
    /// Runs in this shard.
    pub shard_runs: u64,
}

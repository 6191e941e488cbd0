//! The cost of every path (issue 26), measured in one run so that the ratios compare: a sweep
//! of 100 000 reduced cases end to end at 1 and 2 threads (the release binary, as a user runs
//! it), a reduced case under its own weight, the coupled full model of the seed at 200 cells,
//! a robust case of 256 samples and a sensitivity design of N = 1024 (library calls). Each
//! row gives the best of several repetitions (the machine is shared) and, where the process
//! reports it, the CPU time, which the machine's load changes little.
//!
//! `cargo bench --bench paths` prints the table of BENCHMARKS.md, "Cost of every path", with
//! the machine and its load average before and after.

#[path = "support/timing.rs"]
mod timing;

use std::path::Path;
use std::process::Command;

use bmac::design::apply::KeyedDesign;
use bmac::design::{Catalog, SourceFile};
use bmac::sim::{self, RunOptions};
use bmac::sweep::sensitivity;
use timing::best;

/// The sweep bench's reduced grid (benches/sweep.rs): `n` channel lengths × 5 strip lengths
/// × 2 gaps of a tip-fed Whatman 41 strip behind a channel of its own paper.
const BASE: &str = "schema_version = 1\nname = \"bench\"\n[strip]\nlength_mm = 20.0\nwidth_mm = 4.0\n[paper]\ngrade = \"whatman-41\"\n[tape]\nkind = \"scotch-magic-810\"\n[fluid]\nkind = \"water-20c\"\n[feed]\nside = \"tip\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 4.0\n[valve]\ngap_mm = 3.0\n[environment]\ngravity = \"none\"\n[solver]\nt_end_s = 300.0\n";

fn sweep_text(n: u64) -> String {
    format!(
        "schema_version = 1\nbase = \"base.toml\"\n[[vary]]\nkey = \"feed.channel[0].length_mm\"\nlinspace = [0.0, 30.0, {n}]\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [10.0, 12.5, 15.0, 17.5, 20.0]\n[[vary]]\nkey = \"valve.gap_mm\"\nvalues = [2.0, 3.0]\n[target]\nactuation_time_s = 60.0\n[[objective]]\nmetric = \"actuation_error_s\"\nsense = \"min\"\n[[objective]]\nmetric = \"uptake_ul\"\nsense = \"min\"\n[[constraint]]\nmetric = \"margin_mm\"\nmin = 0.5\n"
    )
}

/// One sweep run: (cases/s, CPU s) as the run reports them.
fn sweep_run(dir: &Path, threads: usize) -> (f64, f64) {
    let _ = std::fs::remove_file(dir.join("r.csv"));
    let out = Command::new(env!("CARGO_BIN_EXE_bmac"))
        .current_dir(dir)
        .args(["sweep", "run", "sweep.toml", "--out", "r.csv", "--threads", &threads.to_string()])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    let first = stdout.lines().next().unwrap();
    let rate: f64 = first.rsplit('(').next().unwrap().split_whitespace().next().unwrap().parse().unwrap();
    let cpu: f64 = stdout.split("; cpu ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    (rate, cpu)
}

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string())
        })
        .unwrap_or_else(|| "unknown CPU".into());
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    format!("{cpu}, {cores} cores")
}

fn row(path: &str, now: String, limit: &str, goal: &str, met: bool) {
    println!("| {path} | {now} | {limit} | {goal} | {} |", if met { "met" } else { "not met" });
}

fn main() {
    let root = env!("CARGO_MANIFEST_DIR");
    println!("machine: {}; load average before: {}", machine(), load_average());
    println!();
    println!("| path | now | the limit, roughly | goal | |");
    println!("|---|---|---|---|---|");

    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("base.toml"), BASE).unwrap();
    std::fs::write(dir.path().join("sweep.toml"), sweep_text(10_000)).unwrap();
    let best_sweep = |threads| {
        (0..5)
            .map(|_| sweep_run(dir.path(), threads))
            .fold((0.0f64, f64::INFINITY), |a, b| (a.0.max(b.0), a.1.min(b.1)))
    };
    let (one, cpu_one) = best_sweep(1);
    let (two, cpu_two) = best_sweep(2);
    row(
        "sweep of 100 000 reduced cases, CSV, end to end",
        format!(
            "{one:.0} cases/s at 1 thread, {two:.0} at 2 ({:.2}×); CPU {:.2} / {:.2} µs a case",
            two / one,
            cpu_one * 10.0,
            cpu_two * 10.0
        ),
        "about 1.5 µs of CPU a case (closed forms, one root, a row)",
        "≥ 1 000 000 cases/s at 2 threads, ≥ 1.8×",
        two >= 1e6 && two / one >= 1.8,
    );

    let catalog = Catalog::builtin();
    let parse = |name: &str, extra: &str| {
        let text = std::fs::read_to_string(format!("{root}/designs/{name}")).unwrap() + extra;
        bmac::design::parse(&SourceFile::new(name, text), &catalog).unwrap()
    };
    let loaded = parse("assay-valve-b-substrate.toml", "");
    let t = best(20, || drop(std::hint::black_box(sim::run(&loaded.spec).unwrap())));
    row(
        "reduced case under its own weight (assay valve B, tape face down)",
        format!("{:.2} ms", t * 1e3),
        "a spectral or shooting elastica of tens of unknowns, continued in the wetted length",
        "≤ 200 µs",
        t <= 200e-6,
    );

    let seed = parse("seed-bmac.toml", "");
    let mut full = seed.spec.clone();
    (full.fidelity, full.cells, full.beam_nodes) = (sim::Fidelity::Full, 200, 200);
    let t = best(10, || drop(std::hint::black_box(sim::run(&full).unwrap())));
    row(
        "coupled full model, seed, 200 cells, quasi-static",
        format!("{:.2} ms", t * 1e3),
        "one O(N) pass a flow step, about 2 300 steps",
        "≤ 5 ms",
        t <= 5e-3,
    );

    const SPREADS: &str = "\n[robustness]\nsamples = 256\n[robustness.relative_sd]\n\"paper.washburn_mm2_per_s\" = 0.10\n\"paper.hygro_strain_max\" = 0.08\n\"paper.modulus_wet_mpa\" = 0.10\n\"paper.thickness_um\" = 0.03\n\"tape.thickness_um\" = 0.02\n";
    let robust = parse("seed-bmac.toml", SPREADS);
    let keyed = KeyedDesign { design: &robust, catalog: &catalog };
    let nominal = sim::run(&robust.spec).unwrap();
    let r = robust.robustness.clone().unwrap();
    let (sweep, _) = bmac::sweep::load(Path::new(&format!("{root}/designs/sensitivity-seed.toml"))).unwrap();
    let sweep = sensitivity::saltelli(&sweep, 1024).unwrap().0;
    let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
    let robust_case = || {
        let options = RunOptions::default();
        std::hint::black_box(
            bmac::robust::evaluate(&keyed, &robust.inputs, (&nominal, &options), &r, "bench", None).unwrap(),
        );
    };
    let t = best(50, || one.install(robust_case));
    row(
        "robust case, 256 samples, 1 thread",
        format!("{:.3} ms ({:.2} µs a sample)", t * 1e3, t * 1e6 / 256.0),
        "256 reduced cases",
        "≤ 0.5 ms",
        t <= 0.5e-3,
    );
    for threads in [1, 2] {
        let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
        let t = best(5, || pool.install(|| drop(sensitivity::run(&keyed, &sweep).unwrap())));
        row(
            &format!("sensitivity, N = 1024 (7 168 runs), {threads} thread(s)"),
            format!("{:.1} ms ({:.2} µs a run)", t * 1e3, t * 1e6 / 7168.0),
            "7 168 reduced cases",
            "≤ 50 ms",
            t <= 50e-3,
        );
    }
    println!();
    println!("load average after: {}", load_average());
}

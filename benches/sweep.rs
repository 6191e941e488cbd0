//! Sweep throughput and memory (issue 13): cases per second at 1 and 2 threads with CSV
//! writing, and peak memory against the number of cases, for reduced cases and for the full
//! model at 200 cells.
//!
//! `cargo bench --bench sweep` (add `-- --quick` to skip the million-case runs). Each row runs
//! the release binary as a user would (`bmac sweep run SWEEP.toml --out results.csv`) in a
//! temporary folder; "cases/s" is the run's own count over its own wall time (from reading
//! the sweep file to the renamed output, so it includes the ranking and the rewrite with the
//! ranks), "wall incl. start-up" the whole process. Peak memory is the process's `VmHWM`,
//! which the run reports, and "cpu per case" the CPU time of all its threads over its cases
//! (which the machine's load changes little). Throughput rows are the best of five runs (the
//! machine is shared).

use std::path::Path;
use std::process::Command;
use std::time::Instant;

const BASE: &str = r#"schema_version = 1
name = "bench"
[strip]
length_mm = 20.0
width_mm = 4.0
[paper]
grade = "whatman-41"
[tape]
kind = "scotch-magic-810"
[fluid]
kind = "water-20c"
[feed]
side = "tip"
[[feed.channel]]
length_mm = 10.0
width_mm = 4.0
[valve]
gap_mm = 3.0
[environment]
gravity = "none"
[solver]
t_end_s = 300.0
"#;

/// A grid of `10 · n` cases: `n` channel lengths × 5 strip lengths × 2 gaps.
fn sweep(n: u64, all_feasible: bool) -> String {
    let objectives = if all_feasible {
        // Metrics every ok case has: every case is feasible (the largest objective table).
        "[[objective]]\nmetric = \"strip_area_mm2\"\nsense = \"min\"\n[[objective]]\nmetric = \"path_length_mm\"\nsense = \"max\"\n"
    } else {
        "[target]\nactuation_time_s = 60.0\n[[objective]]\nmetric = \"actuation_error_s\"\nsense = \"min\"\n[[objective]]\nmetric = \"uptake_ul\"\nsense = \"min\"\n[[constraint]]\nmetric = \"margin_mm\"\nmin = 0.5\n"
    };
    format!(
        "schema_version = 1\nbase = \"base.toml\"\n[[vary]]\nkey = \"feed.channel[0].length_mm\"\nlinspace = [0.0, 30.0, {n}]\n[[vary]]\nkey = \"strip.length_mm\"\nvalues = [10.0, 12.5, 15.0, 17.5, 20.0]\n[[vary]]\nkey = \"valve.gap_mm\"\nvalues = [2.0, 3.0]\n{objectives}"
    )
}

struct Measured {
    cases: u64,
    rate: f64,
    wall: f64,
    peak_mb: f64,
    feasible: u64,
    bytes: u64,
    /// CPU time of all threads, s.
    cpu: f64,
    /// Wall time of the serial end (ranking and the rewrite with the ranks), s.
    serial: f64,
}

fn run(dir: &Path, base: &str, sweep: &str, threads: usize, extra: &[&str]) -> Measured {
    std::fs::write(dir.join("base.toml"), base).unwrap();
    std::fs::write(dir.join("sweep.toml"), sweep).unwrap();
    let _ = std::fs::remove_file(dir.join("r.csv"));
    let t = Instant::now();
    let out = Command::new(env!("CARGO_BIN_EXE_bmac"))
        .current_dir(dir)
        .args(["sweep", "run", "sweep.toml", "--out", "r.csv", "--threads", &threads.to_string()])
        .args(extra)
        .output()
        .unwrap();
    let wall = t.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}{}", String::from_utf8_lossy(&out.stderr));
    // "... ran N on T thread(s) in X s (R cases/s)" and "...; peak memory M MB"
    let first = stdout.lines().next().unwrap();
    let cases: u64 = first.split(" ran ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    let rate: f64 = first.rsplit('(').next().unwrap().split_whitespace().next().unwrap().parse().unwrap();
    let peak_mb: f64 =
        stdout.split("peak memory ").nth(1).map_or(f64::NAN, |s| s.split_whitespace().next().unwrap().parse().unwrap());
    let feasible: u64 = stdout.split(" feasible of ").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    let bytes = std::fs::metadata(dir.join("r.csv")).unwrap().len();
    let cpu: f64 =
        stdout.split("; cpu ").nth(1).map_or(f64::NAN, |s| s.split_whitespace().next().unwrap().parse().unwrap());
    let phase = |name: &str| -> f64 {
        stdout.split(&format!("{name} ")).nth(1).map_or(0.0, |s| s.split_whitespace().next().unwrap().parse().unwrap())
    };
    let serial = phase("ranking") + phase("rewrite");
    Measured { cases, rate, wall, peak_mb, feasible, bytes, cpu, serial }
}

fn best_of(k: usize, mut f: impl FnMut() -> Measured) -> Measured {
    let mut best: Option<Measured> = None;
    for _ in 0..k {
        let m = f();
        if best.as_ref().is_none_or(|b| m.rate > b.rate) {
            best = Some(m);
        }
    }
    best.unwrap()
}

fn row(what: &str, threads: usize, m: &Measured) {
    println!(
        "| {what} | {} | {threads} | {:.0} | {:.3} | {:.2} | {:.3} | {:.1} | {} | {:.0} |",
        m.cases,
        m.rate,
        m.wall,
        m.cpu / m.cases as f64 * 1e6,
        m.serial,
        m.peak_mb,
        m.feasible,
        m.bytes as f64 / m.cases as f64
    );
}

fn main() {
    let quick = std::env::args().any(|a| a == "--quick");
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let full = BASE.replace("t_end_s = 300.0", "t_end_s = 300.0\nfidelity = \"full\"\ncells = 200");
    println!(
        "| sweep | cases | threads | cases/s | wall incl. start-up (s) | cpu per case (us) | ranking + rewrite (s) | peak memory (MB) | feasible | bytes/row |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");

    // Throughput, reduced: 10^5 cases at 1 and 2 threads.
    let one = best_of(5, || run(d, BASE, &sweep(10_000, false), 1, &[]));
    row("reduced", 1, &one);
    let two = best_of(5, || run(d, BASE, &sweep(10_000, false), 2, &[]));
    row("reduced", 2, &two);
    println!("| reduced: speed-up at 2 threads | | | {:.2} | | | | | | |", two.rate / one.rate);
    // What the machine gives two independent single-threaded processes at once (no shared
    // state at all): the ceiling for any 2-thread speed-up here.
    let pair = best_of(3, || {
        let dirs = [tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap()];
        let both: Vec<Measured> = std::thread::scope(|s| {
            let h: Vec<_> =
                dirs.iter().map(|d| s.spawn(|| run(d.path(), BASE, &sweep(10_000, false), 1, &[]))).collect();
            h.into_iter().map(|h| h.join().unwrap()).collect()
        });
        Measured { rate: both[0].rate + both[1].rate, ..both.into_iter().next().unwrap() }
    });
    println!(
        "| reduced: two independent --threads 1 processes at once, summed | {} x 2 | 1 + 1 | {:.0} (x{:.2}) | | | | | | |",
        pair.cases,
        pair.rate,
        pair.rate / one.rate
    );

    // Memory against cases, reduced (the table of objective values is the only part that grows).
    let sizes: &[u64] = if quick { &[1_000, 10_000] } else { &[1_000, 10_000, 100_000] };
    for &n in sizes {
        row("reduced", 2, &run(d, BASE, &sweep(n, false), 2, &[]));
        row("reduced, every case feasible", 2, &run(d, BASE, &sweep(n, true), 2, &[]));
    }

    // Full model at 200 cells, stopped at actuation.
    let stop = ["--stop-at-actuation"];
    // Every case feasible (the margin at actuation is zero when stopped there, so the
    // margin constraint of the other sweep would reject them all).
    let one = best_of(2, || run(d, &full, &sweep(20, true), 1, &stop));
    row("full, 200 cells, --stop-at-actuation", 1, &one);
    let two = best_of(2, || run(d, &full, &sweep(20, true), 2, &stop));
    row("full, 200 cells, --stop-at-actuation", 2, &two);
    println!("| full: speed-up at 2 threads | | | {:.2} | | | | | | |", two.rate / one.rate);
    let sizes: &[u64] = if quick { &[10] } else { &[10, 100] };
    for &n in sizes {
        row("full, 200 cells, --stop-at-actuation", 2, &run(d, &full, &sweep(n, true), 2, &stop));
    }
}

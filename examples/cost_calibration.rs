//! Calibrate the seconds per node-step of each model family (`sim::budget`'s
//! `SECONDS_PER_NODE_STEP_*`): plan and run the seed valve and variants of it with each model,
//! and print the work the planner estimates, the measured wall time (planning included, the
//! median of repeated runs for the fast models) and their ratio.
//!
//! `cargo run --release --example cost_calibration` (about ten seconds; run it on an idle machine).
//!
//! Measured on this project's machine (2 cores shared by four developers, release build),
//! 2026-12-18; each constant is the mean ratio of its family, rounded:
//!
//! | case | model | est. node-steps | wall time | s per node-step |
//! |---|---|---|---|---|
//! | seed | reduced arc-exact | 2.5e1 | 1.262e-6 s | 5.05e-8 |
//! | seed, tip feed, 40 mm channel | reduced arc-exact | 2.5e1 | 8.110e-7 s | 3.24e-8 |
//! | seed, gravity toward the tape | reduced arc-exact | 6.0e5 | 2.991e-2 s | 4.99e-8 |
//! | seed, full, quasi-static, t_end 30 s | full fdm-quasi-static | 1.7e5 | 1.629e-2 s | 9.61e-8 |
//! | seed, full, quasi-static, gap 5 mm | full fdm-quasi-static | 1.7e5 | 1.619e-2 s | 9.54e-8 |
//! | seed, full, dynamic, t_end 4 s | full fdm-dynamic | 6.0e5 | 2.958e-2 s | 4.91e-8 |
//! | seed, full, dynamic, gap 0.5 mm, t_end 2 s | full fdm-dynamic | 6.0e5 | 7.434e-2 s | 1.23e-7 |
//!
//! (The dynamic rows remeasured on the same machine after the dynamic beam's steps came under
//! error control, issue 18: before, 3.6e6 and 2.3e6 node-steps in 3.65 s and 1.97 s.)
//!
//! Each wall time is the fastest of three runs of this example (the machine is shared: at a
//! load average of 6.5 the same cases measured up to 1.6 times slower).

use std::time::Instant;

use bmac::design::{parse, Catalog, SourceFile};
use bmac::sim::{self, RunOptions};

const SEED: &str = include_str!("../designs/seed-bmac.toml");

fn variant(edits: &[(&str, &str)]) -> String {
    let mut text = SEED.to_string();
    for (from, to) in edits {
        assert!(text.contains(from), "the seed design has no `{from}`");
        text = text.replacen(from, to, 1);
    }
    text
}

/// Median wall time of `repeats` plans and runs of `text`, with the planner's work estimate and
/// the model that ran.
fn measure(name: &str, text: &str, repeats: usize) -> (f64, f64, String) {
    let design = parse(&SourceFile::new(name, text.to_string()), &Catalog::builtin()).expect("valid design");
    let spec = design.spec;
    let options = RunOptions::default();
    let mut times = Vec::with_capacity(repeats);
    let mut work = 0.0;
    let mut model = String::new();
    for _ in 0..repeats {
        let t = Instant::now();
        let plan = sim::plan(&spec, &options).expect("within the work budget");
        work = plan.work;
        let (result, _) = plan.run(&options);
        times.push(t.elapsed().as_secs_f64());
        let fidelity = if result.flow_model == sim::FlowModel::WashburnExact { "reduced" } else { "full" };
        model = format!("{fidelity} {}", result.beam_model.name());
    }
    times.sort_by(f64::total_cmp);
    (work, times[times.len() / 2], model)
}

fn main() {
    let full_qs = [("fidelity = \"auto\"", "fidelity = \"full\"\nbeam_mode = \"quasi-static\"")];
    let full_dyn = [("fidelity = \"auto\"", "fidelity = \"full\"\nbeam_mode = \"dynamic\"")];
    let cases: Vec<(&str, String, usize)> = vec![
        ("seed", variant(&[]), 2001),
        (
            "seed, tip feed, 40 mm channel",
            variant(&[("side = \"clamp\"", "side = \"tip\"\n[[feed.channel]]\nlength_mm = 40.0\nwidth_mm = 4.0")]),
            2001,
        ),
        ("seed, gravity toward the tape", variant(&[("gravity = \"none\"", "gravity = \"toward-tape\"")]), 51),
        ("seed, full, quasi-static, t_end 30 s", variant(&[full_qs[0], ("t_end_s = 300.0", "t_end_s = 30.0")]), 5),
        (
            "seed, full, quasi-static, gap 5 mm",
            variant(&[full_qs[0], ("gap_mm = 3.0", "gap_mm = 5.0"), ("t_end_s = 300.0", "t_end_s = 30.0")]),
            5,
        ),
        ("seed, full, dynamic, t_end 4 s", variant(&[full_dyn[0], ("t_end_s = 300.0", "t_end_s = 4.0")]), 1),
        (
            "seed, full, dynamic, gap 0.5 mm, t_end 2 s",
            variant(&[full_dyn[0], ("gap_mm = 3.0", "gap_mm = 0.5"), ("t_end_s = 300.0", "t_end_s = 2.0")]),
            1,
        ),
    ];
    println!("| case | model | est. node-steps | wall time | s per node-step |");
    println!("|---|---|---|---|---|");
    for (name, text, repeats) in cases {
        let (work, seconds, model) = measure(name, &text, repeats);
        println!("| {name} | {model} | {work:.1e} | {seconds:.3e} s | {:.2e} |", seconds / work);
    }
}

//! The full model's dynamic beam with its steps under error control against the fixed steps it
//! took before (80 a first bending period through the whole run), on the same cells, in one
//! run: actuation, largest travel, steps and wall time of each (BENCHMARKS.md, "Dynamics").
//!
//! `cargo run --release --example dynamic_steps` (about 5 minutes: the fixed steps are the
//! slow part), or `-- quick` for the controlled steps alone.

use std::time::Instant;

use bmac::design::{parse, Catalog, SourceFile};
use bmac::sim::coupled::CoupledOptions;
use bmac::sim::dynamic::{self, Stepping, STEPS_PER_PERIOD};
use bmac::sim::strip::StripModel;
use bmac::sim::ValveSpec;

/// The cases: a name and the design text.
fn cases() -> Vec<(&'static str, String)> {
    let seed = std::fs::read_to_string("designs/seed-bmac.toml").expect("run from the crate root");
    let full = |text: &str| text.replace("fidelity = \"auto\"", "fidelity = \"full\"\nbeam_mode = \"dynamic\"");
    let gap = |text: &str, mm: &str| text.replace("gap_mm = 3.0", &format!("gap_mm = {mm}"));
    let tip = |text: &str| text.replace("side = \"clamp\"", "side = \"tip\"");
    let psi = |text: &str, v: &str| {
        text.replace("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\nwashburn_mm2_per_s = {v}"))
    };
    let channel = |text: &str| {
        text.replace("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 4.0")
    };
    let gravity = |text: &str| text.replace("gravity = \"none\"", "gravity = \"toward-tape\"");
    vec![
        ("20.26 mm strip, gap 0.334 mm", std::fs::read_to_string("designs/full-dynamic-20mm.toml").unwrap()),
        ("seed, gap 0.5 mm", full(&gap(&seed, "0.5"))),
        ("seed, gap 3 mm", full(&seed)),
        ("seed tip-fed, gap 3 mm", full(&tip(&seed))),
        ("seed tip-fed, gap 0.5 mm", full(&tip(&gap(&seed, "0.5")))),
        ("seed, psi 200, gap 3 mm", full(&psi(&seed, "200.0"))),
        ("seed, 10 mm channel, gap 3 mm", full(&channel(&seed))),
        ("seed under its weight, gap 3 mm", full(&gravity(&seed))),
    ]
}

fn spec_of(text: &str) -> ValveSpec {
    parse(&SourceFile::new("case.toml", text.to_string()), &Catalog::builtin()).expect("valid case").spec
}

fn row(name: &str, stepping: &str, (t, z, steps, rejected, wall): (Option<f64>, f64, u64, u64, f64)) {
    let t = t.map_or("-".into(), |t| format!("{t:.6}"));
    println!("| {name} | {stepping} | {t} | {:.6} | {steps} | {rejected} | {:.4} |", z * 1e3, wall);
}

fn main() {
    let quick = std::env::args().any(|a| a == "quick");
    println!("| case | steps | actuation, s | max travel, mm | steps taken | rejected | wall time, s |");
    println!("|---|---|---|---|---|---|---|");
    for (name, text) in cases() {
        let spec = spec_of(&text);
        let started = Instant::now();
        let r = bmac::sim::run(&spec).expect("within the work budget");
        let wall = started.elapsed().as_secs_f64();
        let new = (r.actuation_time, r.tip_travel_max, r.counters.dynamic_steps, r.counters.rejected_steps, wall);
        row(name, "controlled", new);
        if quick {
            continue;
        }
        let strip = StripModel::new(&spec);
        let started = Instant::now();
        let (old, counts) =
            dynamic::run_with(&spec, &strip, &CoupledOptions::default(), Stepping::Fixed(STEPS_PER_PERIOD));
        let wall = started.elapsed().as_secs_f64();
        row(name, "fixed, 80 a period", (old.actuation_time, old.tip_travel_max, counts.accepted, 0, wall));
        let rel = |a: f64, b: f64| (a - b) / b;
        println!(
            "|  | difference | {} | {:.1e} | | | |",
            match (r.actuation_time, old.actuation_time) {
                (Some(a), Some(b)) => format!("{:.1e}", rel(a, b)),
                _ => "-".into(),
            },
            rel(r.tip_travel_max, old.tip_travel_max)
        );
    }
}

//! Where each solver converges: the full model's settings (cells, the step bound, the literal
//! HSMAC sweeps' ω and tolerance) swept over the extremes of the stability envelope, with the
//! outcome (converged, or the typed failure), the work (steps, HSMAC sweeps), the wall time and
//! the error of the actuation time against the reduced model (issue 10).
//!
//! `cargo bench --bench stress` prints the markdown table of BENCHMARKS.md.

use std::path::Path;
use std::time::Instant;

use bmac::design::{Catalog, SourceFile};
use bmac::sim::{self, ValveSpec};

/// The extremes: a name and the seed design's text changed into it.
fn cases() -> Vec<(&'static str, String)> {
    let seed = std::fs::read_to_string(Path::new("designs/seed-bmac.toml")).expect("seed design");
    let with = |from: &str, to: &str| seed.replacen(from, to, 1);
    vec![
        ("seed", seed.clone()),
        (
            "fast strip, psi 1000",
            with("grade = \"whatman-41\"", "grade = \"whatman-41\"\nwashburn_mm2_per_s = 1000.0")
                .replace("t_end_s = 300.0", "t_end_s = 2.0"),
        ),
        (
            "150 mm climbing channel",
            with(
                "side = \"clamp\"",
                "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 150.0\nwidth_mm = 4.0\nincline_deg = 45.0",
            )
            .replace("t_end_s = 300.0", "t_end_s = 20000.0"),
        ),
        (
            "coarse paper (inertia)",
            with("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 5e-10")
                .replace("length_mm = 20.0", "length_mm = 2.0")
                .replace("gap_mm = 3.0", "gap_mm = 0.04"),
        ),
        ("mixed papers (valve B)", std::fs::read_to_string("designs/assay-valve-b-substrate.toml").expect("valve B")),
        ("suction at the inlet", with("side = \"clamp\"", "side = \"clamp\"\ninlet_pressure_pa = -2000.0")),
    ]
}

fn spec_of(text: &str) -> ValveSpec {
    bmac::design::parse(&SourceFile::new("stress.toml", text.to_string()), &Catalog::builtin()).expect("valid").spec
}

/// One row: run `spec` (full model, quasi-static) and report it against `reference`.
fn row(name: &str, setting: &str, spec: &ValveSpec, reference: Option<f64>) {
    let start = Instant::now();
    let outcome = sim::run(spec);
    let wall = start.elapsed().as_secs_f64();
    let (status, steps, sweeps, error) = match &outcome {
        Err(refused) => {
            (format!("refused: {}", refused.to_string().split(';').next().unwrap_or("")), 0, 0, "-".to_string())
        }
        Ok(r) => {
            let status = r.status.kind().unwrap_or("converged").to_string();
            let error = match (r.actuation_time, reference) {
                (Some(t), Some(t0)) => format!("{:.1e}", (t - t0).abs() / t0),
                (None, None) => "never closes (both)".into(),
                _ => "-".into(),
            };
            (status, r.counters.steps, r.counters.pressure_iterations, error)
        }
    };
    println!("| {name} | {setting} | {status} | {steps} | {sweeps} | {:.1} | {error} |", wall * 1e3);
}

fn main() {
    println!(
        "| extreme | setting | outcome | flow steps | HSMAC sweeps | wall time (ms) | actuation error vs reduced |"
    );
    println!("|---|---|---|---|---|---|---|");
    for (name, text) in cases() {
        let mut base = spec_of(&text);
        base.fidelity = sim::Fidelity::Full;
        base.beam_mode = sim::BeamMode::QuasiStatic;
        let reference = sim::run(&ValveSpec { fidelity: sim::Fidelity::Reduced, ..base.clone() })
            .ok()
            .and_then(|r| r.actuation_time);
        for cells in [10, 50, 200, 1000] {
            for fraction in [0.5, 0.125, 0.03] {
                let mut s = base.clone();
                (s.cells, s.beam_nodes, s.hsmac.max_cell_fraction) = (cells, cells.min(200), fraction);
                row(name, &format!("cells {cells}, max_cell_fraction {fraction}"), &s, reference);
            }
        }
        // The literal sweeps on the 150 mm channel stop with flow-pressure after 2 700–4 300 steps
        // and take 48–805 s a row (measured once, BENCHMARKS.md); the bench leaves them out.
        if name.starts_with("150 mm") {
            continue;
        }
        for omega in [0.5, 1.0, 1.9] {
            for tolerance in [1e-6, 1e-12] {
                let mut s = base.clone();
                (s.cells, s.beam_nodes) = (50, 50);
                s.hsmac.predictor = false;
                (s.hsmac.omega, s.hsmac.divergence_tolerance, s.hsmac.max_sweeps) = (omega, tolerance, 20_000);
                row(
                    name,
                    &format!("literal sweeps, cells 50, omega {omega}, tolerance {tolerance:.0e}"),
                    &s,
                    reference,
                );
            }
        }
    }
}

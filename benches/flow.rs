//! Run time against error of the HSMAC flow solver and the exact reduced model on the seed
//! design (issue 3). Prints a markdown table for BENCHMARKS.md.
//!
//! `cargo bench --bench flow`. Times are medians of repeated runs on one core; compare rows
//! by ratio, since the machine is shared.

use std::path::Path;

#[path = "support/timing.rs"]
mod timing;

use bmac::analytic;
use bmac::design::Catalog;
use bmac::flow::hsmac::HsmacSettings;
use bmac::flow::WashburnPath;
use bmac::sim::coupled;
use timing::median_time;

/// The closed form's row: its time to evaluate and its error against `l² = ψ t`.
fn reduced_row(spec: &bmac::sim::ValveSpec, psi: f64, exact_full: f64) {
    let reduced = median_time(
        || {
            std::hint::black_box(WashburnPath::new(&spec.path, 0.0).full_wet_time());
        },
        0.5,
    );
    let w = WashburnPath::new(&spec.path, 0.0);
    let front = analytic::washburn_front(psi, 1.0);
    println!(
        "| washburn-exact | - | - | - | {:.5} | 0 | 0 | {:.1e} | {:.1e} |",
        reduced * 1e3,
        (w.position_at(1.0) - front).abs() / front,
        (w.full_wet_time() - exact_full).abs() / exact_full
    );
}

/// One HSMAC row: time to full wetting, counters and errors.
fn hsmac_row(spec: &bmac::sim::ValveSpec, (cells, tol, predictor): (usize, f64, bool), psi: f64, exact_full: f64) {
    let mut s = spec.clone();
    s.cells = cells;
    s.t_end = 100.0;
    let omega = if predictor { 1.0 } else { 2.0 / (1.0 + (std::f64::consts::PI / cells as f64).sin()) };
    s.hsmac = HsmacSettings { divergence_tolerance: tol, predictor, omega, ..HsmacSettings::default() };
    let budget = if predictor { 1.0 } else { 0.1 };
    let wall = median_time(|| drop(std::hint::black_box(coupled::flow_only(&s, &[]))), budget);
    let (flow, _) = coupled::flow_only(&s, &[]);
    let full = flow.full_wet_time.expect("wets");
    let worst = (0..=400)
        .map(|k| {
            let t = 1.0 + (full - 1.0) * k as f64 / 400.0;
            let exact = analytic::washburn_front(psi, t);
            (flow.position_at(t) - exact).abs() / exact
        })
        .fold(0.0, f64::max);
    println!(
        "| hsmac | {cells} | {tol:.0e} | {predictor} | {:.3} | {} | {} | {worst:.2e} | {:.2e} |",
        wall * 1e3,
        flow.counters.steps,
        flow.counters.sweeps,
        (full - exact_full).abs() / exact_full
    );
}

fn main() {
    let design = bmac::design::load(Path::new("designs/seed-bmac.toml"), &Catalog::builtin()).expect("seed design");
    let spec = design.spec;
    let psi = spec.path.segments[0].medium.washburn();
    let exact_full = 0.02f64.powi(2) / psi;
    println!("| model | cells | tolerance | predictor | wall time to full wetting (ms) | steps | HSMAC sweeps | max front error t >= 1 s | full-wetting time error |");
    println!("|---|---|---|---|---|---|---|---|---|");
    reduced_row(&spec, psi, exact_full);
    let cases = [
        (50, 1e-12, true),
        (100, 1e-12, true),
        (200, 1e-12, true),
        (400, 1e-12, true),
        (800, 1e-12, true),
        (3200, 1e-12, true),
        (200, 1e-6, false),
        (200, 1e-9, false),
        (50, 1e-12, false),
        (100, 1e-12, false),
    ];
    for case in cases {
        hsmac_row(&spec, case, psi, exact_full);
    }
}

//! The coupled HSMAC–FDM model on the seed design against a baseline that follows the seed
//! literally (issue 4): flow steps at the explicit drag limit `Δt = ρk/μ` with the seed's HSMAC
//! iteration (no predictor), and dense Gaussian elimination of the beam at every step; and the
//! work budget's check and scaling (issue 7).
//!
//! `cargo bench --bench coupled`. The baseline cannot run to full wetting here (it needs
//! `t_full / Δt` ≈ 2.4·10⁷ steps), so its cost per step is measured over a window of steps
//! in the same run and multiplied by the step count it needs; both use the same grid, so
//! their spatial error is equal and the baseline's tiny steps only lower its time error.

use std::path::Path;
use std::time::Instant;

use bmac::beam::fdm::{self, NodalBeam, SolveTerms};
use bmac::design::Catalog;
use bmac::flow::grid::Grid;
use bmac::flow::hsmac::{HsmacSettings, HsmacSolver};
use bmac::sim::{self, coupled, strip::StripModel, ValveSpec};

fn median(mut f: impl FnMut() -> f64, reps: usize) -> f64 {
    let mut v: Vec<f64> = (0..reps).map(|_| f()).collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn timed(f: impl FnOnce()) -> f64 {
    let t = Instant::now();
    f();
    t.elapsed().as_secs_f64()
}

fn dense_solve(beam: &NodalBeam) -> f64 {
    let (band, b) = fdm::assemble(beam, &SolveTerms::default());
    let n = band.size();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| band.get(i, j));
    let x = a.lu().solve(&nalgebra::DVector::from_vec(b)).expect("nonsingular");
    x[2 * (beam.nodes() - 1)]
}

/// The coupled model at several resolutions against the reduced one; returns its time at 200.
fn coupled_table(spec: &ValveSpec, reduced: &sim::RunResult) -> f64 {
    println!("| cells | coupled wall time to full wetting (ms) | steps | beam solves | actuation error vs reduced | max travel error vs reduced |");
    println!("|---|---|---|---|---|---|");
    let mut at_200 = f64::NAN;
    for cells in [50, 100, 200, 400, 800] {
        let mut s = spec.clone();
        (s.cells, s.beam_nodes) = (cells, cells);
        let wall = median(|| timed(|| drop(std::hint::black_box(sim::run(&s).expect("runs")))), 15);
        if cells == 200 {
            at_200 = wall;
        }
        let r = sim::run(&s).expect("runs");
        let (ta, tr) = (r.actuation_time.unwrap(), reduced.actuation_time.unwrap());
        println!(
            "| {cells} | {:.3} | {} | {} | {:.2e} | {:.2e} |",
            wall * 1e3,
            r.counters.steps,
            r.counters.beam_solves,
            (ta - tr).abs() / tr,
            (r.tip_travel_max - reduced.tip_travel_max).abs() / reduced.tip_travel_max,
        );
    }
    at_200
}

/// The literal baseline at 200 cells, per step, measured over a window: (per step, dense, banded).
fn literal_baseline(spec: &ValveSpec) -> (f64, f64, f64) {
    let m = spec.path.segments[0].medium;
    let tau = m.density * m.permeability / m.viscosity;
    let strip = StripModel::new(spec);
    let settings = HsmacSettings { predictor: false, omega: 1.9, fixed_step: Some(tau), ..HsmacSettings::default() };
    let window = 300usize;
    let per_step = median(
        || {
            let grid = Grid::new(&spec.path, spec.cells);
            let mut solver = HsmacSolver::new(grid, coupled::flow_conditions(spec), settings);
            // From t = 0; the dense beam solve, which dominates each step, costs the same
            // wherever the front is.
            timed(|| {
                for _ in 0..window {
                    solver.step(1e9).expect("step");
                    let beam = NodalBeam::new(&strip.profile(solver.front_position(), solver.front_flux()), spec.cells);
                    std::hint::black_box(dense_solve(&beam));
                }
            }) / window as f64
        },
        3,
    );
    let beam = NodalBeam::new(&strip.profile(0.01, 0.0), spec.cells);
    let dense = median(
        || {
            timed(|| {
                std::hint::black_box(dense_solve(&beam));
            })
        },
        5,
    );
    let banded =
        median(|| timed(|| drop(std::hint::black_box(fdm::solve(&beam, &SolveTerms::default()).expect("solves")))), 51);
    (per_step, dense, banded)
}

/// The work budget: the cost of the check, and how the quasi-static full model scales.
fn budget_rows(spec: &ValveSpec) {
    let options = sim::RunOptions::default();
    let check = median(|| timed(|| drop(std::hint::black_box(sim::plan(spec, &options).expect("plans")))), 101);
    println!(
        "| budget check (sim::plan of the full seed run: reduced events, model choice, work estimate) | {:.1} us |",
        check * 1e6
    );
    for cells in [10_000, 100_000] {
        let mut s = spec.clone();
        (s.cells, s.beam_nodes) = (cells, cells);
        let work = sim::plan(&s, &options).expect("within budget").work;
        let wall = timed(|| drop(sim::run(&s).expect("runs")));
        println!("| full quasi-static run at {cells} cells: estimated work / wall time | {work:.2e} node-steps / {wall:.2} s |");
    }
    let mut s = spec.clone();
    (s.cells, s.beam_nodes, s.beam_mode) = (100_000, 100_000, sim::BeamMode::Dynamic);
    // Its steps follow the transient (issue 18), so it is within the budget: planned, not run.
    match sim::plan(&s, &options) {
        Ok(plan) => println!(
            "| dynamic run at 100 000 nodes: estimated work | {:.2e} node-steps, within the budget |",
            plan.work
        ),
        Err(refused) => println!("| dynamic run at 100 000 nodes | refused up front: {refused} |"),
    }
}

fn main() {
    let mut spec = bmac::design::load(Path::new("designs/seed-bmac.toml"), &Catalog::builtin()).expect("seed").spec;
    spec.fidelity = sim::Fidelity::Full;
    let reduced = sim::run(&ValveSpec { fidelity: sim::Fidelity::Reduced, ..spec.clone() }).expect("reduced");
    let coupled = coupled_table(&spec, &reduced);
    let (per_step, dense, banded) = literal_baseline(&spec);
    let literal_steps = (reduced.full_wet_time.expect("wets") / 1.9924e-6).ceil();
    let projected = per_step * literal_steps;
    println!();
    println!("| quantity (200 cells) | value |");
    println!("|---|---|");
    println!("| coupled model, full wetting | {:.3} ms |", coupled * 1e3);
    println!("| literal baseline, per step (explicit-limit flow step + dense beam solve) | {:.3} ms |", per_step * 1e3);
    println!("| literal baseline, steps to full wetting (t_full / (rho k / mu)) | {literal_steps:.3e} |");
    println!("| literal baseline, projected time to full wetting | {projected:.3e} s |");
    println!("| ratio literal / coupled | {:.2e} |", projected / coupled);
    println!("| dense beam solve (nalgebra LU) | {:.3} ms |", dense * 1e3);
    println!("| banded beam solve | {:.4} ms |", banded * 1e3);
    println!("| ratio dense / banded per solve | {:.0} |", dense / banded);
    budget_rows(&spec);
}

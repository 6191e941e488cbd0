//! The coupled HSMAC–FDM model on the seed design against a baseline that follows the seed
//! literally (issue 4): flow steps at the explicit drag limit `Δt = ρk/μ` with the seed's HSMAC
//! iteration (no predictor), and dense Gaussian elimination of the beam at every step.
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
use bmac::sim::{self, coupled, strip::StripModel};

fn median(mut f: impl FnMut() -> f64, reps: usize) -> f64 {
    let mut v: Vec<f64> = (0..reps).map(|_| f()).collect();
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn dense_solve(beam: &NodalBeam) -> f64 {
    let (band, b) = fdm::assemble(beam, &SolveTerms::default());
    let n = band.size();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| band.get(i, j));
    let x = a.lu().solve(&nalgebra::DVector::from_vec(b)).expect("nonsingular");
    x[2 * (beam.nodes() - 1)]
}

fn main() {
    let mut spec = bmac::design::load(Path::new("designs/seed-bmac.toml"), &Catalog::builtin()).expect("seed").spec;
    spec.fidelity = sim::Fidelity::Full;
    let reduced = {
        let mut s = spec.clone();
        s.fidelity = sim::Fidelity::Reduced;
        sim::run(&s).expect("reduced")
    };
    println!("| cells | coupled wall time to full wetting (ms) | steps | beam solves | actuation error vs reduced | max travel error vs reduced |");
    println!("|---|---|---|---|---|---|");
    let mut coupled = f64::NAN;
    for cells in [50, 100, 200, 400] {
        let mut s = spec.clone();
        s.cells = cells;
        let wall = median(
            || {
                let t = Instant::now();
                std::hint::black_box(sim::run(&s).expect("runs"));
                t.elapsed().as_secs_f64()
            },
            15,
        );
        if cells == 200 {
            coupled = wall;
        }
        let r = sim::run(&s).expect("runs");
        println!(
            "| {cells} | {:.3} | {} | {} | {:.2e} | {:.2e} |",
            wall * 1e3,
            r.counters.steps,
            r.counters.beam_solves,
            (r.actuation_time.unwrap() - reduced.actuation_time.unwrap()).abs() / reduced.actuation_time.unwrap(),
            (r.tip_travel_max - reduced.tip_travel_max).abs() / reduced.tip_travel_max,
        );
    }

    // The literal baseline at 200 cells, per step, measured over a window.
    spec.cells = 200;
    let m = spec.path.segments[0].medium;
    let tau = m.density * m.permeability / m.viscosity;
    let full_wet = reduced.full_wet_time.expect("wets");
    let literal_steps = (full_wet / tau).ceil();
    let window = 300usize;
    let strip = StripModel::new(&spec);
    let settings = HsmacSettings { predictor: false, omega: 1.9, fixed_step: Some(tau), ..HsmacSettings::default() };
    let per_step = median(
        || {
            let mut solver =
                HsmacSolver::new(Grid::new(&spec.path, spec.cells), coupled::flow_conditions(&spec), settings);
            // From t = 0; the dense beam solve, which dominates each step, costs the same
            // wherever the front is.
            let t = Instant::now();
            for _ in 0..window {
                solver.step(1e9).expect("step");
                let l = solver.front_position();
                let beam = NodalBeam::new(&strip.profile(l, solver.front_flux()), spec.cells);
                std::hint::black_box(dense_solve(&beam));
            }
            t.elapsed().as_secs_f64() / window as f64
        },
        3,
    );
    let beam_only = median(
        || {
            let beam = NodalBeam::new(&strip.profile(0.01, 0.0), spec.cells);
            let t = Instant::now();
            std::hint::black_box(dense_solve(&beam));
            t.elapsed().as_secs_f64()
        },
        5,
    );
    let banded = median(
        || {
            let beam = NodalBeam::new(&strip.profile(0.01, 0.0), spec.cells);
            let t = Instant::now();
            std::hint::black_box(fdm::solve(&beam, &SolveTerms::default()).expect("solves"));
            t.elapsed().as_secs_f64()
        },
        51,
    );
    let projected = per_step * literal_steps;
    println!();
    println!("| quantity (200 cells) | value |");
    println!("|---|---|");
    println!("| coupled model, full wetting | {:.3} ms |", coupled * 1e3);
    println!("| literal baseline, per step (explicit-limit flow step + dense beam solve) | {:.3} ms |", per_step * 1e3);
    println!("| literal baseline, steps to full wetting (t_full / (rho k / mu)) | {literal_steps:.3e} |");
    println!("| literal baseline, projected time to full wetting | {:.3e} s |", projected);
    println!("| ratio literal / coupled | {:.2e} |", projected / coupled);
    println!("| dense beam solve (nalgebra LU) | {:.3} ms |", beam_only * 1e3);
    println!("| banded beam solve | {:.4} ms |", banded * 1e3);
    println!("| ratio dense / banded per solve | {:.0} |", beam_only / banded);
}

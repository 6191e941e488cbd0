//! Run time against error (issue 12): the seed design and the two shipped valve designs, and
//! variants that need the full model or exercise what the reduced model now represents exactly
//! (inertia on a coarse short strip, the strip's dynamics at ψ = 200 mm²/s, an incline, an
//! inlet head, an axial load), at every fidelity, sweeping the discretisation.
//!
//! `cargo bench --bench accuracy`. For each setting: the median wall time of repeated runs
//! through `sim::plan(..).run(..)` (the planning included, as `bmac run` pays it), and the
//! relative error of the actuation time and of the maximum travel against the case's reference:
//! - the reduced model where it is exact: closed-form arcs without loads;
//! - Richardson extrapolation where it is not: of the reduced model in `beam_nodes` where dead
//!   loads make its strip an elastica on a grid, and of the full model in `cells` where inertia
//!   or the strip's dynamics change the answer (the reduced model neglects them).
//!
//! Observed orders are `log2(e_N / e_2N)` between successive refinements of one sweep.
//!
//! Also the literal-seed baseline (explicit flow at `Δt = ρk/μ`, the seed's HSMAC sweeps
//! without the predictor, dense Gaussian elimination of the linear beam at every step), run for
//! real to actuation on a 2 mm strip, and projected (its per-step cost, measured over a window,
//! times its step count) for the full seed run.
//!
//! Writes `accuracy.csv` and one log-log plot per case (error against wall time, one line per
//! fidelity, the `auto` setting marked) into `$CARGO_TARGET_DIR/accuracy/` (`target/accuracy/`),
//! and prints the tables of BENCHMARKS.md.

use std::path::{Path, PathBuf};
use std::time::Instant;

use bmac::beam::fdm::{self, NodalBeam, SolveTerms};
use bmac::design::apply::{KeyValue, KeyedDesign};
use bmac::design::Catalog;
use bmac::flow::grid::Grid;
use bmac::flow::hsmac::{HsmacSettings, HsmacSolver};
use bmac::output::plot::{write_chart, Draw, LineChart, Series};
use bmac::sim::{self, coupled, strip::StripModel, BeamMode, Fidelity, RunOptions, ValveSpec};

/// Relative errors below this are plotted at it (the reduced model's exact answers).
const FLOOR: f64 = 1e-16;

fn timed<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = Instant::now();
    let out = f();
    (out, t.elapsed().as_secs_f64())
}

/// One measured setting.
#[derive(Debug, Clone)]
struct Point {
    case: &'static str,
    line: String,
    setting: String,
    wall: f64,
    reps: usize,
    actuation: Option<f64>,
    travel: f64,
    actuation_error: Option<f64>,
    travel_error: Option<f64>,
    order: Option<f64>,
    auto: bool,
    model: String,
}

impl Point {
    /// The error plotted and ranked: the larger of the two relative errors measured.
    fn error(&self) -> Option<f64> {
        match (self.actuation_error, self.travel_error) {
            (Some(a), Some(t)) => Some(a.max(t)),
            (a, t) => a.or(t),
        }
    }
}

/// A run of `spec`: median wall time over repetitions (more for fast runs), and its result.
fn measure(spec: &ValveSpec, stop_at_actuation: bool) -> (sim::RunResult, f64, usize) {
    let options = RunOptions { stop_at_actuation, ..RunOptions::default() };
    let run = || sim::plan(spec, &options).expect("within the budget").run(&options).0;
    let (first, once) = timed(run);
    if !first.status.is_ok() {
        // A failed run is a result too: reported with its typed status, not measured further.
        eprintln!("FAILED: {}: {:?}", first.fidelity_reason, first.status);
        return (first, once, 1);
    }
    let reps = if once < 2e-3 {
        41
    } else if once < 0.05 {
        9
    } else if once < 0.5 {
        3
    } else {
        1
    };
    let mut times: Vec<f64> = std::iter::once(once).chain((1..reps).map(|_| timed(run).1)).collect();
    times.sort_by(f64::total_cmp);
    (first, times[times.len() / 2], reps)
}

/// Richardson extrapolation of the last three values of a sequence refined by 2 each time:
/// `(limit, observed order)`.
fn richardson(v: &[f64]) -> (f64, f64) {
    let n = v.len();
    let (a, b, c) = (v[n - 3], v[n - 2], v[n - 1]);
    let p = ((a - b) / (b - c)).abs().log2();
    (c + (c - b) / (2f64.powf(p) - 1.0), p)
}

/// The reference of a case: actuation time and maximum travel, and how they were found.
#[derive(Debug, Clone)]
struct Reference {
    actuation: Option<f64>,
    travel: Option<f64>,
    how: String,
}

/// A case: a base design, keys set on it, the reference policy, the lines to run.
struct Case {
    name: &'static str,
    what: &'static str,
    spec: ValveSpec,
    /// Stop the full model at actuation (then only the actuation error is measured).
    stop: bool,
    /// Reference: `Exact` (reduced closed form), `ReducedNodes` or `FullCells`.
    reference: Policy,
    dynamic: bool,
    sweeps: bool,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Policy {
    Exact,
    ReducedNodes,
    FullCells(BeamMode),
}

fn spec_of(design: &str, keys: &[(&str, KeyValue)]) -> ValveSpec {
    let catalog = Catalog::builtin();
    let d = bmac::design::load(Path::new(design), &catalog).expect("design");
    let keyed = KeyedDesign { design: &d, catalog: &catalog };
    let mut inputs = d.inputs.clone();
    for (k, v) in keys {
        keyed.apply(&mut inputs, k, *v).unwrap_or_else(|e| panic!("{k}: {e}"));
    }
    inputs.spec()
}

/// The full model at `cells` cells in `mode`. Where the reference is the full model itself
/// (`fixed_start`), the initial wet length `initial_fill · L/cells` is held at the one of 200
/// cells (the default grid), so that refining the grid does not change the initial condition:
/// the seed's momentum balance `ρ l du/dt` makes the early front depend on it (logarithmically).
fn full_spec(spec: &ValveSpec, cells: usize, mode: BeamMode, fixed_start: bool) -> ValveSpec {
    with(spec, |s| {
        s.fidelity = Fidelity::Full;
        s.beam_mode = mode;
        s.cells = cells;
        s.beam_nodes = cells;
        if fixed_start {
            s.hsmac.initial_fill = spec.hsmac.initial_fill * cells as f64 / 200.0;
        }
    })
}

fn with(spec: &ValveSpec, f: impl FnOnce(&mut ValveSpec)) -> ValveSpec {
    let mut s = spec.clone();
    f(&mut s);
    s
}

fn rel(a: f64, b: f64) -> f64 {
    ((a - b) / b).abs()
}

/// The actuation time of the front ODE that HSMAC integrates on a uniform level strip (seed
/// eq. 6 over the wet column, `ρ l du/dt = P_c − μ l u/k`, `dl/dt = u/φ`, from rest at the
/// initial wet length of 200 cells), by RK4 (`analytic::inertial_front`) and bisection to the
/// reduced model's wetted length at actuation: an independent check of the Richardson limit.
fn ode_actuation(spec: &ValveSpec, start_scale: f64) -> Option<f64> {
    if spec.path.segments.len() != 1 || spec.inlet_pressure != 0.0 || spec.path.strip().incline != 0.0 {
        return None;
    }
    let model = sim::ReducedModel::new(spec);
    let l_act = sim::reduced::events(&model, spec.gap, spec.t_end).actuation_wetted?;
    let m = spec.path.segments[0].medium;
    let l0 = start_scale * spec.hsmac.initial_fill * spec.strip_length / 200.0;
    let front = |t: f64| {
        bmac::analytic::inertial_front(
            m.density,
            m.viscosity,
            m.permeability,
            m.porosity,
            m.capillary_pressure,
            l0,
            t,
            400_000,
        )
    };
    let (mut lo, mut hi) = (0.0, 2.0 * model.time_at_wetted_length(l_act));
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if front(mid) < l_act {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Some(0.5 * (lo + hi))
}

fn reference(case: &Case) -> Reference {
    let reduced = |nodes: usize| {
        sim::run(&with(&case.spec, |s| {
            s.fidelity = Fidelity::Reduced;
            s.beam_nodes = nodes;
        }))
        .expect("reduced")
    };
    match case.reference {
        Policy::Exact => {
            let r = reduced(case.spec.beam_nodes);
            Reference {
                actuation: r.actuation_time,
                travel: Some(r.tip_travel_max),
                how: "reduced model (closed-form arcs, exact)".into(),
            }
        }
        Policy::ReducedNodes => {
            let runs: Vec<sim::RunResult> = [1600, 3200, 6400].iter().map(|&n| reduced(n)).collect();
            let acts: Vec<f64> = runs.iter().filter_map(|r| r.actuation_time).collect();
            let travels: Vec<f64> = runs.iter().map(|r| r.tip_travel_max).collect();
            let (ta, pa) = if acts.len() == 3 { richardson(&acts) } else { (f64::NAN, f64::NAN) };
            let (tt, pt) = richardson(&travels);
            Reference {
                actuation: (acts.len() == 3).then_some(ta),
                travel: Some(tt),
                how: format!(
                    "Richardson extrapolation of the reduced model (elastica) over beam_nodes 1600/3200/6400 (orders {pa:.2}, {pt:.2})"
                ),
            }
        }
        Policy::FullCells(mode) => {
            let cells = [200, 400, 800];
            let runs: Vec<sim::RunResult> =
                cells.iter().map(|&n| measure(&full_spec(&case.spec, n, mode, true), case.stop).0).collect();
            let acts: Vec<f64> = runs.iter().map(|r| r.actuation_time.expect("closes")).collect();
            let (ta, pa) = richardson(&acts);
            let travel = (!case.stop).then(|| richardson(&runs.iter().map(|r| r.tip_travel_max).collect::<Vec<_>>()));
            let ode = if mode == BeamMode::QuasiStatic { ode_actuation(&case.spec, 1.0) } else { None };
            let ode10 = if mode == BeamMode::QuasiStatic { ode_actuation(&case.spec, 10.0) } else { None };
            if let (Some(t), Some(t10)) = (ode, ode10) {
                // The front ODE is the model HSMAC discretises: where it is available it is the
                // reference, and the Richardson value is reported beside it.
                return Reference {
                    actuation: Some(t),
                    travel: travel.map(|t| t.0),
                    how: format!(
                        "the front ODE of the full model (seed eq. 6 over the wet column, rho l du/dt = P_c - mu l u/k, from rest at the 200-cell initial wet length l0) by RK4: {t:.9} s ({t10:.9} s from 10 l0); Richardson of HSMAC over cells 200/400/800 at that l0 gives {ta:.9} s (order {pa:.2}), {:.1e} from the ODE",
                        rel(ta, t)
                    ),
                };
            }
            Reference {
                actuation: Some(ta),
                travel: travel.map(|t| t.0),
                how: format!(
                    "Richardson extrapolation of the full model ({}) over cells 200/400/800, initial wet length held at 200 cells' (actuation order {pa:.2}{}){}",
                    if mode == BeamMode::Dynamic { "dynamic" } else { "quasi-static" },
                    travel.map_or(String::new(), |t| format!(", travel order {:.2}", t.1)),
                    ode.map_or(String::new(), |t| format!(
                        "; the front ODE by RK4 gives {t:.9} s ({:.1e} from the extrapolation)",
                        rel(ta, t)
                    ))
                ),
            }
        }
    }
}

fn point(case: &Case, reference: &Reference, line: &str, setting: String, spec: &ValveSpec, auto: bool) -> Point {
    let (r, wall, reps) = measure(spec, case.stop);
    let failed = r.status.kind();
    let actuation_error = match (r.actuation_time.filter(|_| failed.is_none()), reference.actuation) {
        (Some(t), Some(t0)) => Some(rel(t, t0).max(FLOOR)),
        _ => None,
    };
    let travel_error = if case.stop || failed.is_some() {
        None
    } else {
        reference.travel.map(|t0| rel(r.tip_travel_max, t0).max(FLOOR))
    };
    Point {
        case: case.name,
        line: line.into(),
        setting,
        wall,
        reps,
        actuation: r.actuation_time,
        travel: r.tip_travel_max,
        actuation_error,
        travel_error,
        order: None,
        auto,
        model: match failed {
            None => format!("{}/{}", r.flow_model.name(), r.beam_model.name()),
            Some(kind) => format!("{}/{} FAILED: {kind}", r.flow_model.name(), r.beam_model.name()),
        },
    }
}

/// Observed orders along one sweep (refined by 2 each time).
fn with_orders(mut points: Vec<Point>) -> Vec<Point> {
    for k in 1..points.len() {
        if let (Some(a), Some(b)) = (points[k - 1].error(), points[k].error()) {
            if a > FLOOR && b > FLOOR {
                points[k].order = Some((a / b).log2());
            }
        }
    }
    points
}

fn run_case(case: &Case) -> (Reference, Vec<Point>) {
    let reference = reference(case);
    eprintln!("{}: reference {:?}", case.name, reference);
    let mut points = Vec::new();
    // The auto setting, as a user runs the design.
    let auto = with(&case.spec, |s| s.fidelity = Fidelity::Auto);
    points.push(point(case, &reference, "auto", "design defaults, fidelity = auto".into(), &auto, true));
    // Reduced: one point, or a beam_nodes sweep where the strip is an elastica.
    let loaded = sim::ReducedModel::new(&case.spec).is_loaded();
    let nodes: Vec<usize> = if loaded { vec![25, 50, 100, 200, 400, 800] } else { vec![case.spec.beam_nodes] };
    let reduced: Vec<Point> = nodes
        .iter()
        .map(|&n| {
            let s = with(&case.spec, |s| {
                s.fidelity = Fidelity::Reduced;
                s.beam_nodes = n;
            });
            point(case, &reference, "reduced", format!("beam_nodes {n}"), &s, false)
        })
        .collect();
    points.extend(with_orders(reduced));
    let fixed = matches!(case.reference, Policy::FullCells(_));
    let full = |cells: usize, mode: BeamMode, f: &dyn Fn(&mut ValveSpec)| {
        with(&full_spec(&case.spec, cells, mode, fixed), |s| f(s))
    };
    let cells = [25, 50, 100, 200, 400, 800];
    let qs: Vec<Point> = cells
        .iter()
        .map(|&n| {
            let s = full(n, BeamMode::QuasiStatic, &|_| {});
            point(case, &reference, "full quasi-static: cells", format!("cells {n}"), &s, false)
        })
        .collect();
    points.extend(with_orders(qs));
    if case.sweeps {
        let fractions = [0.5, 0.25, 0.125, 0.0625];
        let step: Vec<Point> = fractions
            .iter()
            .map(|&f| {
                let s = full(100, BeamMode::QuasiStatic, &|s| s.hsmac.max_cell_fraction = f);
                point(
                    case,
                    &reference,
                    "full quasi-static: step bound",
                    format!("cells 100, max_cell_fraction {f}"),
                    &s,
                    false,
                )
            })
            .collect();
        points.extend(with_orders(step));
        let tolerances = [1e-3, 1e-6, 1e-9];
        let omega = 2.0 / (1.0 + (std::f64::consts::PI / 50.0).sin());
        for tol in tolerances {
            let s = full(50, BeamMode::QuasiStatic, &|s| {
                s.hsmac.predictor = false;
                s.hsmac.omega = omega;
                s.hsmac.divergence_tolerance = tol;
            });
            points.push(point(
                case,
                &reference,
                "full quasi-static: literal sweeps, tolerance",
                format!("cells 50, predictor off, omega {omega:.3}, tolerance {tol:e}"),
                &s,
                false,
            ));
        }
    }
    if case.dynamic {
        let dynamic_cells: &[usize] = if case.stop { &[25, 50, 100, 200, 400] } else { &[25, 50, 100] };
        let dynamic: Vec<Point> = dynamic_cells
            .iter()
            .map(|&n| {
                let s = full(n, BeamMode::Dynamic, &|_| {});
                point(case, &reference, "full dynamic: cells", format!("cells {n}"), &s, false)
            })
            .collect();
        points.extend(with_orders(dynamic));
    }
    (reference, points)
}

fn dense_tip(beam: &NodalBeam) -> f64 {
    let (band, b) = fdm::assemble(beam, &SolveTerms::default());
    let n = band.size();
    let a = nalgebra::DMatrix::from_fn(n, n, |i, j| band.get(i, j));
    let x = a.lu().solve(&nalgebra::DVector::from_vec(b)).expect("nonsingular");
    x[2 * (beam.nodes() - 1)]
}

/// The literal-seed baseline to actuation: explicit flow steps at `ρk/μ`, SOR sweeps at the
/// optimal ω without the predictor, and a dense solve of the linear beam at every step; the
/// actuation is where the tip deflection `w` crosses the gap, interpolated between steps.
/// Returns (actuation time, steps, wall time).
fn literal_run(spec: &ValveSpec, window: Option<usize>) -> (f64, u64, f64) {
    let m = spec.path.segments[0].medium;
    let tau = m.density * m.permeability / m.viscosity;
    let strip = StripModel::new(spec);
    let omega = 2.0 / (1.0 + (std::f64::consts::PI / spec.cells as f64).sin());
    let settings = HsmacSettings {
        predictor: false,
        omega,
        fixed_step: Some(tau),
        divergence_tolerance: 1e-9,
        initial_fill: spec.hsmac.initial_fill,
        max_steps: u64::MAX,
        ..HsmacSettings::default()
    };
    let grid = Grid::new(&spec.path, spec.cells);
    let mut solver = HsmacSolver::new(grid, coupled::flow_conditions(spec), settings);
    let started = Instant::now();
    let (mut t0, mut w0, mut steps) = (0.0, 0.0, 0u64);
    loop {
        solver.step(1e9).expect("literal step");
        steps += 1;
        let l = solver.front_position().min(strip.length);
        let beam = NodalBeam::new(&strip.profile(l, solver.front_flux()), spec.cells);
        let w = dense_tip(&beam);
        let t = solver.time();
        if window.is_some_and(|n| steps as usize >= n) {
            return (f64::NAN, steps, started.elapsed().as_secs_f64());
        }
        if w >= spec.gap {
            let ta = t0 + (spec.gap - w0) / (w - w0) * (t - t0);
            return (ta, steps, started.elapsed().as_secs_f64());
        }
        (t0, w0) = (t, w);
    }
}

/// The literal baseline: measured runs on a 2 mm strip, the corrected full model on the same
/// strip, and the projection for the full seed run.
fn literal(seed: &ValveSpec) -> (Vec<Point>, Reference, Vec<String>) {
    let n = |v: f64| KeyValue::Number(v);
    let short = spec_of(
        "designs/seed-bmac.toml",
        &[("strip.length_mm", n(2.0)), ("valve.gap_mm", n(0.04)), ("solver.t_end_s", n(0.5))],
    );
    let case = Case {
        name: "short-strip",
        what: "the seed strip cut to 2 mm, 0.04 mm gap (the literal baseline can run it)",
        spec: short.clone(),
        stop: true,
        reference: Policy::FullCells(BeamMode::QuasiStatic),
        dynamic: false,
        sweeps: false,
    };
    let reference = reference(&case);
    let t_ref = reference.actuation.expect("closes");
    let mut points = Vec::new();
    let mut qs = Vec::new();
    for n in [10, 20, 40, 80] {
        let s = full_spec(&short, n, BeamMode::QuasiStatic, true);
        qs.push(point(&case, &reference, "full quasi-static: cells", format!("cells {n}"), &s, false));
    }
    points.extend(with_orders(qs));
    let reduced = with(&short, |s| s.fidelity = Fidelity::Reduced);
    points.push(point(&case, &reference, "reduced", "closed form".into(), &reduced, false));
    points.push(point(
        &case,
        &reference,
        "auto",
        "design defaults, fidelity = auto".into(),
        &with(&short, |s| s.fidelity = Fidelity::Auto),
        true,
    ));
    let mut lit = Vec::new();
    for n in [10, 20, 40] {
        let s = with(&short, |s| {
            s.cells = n;
            s.hsmac.initial_fill = short.hsmac.initial_fill * n as f64 / 200.0;
        });
        let (ta, steps, wall) = literal_run(&s, None);
        eprintln!("literal {n} cells: actuation {ta:.6e} s in {steps} steps, {wall:.2} s");
        lit.push(Point {
            case: "short-strip",
            line: "literal seed (measured)".into(),
            setting: format!("cells {n}, {steps} explicit steps"),
            wall,
            reps: 1,
            actuation: Some(ta),
            travel: f64::NAN,
            actuation_error: Some(rel(ta, t_ref).max(FLOOR)),
            travel_error: None,
            order: None,
            auto: false,
            model: "explicit hsmac sweeps / dense linear beam".into(),
        });
    }
    points.extend(with_orders(lit));
    // Projection of the full seed run (200 cells) to full wetting.
    let m = seed.path.segments[0].medium;
    let tau = m.density * m.permeability / m.viscosity;
    let window = 300;
    let mut per_step: Vec<f64> = (0..3).map(|_| literal_run(seed, Some(window)).2 / window as f64).collect();
    per_step.sort_by(f64::total_cmp);
    let reduced_seed = sim::run(&with(seed, |s| s.fidelity = Fidelity::Reduced)).expect("reduced");
    let act = reduced_seed.actuation_time.expect("closes");
    let full_wet = reduced_seed.full_wet_time.expect("wets");
    let notes = vec![
        format!("| literal baseline on the seed strip (200 cells), per step (explicit flow step + SOR sweeps + dense beam solve), measured over {window} steps | {:.3} ms |", per_step[1] * 1e3),
        format!("| literal baseline, steps to actuation / to full wetting (t / (rho k / mu)) | {:.3e} / {:.3e} |", act / tau, full_wet / tau),
        format!("| literal baseline, projected time to actuation / to full wetting | {:.3e} s / {:.3e} s |", per_step[1] * act / tau, per_step[1] * full_wet / tau),
    ];
    (points, reference, notes)
}

fn fmt_opt(v: Option<f64>, f: impl Fn(f64) -> String) -> String {
    v.map_or_else(|| "-".into(), f)
}

fn print_case(name: &str, what: &str, reference: &Reference, points: &[Point]) {
    println!("\n### {name}: {what}\n");
    println!(
        "Reference: {} — actuation {} s, maximum travel {} mm.\n",
        reference.how,
        fmt_opt(reference.actuation, |v| format!("{v:.9}")),
        fmt_opt(reference.travel, |v| format!("{:.7}", v * 1e3))
    );
    println!("| line | setting | model | wall time (ms) | runs | actuation (s) | actuation error | max travel error | order |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for p in points {
        println!(
            "| {}{} | {} | {} | {:.4} | {} | {} | {} | {} | {} |",
            p.line,
            if p.auto { " **(auto)**" } else { "" },
            p.setting,
            p.model,
            p.wall * 1e3,
            p.reps,
            fmt_opt(p.actuation, |v| format!("{v:.7}")),
            fmt_opt(p.actuation_error, |v| format!("{v:.2e}")),
            fmt_opt(p.travel_error, |v| format!("{v:.2e}")),
            fmt_opt(p.order, |v| format!("{v:.2}")),
        );
    }
    let auto = points.iter().find(|p| p.auto).expect("auto point");
    let dominated: Vec<&Point> = points
        .iter()
        .filter(|p| !p.auto)
        .filter(|p| match (p.error(), auto.error()) {
            // Clearly better: 20 % faster and no less accurate, or as fast (within 20 %, the
            // timing noise) and twice as accurate.
            (Some(e), Some(ea)) => (p.wall < 0.8 * auto.wall && e <= ea) || (p.wall <= 1.2 * auto.wall && e < 0.5 * ea),
            _ => false,
        })
        .collect();
    if dominated.is_empty() {
        println!(
            "\nPareto: `auto` ({}, {:.4} ms, error {}) is on the front: no setting is both faster and more accurate.",
            auto.model,
            auto.wall * 1e3,
            fmt_opt(auto.error(), |v| format!("{v:.2e}"))
        );
    } else {
        println!(
            "\nPareto: `auto` ({}, {:.4} ms, error {}) is NOT on the front; dominated by:",
            auto.model,
            auto.wall * 1e3,
            fmt_opt(auto.error(), |v| format!("{v:.2e}"))
        );
        for p in dominated {
            println!(
                "- {} {} ({:.4} ms, error {})",
                p.line,
                p.setting,
                p.wall * 1e3,
                fmt_opt(p.error(), |v| format!("{v:.2e}"))
            );
        }
    }
}

fn plot_case(dir: &Path, name: &str, points: &[Point]) {
    let mut chart = LineChart::new(
        format!("{name}: run time against error"),
        "wall time (s)",
        "relative error (larger of actuation and travel)",
    )
    .log_x()
    .log_y();
    let mut lines: Vec<String> = Vec::new();
    for p in points {
        if !lines.contains(&p.line) {
            lines.push(p.line.clone());
        }
    }
    for line in &lines {
        let pts: Vec<(f64, f64)> = points
            .iter()
            .filter(|p| &p.line == line && !p.auto)
            .filter_map(|p| p.error().map(|e| (p.wall, e)))
            .collect();
        if pts.is_empty() {
            continue;
        }
        chart = chart.with_series(Series::line(line.clone(), pts).drawn(Draw::LineAndMarkers));
    }
    if let Some(a) = points.iter().find(|p| p.auto) {
        if let Some(e) = a.error() {
            chart = chart.with_series(
                Series::markers(format!("auto ({})", a.model), vec![(a.wall, e)])
                    .coloured(bmac::output::plot::Rgb(0, 0, 0)),
            );
        }
    }
    write_chart(dir, &format!("accuracy-{name}"), &chart.into(), true).expect("plot");
}

fn write_csv(path: &Path, points: &[Point]) {
    let mut w = csv::Writer::from_path(path).expect("csv");
    w.write_record([
        "case",
        "line",
        "setting",
        "model",
        "auto",
        "wall_time_s",
        "runs",
        "actuation_time_s",
        "tip_travel_max_m",
        "actuation_error",
        "travel_error",
        "order",
    ])
    .unwrap();
    let o = |v: Option<f64>| v.map_or(String::new(), |v| format!("{v:e}"));
    for p in points {
        w.write_record([
            p.case.to_string(),
            p.line.clone(),
            p.setting.clone(),
            p.model.clone(),
            p.auto.to_string(),
            format!("{:e}", p.wall),
            p.reps.to_string(),
            o(p.actuation),
            format!("{:e}", p.travel),
            o(p.actuation_error),
            o(p.travel_error),
            o(p.order),
        ])
        .unwrap();
    }
    w.flush().unwrap();
}

fn main() {
    let out: PathBuf =
        std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| PathBuf::from("target"), PathBuf::from).join("accuracy");
    std::fs::create_dir_all(&out).unwrap();
    let seed = spec_of("designs/seed-bmac.toml", &[]);
    let n = |v: f64| KeyValue::Number(v);
    let cases = vec![
        Case {
            name: "seed",
            what: "designs/seed-bmac.toml (3 mm gap, no gravity)",
            spec: seed.clone(),
            stop: false,
            reference: Policy::Exact,
            dynamic: true,
            sweeps: true,
        },
        Case {
            name: "assay-a",
            what: "designs/assay-valve-a-wash.toml (10 mm channel, PBS-Tween, tape face down)",
            spec: spec_of("designs/assay-valve-a-wash.toml", &[]),
            stop: false,
            reference: Policy::ReducedNodes,
            dynamic: false,
            sweeps: false,
        },
        Case {
            name: "assay-b",
            what: "designs/assay-valve-b-substrate.toml (two channels, Whatman 1 neck, tape face down)",
            spec: spec_of("designs/assay-valve-b-substrate.toml", &[]),
            stop: false,
            reference: Policy::ReducedNodes,
            dynamic: false,
            sweeps: false,
        },
        Case {
            name: "inertia",
            what: "seed with permeability_m2 = 5e-10 on a 2 mm strip, 0.04 mm gap (flow inertia)",
            spec: spec_of(
                "designs/seed-bmac.toml",
                &[
                    ("paper.permeability_m2", n(5e-10)),
                    ("strip.length_mm", n(2.0)),
                    ("valve.gap_mm", n(0.04)),
                    ("solver.t_end_s", n(1.0)),
                ],
            ),
            stop: false,
            reference: Policy::FullCells(BeamMode::QuasiStatic),
            dynamic: false,
            sweeps: true,
        },
        Case {
            name: "dynamics",
            what: "seed with washburn_mm2_per_s = 200 (the strip's dynamics), stopped at actuation",
            spec: spec_of(
                "designs/seed-bmac.toml",
                &[("paper.washburn_mm2_per_s", n(200.0)), ("solver.t_end_s", n(5.0))],
            ),
            stop: true,
            reference: Policy::FullCells(BeamMode::Dynamic),
            dynamic: true,
            sweeps: false,
        },
        Case {
            name: "incline",
            what: "seed at strip.incline_deg = 30, tape face down (weight across and along)",
            spec: spec_of(
                "designs/seed-bmac.toml",
                &[("strip.incline_deg", n(30.0)), ("environment.gravity", KeyValue::Name("toward-tape"))],
            ),
            stop: false,
            reference: Policy::ReducedNodes,
            dynamic: false,
            sweeps: false,
        },
        Case {
            name: "inlet-head",
            what: "seed with feed.inlet_pressure_pa = 200",
            spec: spec_of("designs/seed-bmac.toml", &[("feed.inlet_pressure_pa", n(200.0))]),
            stop: false,
            reference: Policy::Exact,
            dynamic: false,
            sweeps: false,
        },
        Case {
            name: "axial-load",
            what: "seed with load.axial_tension_n = -1e-3 (compression)",
            spec: spec_of("designs/seed-bmac.toml", &[("load.axial_tension_n", n(-1e-3))]),
            stop: false,
            reference: Policy::ReducedNodes,
            dynamic: false,
            sweeps: false,
        },
    ];
    let only = std::env::var("ACCURACY_CASES").ok();
    let mut all = Vec::new();
    println!("## Run time against error (issue 12)\n");
    for case in &cases {
        if only.as_ref().is_some_and(|o| !o.split(',').any(|c| c == case.name)) {
            continue;
        }
        let (reference, points) = run_case(case);
        print_case(case.name, case.what, &reference, &points);
        plot_case(&out, case.name, &points);
        all.extend(points);
    }
    if only.as_ref().is_none_or(|o| o.split(',').any(|c| c == "short-strip")) {
        let (points, reference, notes) = literal(&seed);
        print_case(
            "short-strip",
            "the seed strip cut to 2 mm, 0.04 mm gap: the literal baseline measured for real",
            &reference,
            &points,
        );
        println!("\n| literal baseline | value |\n|---|---|");
        for note in notes {
            println!("{note}");
        }
        plot_case(&out, "short-strip", &points);
        all.extend(points);
    }
    write_csv(&out.join("accuracy.csv"), &all);
    eprintln!("wrote {}", out.display());
}

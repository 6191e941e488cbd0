//! Issue 19, item 2: every incline depends on the catalog's estimated permeability through
//! `P_c = ψ φ μ / (2k)`. The run says how much (`permeability-estimated`), `[robustness]` can
//! spread `k`, against the closed form of the climbing front.
//!
//! A uniform strip climbing at `α` from a reservoir: `φ dl/dt = (k/μ)(P_c − ρ g sin α l)/l`,
//! so with `a = ψ/2` and `b = kρg sin α/(μφ)`, `t(l) = (l²/a) f(x)`, `x = b l/a`,
//! `f(x) = (−x − ln(1 − x))/x²` (tools/reference/statics.py). At fixed `ψ`, `x ∝ k`, so
//! `d ln t/d ln k = x f'(x)/f(x)` and halving `k` gives `t f(x/2)/f(x)`.

use crate::common;

use bmac::design::apply::{KeyValue, KeyedDesign};
use bmac::design::Catalog;
use bmac::sim::{self, permeability, reduced, ReducedModel, RunOptions};
use common::{parse, rel, seed_with};
use statrs::distribution::{ContinuousCDF, Normal};

/// `f(x) = (−x − ln(1 − x))/x²`.
fn f(x: f64) -> f64 {
    (-x - (-x).ln_1p()) / (x * x)
}

/// `f'(x) = (x/(1 − x) + 2 + 2 ln(1 − x)/x)/x²`.
fn f_prime(x: f64) -> f64 {
    (x / (1.0 - x) + 2.0 + 2.0 * (-x).ln_1p() / x) / (x * x)
}

/// `x = b l/a` of the seed's paper and water at `alpha_deg` for a front at `l` (m), with the
/// permeability scaled by `scale`.
fn x_of(l: f64, alpha_deg: f64, scale: f64) -> f64 {
    let (psi, k, rho, mu, phi, g) = (8.344e-6, 2e-12 * scale, 998.2, 1.002e-3, 0.75, 9.80665);
    let b = k * rho * g * alpha_deg.to_radians().sin() / (mu * phi);
    b * l / (psi / 2.0)
}

/// The seed strip, tape face down, climbing at `alpha` (statics.py case 5).
fn inclined(alpha: f64) -> String {
    seed_with("gravity = \"none\"", &format!("gravity = \"toward-tape\"\npath_incline_deg = {alpha}"))
}

fn warning_of(text: &str) -> Option<sim::Warning> {
    let spec = parse(text).unwrap().spec;
    let plan = sim::plan(&spec, &RunOptions::default()).unwrap();
    plan.choice.warnings.iter().find(|w| w.code == "permeability-estimated").cloned()
}

fn dependences(spec: &sim::ValveSpec) -> Vec<permeability::Dependence> {
    permeability::dependences(spec, &reduced::events(&ReducedModel::new(spec), spec.gap, spec.t_end))
}

#[test]
fn a_30_degree_incline_warns_that_the_estimated_permeability_moves_the_times() {
    // statics.json, case 5 at +30°, on the mid-plane (as computed before the gap was the
    // clearance to the facing surface): actuation at a wetted length of 3.558623528860779 mm;
    // full wetting at 20 mm, 50.0327016 s.
    let spec = sim::ValveSpec { closing_point: sim::ClosingPoint::MidPlane, ..parse(&inclined(30.0)).unwrap().spec };
    let d = dependences(&spec);
    assert_eq!(d.iter().map(|d| d.what).collect::<Vec<_>>(), ["actuation", "full wetting"]);
    for (dep, l) in d.iter().zip([3.558623528860779e-3, 20e-3]) {
        let x = x_of(l, 30.0, 1.0);
        let s = x * f_prime(x) / f(x);
        let (half, double) = (f(x / 2.0) / f(x) - 1.0, f(2.0 * x) / f(x) - 1.0);
        println!(
            "{}: S = {:.6e} (closed form {s:.6e}); halved {:+.4} %, doubled {:+.4} % (closed form {:+.4} %, {:+.4} %)",
            dep.what,
            dep.sensitivity,
            dep.halved_doubled.0 * 100.0,
            dep.halved_doubled.1 * 100.0,
            half * 100.0,
            double * 100.0
        );
        // The central difference's O(h²) and the wetted length's 1e-7: measured 2e-7.
        assert!(rel(dep.sensitivity, s) < 1e-5, "{}: {} vs {s}", dep.what, dep.sensitivity);
        assert!((dep.halved_doubled.0 - half).abs() < 1e-7 && (dep.halved_doubled.1 - double).abs() < 1e-7);
    }
    assert!(rel(d[1].time, 50.032701636907134) < 1e-9);
    // The numbers: halving or doubling k moves full wetting by −2.1 % and +4.6 %.
    assert!((d[1].halved_doubled.0 + 0.0214).abs() < 5e-4 && (d[1].halved_doubled.1 - 0.0462).abs() < 5e-4);
    // Before, no warning; now one, with the larger |S| (full wetting's) as its estimate.
    let w = warning_of(&inclined(30.0)).expect("a permeability-estimated warning");
    println!("{}", w.message);
    assert!(rel(w.estimated_error.unwrap(), d[1].sensitivity) < 1e-12);
    assert!(w.message.contains("the k of the strip") && w.message.contains(&format!("{:.3e}", d[1].sensitivity)));
}

#[test]
fn level_strips_and_given_permeabilities_do_not_warn() {
    // Level, one paper, no inlet head: only k P_c = ψφμ/2 enters, so S is zero to round-off.
    for text in
        [seed_with("t_end_s = 300.0", "t_end_s = 300.0"), seed_with("gravity = \"none\"", "gravity = \"toward-tape\"")]
    {
        assert_eq!(warning_of(&text).map(|w| w.message), None);
        let spec = parse(&text).unwrap().spec;
        assert!(dependences(&spec).iter().all(|d| d.sensitivity.abs() < 1e-12), "{:?}", dependences(&spec));
    }
    // A permeability the design gives is not the catalog's estimate: no warning, and the same
    // hash as the design that takes it from the catalog (the hash is of the inputs alone).
    let given = inclined(30.0).replace("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 2e-12");
    assert_eq!(warning_of(&given).map(|w| w.message), None);
    assert_eq!(parse(&given).unwrap().inputs.hash(), parse(&inclined(30.0)).unwrap().inputs.hash());
    // An inlet head and a channel of another paper make the level front depend on k too.
    let head = seed_with("side = \"clamp\"", "side = \"clamp\"\ninlet_pressure_pa = 200.0");
    assert!(warning_of(&head).is_some());
    let channel = seed_with(
        "side = \"clamp\"",
        "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 2.0\ngrade = \"whatman-42\"",
    );
    let w = warning_of(&channel).expect("papers in series");
    assert!(w.message.contains("the k of channel 1") && w.message.contains("the k of the strip"), "{}", w.message);
}

#[test]
fn a_sweep_or_a_sample_that_sets_the_permeability_clears_the_estimate() {
    let (design, catalog) = (parse(&inclined(30.0)).unwrap(), Catalog::builtin());
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    assert_eq!(design.spec.estimated_permeability, [true]);
    let mut set = design.inputs.clone();
    keyed.apply(&mut set, "paper.permeability_m2", KeyValue::Number(3e-12)).unwrap();
    assert_eq!(set.spec().estimated_permeability, [false]);
    // A grade swapped in brings its catalog k (the base took k from the catalog) and that
    // value's quality: every built-in k is an estimate.
    keyed.apply(&mut set, "paper.grade", KeyValue::Name("whatman-1")).unwrap();
    assert_eq!(set.paper.permeability, catalog.paper["whatman-1"].permeability_m2.value);
    assert_eq!(set.spec().estimated_permeability, [true]);
    // A base that gives k keeps it over a swap, and it stays not an estimate.
    let given = inclined(30.0).replace("grade = \"whatman-41\"", "grade = \"whatman-41\"\npermeability_m2 = 2e-12");
    let base = parse(&given).unwrap();
    let keyed = KeyedDesign { design: &base, catalog: &catalog };
    let mut swapped = base.inputs.clone();
    keyed.apply(&mut swapped, "paper.grade", KeyValue::Name("whatman-1")).unwrap();
    assert_eq!((swapped.paper.permeability, &swapped.spec().estimated_permeability[..]), (2e-12, &[false][..]));
}

#[test]
fn robustness_spreads_the_permeability_into_the_actuation_quantiles() {
    // A lognormal k of median 2e-12 m² and cv 1 (an order-of-magnitude estimate): the
    // actuation's wetted length does not depend on k, and t grows with k, so the actuation's
    // p-quantile is t₀ f(x₀ e^{σ z_p})/f(x₀), σ = √ln 2. The type-7 percentile of N Owen-
    // scrambled Sobol points lies between the exact quantiles at ⌊h⌋/N and (⌈h⌉+1)/N,
    // h = (N − 1) p (tests/cli/robust_percentiles.rs), here N = 64.
    let n = 64usize;
    let text = format!(
        "{}\n[robustness]\nsamples = {n}\ndistribution = \"lognormal\"\n[robustness.relative_sd]\n\"paper.permeability_m2\" = 1.0\n",
        inclined(30.0)
    );
    let design = parse(&text).unwrap();
    let catalog = Catalog::builtin();
    let nominal = sim::run(&design.spec).unwrap();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let r = design.robustness.as_ref().unwrap();
    let s =
        bmac::robust::evaluate(&keyed, &design.inputs, (&nominal, &RunOptions::default()), r, "test", None).unwrap();
    let t0 = nominal.actuation_time.unwrap();
    let x0 = x_of(3.558623528860779e-3, 30.0, 1.0);
    let sigma = 2f64.ln().sqrt();
    let q = |p: f64| t0 * f(x0 * (sigma * Normal::standard().inverse_cdf(p)).exp()) / f(x0);
    for (p, got) in [(0.05, s.actuation_p05_s), (0.50, s.actuation_p50_s), (0.95, s.actuation_p95_s)] {
        let got = got.unwrap();
        let h = (n - 1) as f64 * p;
        let (lo, hi) = (q(h.floor() / n as f64), q((h.ceil() + 1.0) / n as f64));
        println!("p{p}: {got:.6} s in [{lo:.6}, {hi:.6}] (closed form {:.6} s; nominal {t0:.6} s)", q(p));
        assert!(lo * (1.0 - 1e-9) <= got && got <= hi * (1.0 + 1e-9), "p{p}: {got} outside [{lo}, {hi}]");
    }
    // The spread is real: p05 −0.55 %, p95 +2.2 % of the nominal at N = 256.
    assert!(s.actuation_p95_s.unwrap() / s.actuation_p05_s.unwrap() > 1.01);
}

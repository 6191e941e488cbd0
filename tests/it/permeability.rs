//! Issue 19, item 2: every incline depends on the catalog's estimated permeability through
//! `P_c = ψ φ μ / (2k)`. The run says how much (`permeability-estimated`), `[robustness]` can
//! spread `k`. The references: tools/reference/curled_head.py (the front with the head on the
//! curled strip, issue 19 item 1), and Darcy's closed form for an inlet head.

use crate::common;

use bmac::design::apply::{KeyValue, KeyedDesign};
use bmac::design::Catalog;
use bmac::sim::{self, permeability, reduced, ReducedModel, RunOptions};
use common::{parse, rel, seed_with};
use statrs::distribution::{ContinuousCDF, Normal};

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
    let model = ReducedModel::new(spec);
    permeability::dependences(spec, &reduced::events(&model, spec.gap, spec.t_end), model.front())
}

/// The k-sensitivities of tools/reference/curled_head.json (the head on the curled strip, an
/// elastica under its weight at each wetted length): for `case`, per event, `(time, S, halved,
/// doubled)`.
fn curled_reference(case: &str) -> Vec<(f64, f64, f64, f64)> {
    let json = common::reference_json("curled_head.json");
    ["actuation_3mm", "full_wetting"]
        .iter()
        .map(|e| {
            let v = &json["_k_sensitivity"][case][e];
            let f = |k: &str| v[k].as_f64().unwrap();
            (f("time_s"), f("dlnt_dlnk"), f("halved_k_rel_change"), f("doubled_k_rel_change"))
        })
        .collect()
}

/// The dependences of `text`'s times on k against `reference` (time, S, halved, doubled).
fn assert_dependences(text: &str, reference: &[(f64, f64, f64, f64)]) -> Vec<permeability::Dependence> {
    // The reference's actuation is the mid-plane's crossing of the 3 mm gap.
    let spec = sim::ValveSpec { closing_point: sim::ClosingPoint::MidPlane, ..parse(text).unwrap().spec };
    let d = dependences(&spec);
    assert_eq!(d.iter().map(|d| d.what).collect::<Vec<_>>(), ["actuation", "full wetting"]);
    for (dep, &(time, s, half, double)) in d.iter().zip(reference) {
        println!(
            "{}: t = {:.9} s ({time:.9}); S = {:.6e} ({s:.6e}); halved {:+.5} % ({:+.5} %), doubled {:+.5} % ({:+.5} %)",
            dep.what,
            dep.time,
            dep.sensitivity,
            dep.halved_doubled.0 * 100.0,
            half * 100.0,
            dep.halved_doubled.1 * 100.0,
            double * 100.0
        );
        // The reference's elastica and quadrature are exact to 1e-13; bmac's finite-difference
        // elastica moves the actuation's wetted length by about 1e-6 (measured 7e-7 on the time,
        // 5e-7 on S).
        assert!(rel(dep.time, time) < 3e-6, "{}: {} vs {time}", dep.what, dep.time);
        assert!(rel(dep.sensitivity, s) < 1e-4, "{}: {} vs {s}", dep.what, dep.sensitivity);
        assert!((dep.halved_doubled.0 - half).abs() < 1e-6 && (dep.halved_doubled.1 - double).abs() < 1e-6);
    }
    d
}

#[test]
fn a_30_degree_incline_warns_that_the_estimated_permeability_moves_the_times() {
    // The head on the curled strip: before it the times were the straight incline's closed form
    // (full wetting 50.0327 s, halving or doubling k moving it by −2.1 % and +4.6 %, as the
    // issue says); the curl lowers the front, so now 48.6324 s, −0.72 % and +1.47 %.
    let d = assert_dependences(&inclined(30.0), &curled_reference("incline+30_toward-tape_clamp"));
    let w = warning_of(&inclined(30.0)).expect("a permeability-estimated warning");
    println!("{}", w.message);
    assert!(rel(w.estimated_error.unwrap(), d[1].sensitivity) < 1e-12);
    assert!(w.message.contains("the k of the strip") && w.message.contains(&format!("{:.3e}", d[1].sensitivity)));
}

#[test]
fn a_level_strip_under_its_weight_depends_on_k_through_its_curl() {
    // Level and tape face down, the strip curls downward and the front falls 8.6 mm below the
    // clamp at full wetting: ρ g H against P_c, so full wetting depends on k (S = −2.6e-2).
    let text = seed_with("gravity = \"none\"", "gravity = \"toward-tape\"");
    let d = assert_dependences(&text, &curled_reference("level_toward-tape_clamp"));
    let w = warning_of(&text).expect("a permeability-estimated warning");
    assert!(rel(w.estimated_error.unwrap(), d[1].sensitivity.abs()) < 1e-12, "{}", w.message);
}

#[test]
fn level_strips_and_given_permeabilities_do_not_warn() {
    // Level, one paper, no weight, no inlet head: only k P_c = ψφμ/2 enters, so S is zero to
    // round-off.
    let text = seed_with("t_end_s = 300.0", "t_end_s = 300.0");
    assert_eq!(warning_of(&text).map(|w| w.message), None);
    let spec = parse(&text).unwrap().spec;
    assert!(dependences(&spec).iter().all(|d| d.sensitivity.abs() < 1e-12), "{:?}", dependences(&spec));
    // A delay channel of the strip's own paper, fed at the tip: still one paper on a level
    // path, S zero to round-off (what lets the warning skip the differences there).
    let own = seed_with("side = \"clamp\"", "side = \"tip\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 2.0");
    assert_eq!(warning_of(&own).map(|w| w.message), None);
    let d = dependences(&parse(&own).unwrap().spec);
    assert!(!d.is_empty() && d.iter().all(|d| d.sensitivity.abs() < 1e-12), "{d:?}");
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
    // A lognormal k of median 2e-12 m² and cv 1 (an order-of-magnitude estimate) on the level
    // seed strip with an inlet head P_in and no weight: Darcy gives `l² = (ψ + 2k P_in/(φμ)) t`
    // (the drive is P_c + P_in and k P_c = ψφμ/2), the actuation's wetted length does not depend
    // on k, and t falls as k grows, so the actuation's p-quantile is
    // `t₀ (ψ + 2k₀P_in/(φμ)) / (ψ + 2k₀ e^{σ z_{1−p}} P_in/(φμ))`, σ = √ln 2. The type-7
    // percentile of N Owen-scrambled Sobol points lies between the exact quantiles at ⌊h⌋/N
    // and (⌈h⌉+1)/N, h = (N − 1) p (tests/cli/robust_percentiles.rs), here N = 64.
    let n = 64usize;
    let p_in = 400.0;
    let text = format!(
        "{}\n[robustness]\nsamples = {n}\ndistribution = \"lognormal\"\n[robustness.relative_sd]\n\"paper.permeability_m2\" = 1.0\n",
        seed_with("side = \"clamp\"", &format!("side = \"clamp\"\ninlet_pressure_pa = {p_in}"))
    );
    let design = parse(&text).unwrap();
    let catalog = Catalog::builtin();
    let nominal = sim::run(&design.spec).unwrap();
    let keyed = KeyedDesign { design: &design, catalog: &catalog };
    let r = design.robustness.as_ref().unwrap();
    let s =
        bmac::robust::evaluate(&keyed, &design.inputs, (&nominal, &RunOptions::default()), r, "test", None).unwrap();
    let t0 = nominal.actuation_time.unwrap();
    let (psi, k0, mu, phi) = (8.344e-6, 2e-12, 1.002e-3, 0.75);
    let rate = |k: f64| psi + 2.0 * k * p_in / (phi * mu);
    let sigma = 2f64.ln().sqrt();
    let q = |p: f64| t0 * rate(k0) / rate(k0 * (sigma * Normal::standard().inverse_cdf(1.0 - p)).exp());
    for (p, got) in [(0.05, s.actuation_p05_s), (0.50, s.actuation_p50_s), (0.95, s.actuation_p95_s)] {
        let got = got.unwrap();
        let h = (n - 1) as f64 * p;
        let (lo, hi) = (q(h.floor() / n as f64), q((h.ceil() + 1.0) / n as f64));
        println!("p{p}: {got:.6} s in [{lo:.6}, {hi:.6}] (closed form {:.6} s; nominal {t0:.6} s)", q(p));
        assert!(lo * (1.0 - 1e-9) <= got && got <= hi * (1.0 + 1e-9), "p{p}: {got} outside [{lo}, {hi}]");
    }
    // The spread is real.
    assert!(s.actuation_p95_s.unwrap() / s.actuation_p05_s.unwrap() > 1.01);
}

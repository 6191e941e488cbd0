//! The stability envelope: property tests over the whole valid design space (lengths 1 to
//! 200 mm, thicknesses 10 to 1000 µm, modulus ratios 1e-3 to 1e3, ψ 0.01 to 1000 mm²/s, ε_max 0
//! to 0.05, gaps from 1 µm to beyond the largest travel, both feed sides, every gravity setting,
//! inclines, inlet heads and fidelities). Every case returns finite numbers within physical
//! bounds or a typed status, never NaN or a panic; and the invariants of the physics hold.
//! Failing seeds proptest finds are kept in `tests/it/envelope.proptest-regressions`.

use crate::common;

use bmac::sim::{self, ValveSpec};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

fn config(cases: u32) -> ProptestConfig {
    let persistence = FileFailurePersistence::Direct("tests/it/envelope.proptest-regressions");
    ProptestConfig { cases, failure_persistence: Some(Box::new(persistence)), ..ProptestConfig::default() }
}

/// A design from its parameters (units in the names), as a file would give it.
#[derive(Debug, Clone)]
struct Case {
    length_mm: f64,
    width_mm: f64,
    paper_um: f64,
    tape_um: f64,
    tape_over_paper: f64,
    washburn: f64,
    strain: f64,
    gap_fraction: f64,
    tip_fed: bool,
    gravity: usize,
    incline_deg: f64,
    inlet_pa: f64,
    channel_mm: f64,
}

impl Case {
    fn text(&self, fidelity: &str, cells: usize) -> String {
        let modulus_wet = 20.0;
        let tape = (self.tape_over_paper * modulus_wet).clamp(1e-3, 1e6);
        let gravity = ["none", "toward-tape", "away-from-tape"][self.gravity];
        // A gap from 1 µm to twice the strip length (beyond any travel).
        let gap = (1e-3f64).max(self.gap_fraction * 2.0 * self.length_mm);
        let path = self.length_mm + self.channel_mm;
        let t_end = (4.0 * path * path / self.washburn).clamp(1e-3, 1e8);
        let channel = if self.channel_mm > 0.0 {
            format!("[[feed.channel]]\nlength_mm = {}\nwidth_mm = {}\n", self.channel_mm, self.width_mm)
        } else {
            String::new()
        };
        format!(
            "schema_version = 1\nname = \"envelope\"\n[strip]\nlength_mm = {}\nwidth_mm = {}\n[paper]\ngrade = \"whatman-41\"\n\
             thickness_um = {}\nmodulus_wet_mpa = {modulus_wet}\nmodulus_dry_mpa = 286.0\nhygro_strain_max = {}\n\
             washburn_mm2_per_s = {}\n[tape]\nkind = \"scotch-magic-810\"\nthickness_um = {}\nmodulus_mpa = {tape}\n\
             [fluid]\nkind = \"water-20c\"\n[feed]\nside = \"{}\"\ninlet_pressure_pa = {}\n{channel}[valve]\ngap_mm = {gap}\n\
             [environment]\ngravity = \"{gravity}\"\npath_incline_deg = {}\n[solver]\nfidelity = \"{fidelity}\"\n\
             t_end_s = {t_end}\ncells = {cells}\n",
            self.length_mm,
            self.width_mm,
            self.paper_um,
            self.strain,
            self.washburn,
            self.tape_um,
            if self.tip_fed { "tip" } else { "clamp" },
            self.inlet_pa,
            self.incline_deg,
        )
    }

    fn spec(&self, fidelity: &str, cells: usize) -> ValveSpec {
        common::parse(&self.text(fidelity, cells)).expect("a valid design").spec
    }
}

fn log_uniform(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    (lo.ln()..hi.ln()).prop_map(f64::exp)
}

fn cases() -> impl Strategy<Value = Case> {
    (
        (log_uniform(1.0, 200.0), log_uniform(1.0, 10.0), log_uniform(10.0, 1000.0), log_uniform(10.0, 1000.0)),
        (log_uniform(1e-3, 1e3), log_uniform(0.01, 1000.0), 0.0..0.05f64, log_uniform(5e-4, 1.0)),
        (any::<bool>(), 0usize..3, -90.0..90.0f64, -1000.0..1000.0f64, prop_oneof![Just(0.0), 1.0..50.0f64]),
    )
        .prop_map(|((l, w, hp, ht), (ratio, psi, eps, gap), (tip, g, incline, p_in, channel))| Case {
            length_mm: l,
            width_mm: w,
            paper_um: hp,
            tape_um: ht,
            tape_over_paper: ratio,
            washburn: psi,
            strain: eps,
            gap_fraction: gap,
            tip_fed: tip,
            gravity: g,
            incline_deg: incline,
            inlet_pa: p_in,
            channel_mm: channel,
        })
}

/// Finite numbers within physical bounds, or a typed status.
fn check(spec: &ValveSpec, r: &sim::RunResult) {
    if !r.status.is_ok() {
        assert!(r.status.kind().is_some() && r.status.detail().is_some(), "{:?}", r.status);
        return;
    }
    assert!(r.tip_travel_max.is_finite() && r.tip_travel_max.abs() <= 2.0 * spec.strip_length * (1.0 + 1e-9));
    if let Some(t) = r.actuation_time {
        assert!(t.is_finite() && (0.0..=spec.t_end).contains(&t) && r.tip_travel_max >= spec.gap * (1.0 - 1e-9));
    } else {
        assert!(r.tip_travel_max < spec.gap);
    }
    if let Some(t) = r.full_wet_time {
        assert!(t.is_finite() && t > 0.0 && t <= spec.t_end);
    }
}

/// Run `spec` with a work limit that keeps a test case to about a second; a case over it is
/// refused up front, which is itself one of the outcomes under test.
fn run_bounded(mut spec: ValveSpec, limit: f64) {
    spec.max_work = limit;
    match sim::run(&spec) {
        Ok(r) => check(&spec, &r),
        Err(refused) => assert!(refused.to_string().contains("max_work"), "{refused}"),
    }
}

proptest! {
    #![proptest_config(config(160))]

    #[test]
    #[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
    fn every_design_gives_finite_numbers_or_a_typed_status(case in cases()) {
        run_bounded(case.spec("auto", 40), 2e6);
    }
}

proptest! {
    #![proptest_config(config(40))]

    #[test]
    fn the_full_model_is_finite_or_typed_too(case in cases()) {
        run_bounded(case.spec("full", 24), 2e6);
    }
}

/// A level, unloaded strip of `case` (no gravity, incline, inlet head or channel).
fn level(case: &Case) -> Case {
    Case { gravity: 0, incline_deg: 0.0, inlet_pa: 0.0, channel_mm: 0.0, ..case.clone() }
}

proptest! {
    #![proptest_config(config(200))]

    /// Fed at the clamp, the mid-plane's tip travel `(1 − cos κl)/κ + (L − l) sin κl` never
    /// falls while the strip wets below a quarter turn (`dz/dl = κ (L − l) cos κl`), and the
    /// travel of the point at the front, `(1 − cos κl)/κ`, never falls below a half turn. (The
    /// tip's facing corner peaks earlier, where `κl = atan(2(L − l)/h)`: docs/model.md.)
    #[test]
    fn travel_never_falls_while_the_strip_curls_below_a_turn(case in cases()) {
        let spec = Case { tip_fed: false, ..level(&case) }.spec("reduced", 60);
        let model = sim::ReducedModel::new(&spec);
        let kappa = model.strip().wet.section.eigencurvature;
        let mut last = model.travel(0.0).unwrap();
        for k in 1..=200 {
            let l = spec.strip_length * k as f64 / 200.0;
            let now = model.travel(l).unwrap();
            if kappa * l <= std::f64::consts::FRAC_PI_2 {
                prop_assert!(now.midplane >= last.midplane - 1e-15 * spec.strip_length);
                prop_assert!(now.tip <= now.midplane);
            }
            if kappa * l <= std::f64::consts::PI {
                prop_assert!(now.front_point >= last.front_point - 1e-15 * spec.strip_length);
            }
            last = now;
        }
    }

    /// More swelling, more travel (below a quarter turn at full wetting, where the travel
    /// grows with the curvature).
    #[test]
    fn travel_grows_with_the_swelling_strain(case in cases(), factor in 1.01..2.0f64) {
        let base = level(&case);
        let more = Case { strain: base.strain * factor, ..base.clone() };
        let (a, b) = (sim::run(&base.spec("reduced", 60)).unwrap(), sim::run(&more.spec("reduced", 60)).unwrap());
        let quarter = b.curvature_wet * base.length_mm * 1e-3 <= std::f64::consts::FRAC_PI_2;
        prop_assume!(quarter && a.full_wet_time.is_some() && b.full_wet_time.is_some() && base.strain > 1e-6);
        prop_assert!(b.tip_travel_max > a.tip_travel_max, "{} vs {}", b.tip_travel_max, a.tip_travel_max);
    }

    /// A longer delay channel, a later actuation.
    #[test]
    fn actuation_is_later_behind_a_longer_channel(case in cases(), extra in 0.5..20.0f64) {
        let base = Case { gravity: 0, incline_deg: 0.0, inlet_pa: 0.0, ..case.clone() };
        let longer = Case { channel_mm: base.channel_mm + extra, ..base.clone() };
        let (a, b) = (sim::run(&base.spec("reduced", 60)).unwrap(), sim::run(&longer.spec("reduced", 60)).unwrap());
        prop_assume!(a.actuation_time.is_some() && b.actuation_time.is_some());
        let (ta, tb) = (a.actuation_time.unwrap(), b.actuation_time.unwrap());
        prop_assert!(tb > ta, "{tb} vs {ta}");
    }
}

proptest! {
    #![proptest_config(config(24))]

    /// Where both apply (the full model's inertia and dynamics within the budget, a front that
    /// does not stall), the full and reduced models agree on all four reported numbers within the full model's stated
    /// accuracy at 200 cells (the HSMAC front's error, 1e-3 with a margin). Measured over 240
    /// accepted cases (of 543 drawn; none refused): at most 6.1e-5 on the full-wet time, 3.7e-5
    /// on the actuation time and 8.3e-8 on the travel; the cases are drawn afresh each run and
    /// the largest differences are its tail, so the bound is the stated 1e-3, not 10x a sample.
    #[test]
    fn full_and_reduced_agree_where_both_apply(case in cases()) {
        let base = Case { inlet_pa: case.inlet_pa.abs(), gravity: 0, ..case.clone() };
        let reduced = sim::run(&base.spec("reduced", 200)).unwrap();
        let estimates = reduced.fidelity_reason.estimates;
        prop_assume!(estimates.inertia < 1e-4 && estimates.dynamics < 1e-4 && estimates.fluid_compression < 1e-6);
        // A front that stalls at its rise height is reached by HSMAC within a cell only
        // (`upward_incline_stops_at_capillary_rise_height`), not within the front's error.
        prop_assume!(!reduced.warnings.iter().any(|w| w.code == "front-stalls"));
        let full = sim::run(&{ let mut s = base.spec("full", 200); s.beam_mode = sim::BeamMode::QuasiStatic; s });
        // A full run refused by its work budget compares nothing: it is rejected, not passed.
        prop_assume!(full.is_ok());
        let full = full.unwrap();
        prop_assume!(full.status.is_ok() && reduced.status.is_ok());
        let close = |a: f64, b: f64, scale: f64| (a - b).abs() <= 1e-3 * scale.abs().max(1e-12);
        prop_assert_eq!(full.curvature_wet.to_bits(), reduced.curvature_wet.to_bits());
        prop_assert!(close(full.tip_travel_max, reduced.tip_travel_max, reduced.tip_travel_max.abs().max(base.spec("reduced", 200).gap)));
        match (full.full_wet_time, reduced.full_wet_time) {
            (Some(a), Some(b)) => prop_assert!(close(a, b, b)),
            (a, b) => prop_assert_eq!(a.is_some(), b.is_some()),
        }
        if let (Some(a), Some(b)) = (full.actuation_time, reduced.actuation_time) {
            prop_assert!(close(a, b, b), "actuation {} vs {}", a, b);
        }
    }
}

//! Richards' equation (issue 24): the similarity profile against `fronts`
//! (tools/reference/richards_similarity.py), and the finite-volume solver.

use bmac::flow::richards::Similarity;
use bmac::materials::hydraulic::{Hydraulic, RetentionCurve};

use crate::common::reference_json;

/// A Whatman-41-like paper's saturated conductivity, m/s: k = 2e-12 m², water at 20 °C.
const GRADE41_CONDUCTIVITY: f64 = 2e-12 * 998.2 * 9.80665 / 1.002e-3;

/// The material and the inlet/initial saturations of one reference case.
fn case(c: &serde_json::Value) -> (Hydraulic, f64, f64) {
    let num = |k: &str| c[k].as_f64().unwrap();
    let curve = match c["model"].as_str().unwrap() {
        "van-genuchten" => RetentionCurve::VanGenuchten { alpha: num("alpha"), n: num("n") },
        _ => RetentionCurve::BrooksCorey { entry_head: 1.0 / num("alpha"), lambda: num("lam") },
    };
    let h = Hydraulic {
        curve,
        water_content_residual: num("theta_r"),
        water_content_saturated: num("theta_s"),
        conductivity: num("conductivity_m_s"),
    };
    (h, h.effective_saturation(num("theta_i")), h.effective_saturation(num("theta_b")))
}

#[test]
fn similarity_profiles_match_fronts() {
    let table = reference_json("richards_similarity.json");
    for name in ["hf135_vg", "paper_vg", "bc"] {
        let c = &table[name];
        let (h, si, sb) = case(c);
        let sim = Similarity::solve(&h, si, sb).unwrap();
        let mut worst: f64 = 0.0;
        for (o, theta) in c["o"].as_array().unwrap().iter().zip(c["theta"].as_array().unwrap()) {
            let s_ref = h.effective_saturation(theta.as_f64().unwrap());
            worst = worst.max((sim.saturation(o.as_f64().unwrap()) - s_ref).abs());
        }
        let sorptivity = c["sorptivity"].as_f64().unwrap();
        let rel = (sim.sorptivity() - sorptivity).abs() / sorptivity;
        eprintln!("{name}: max |S - S_fronts| = {worst:.3e}, sorptivity rel {rel:.3e}");
        // Measured: at most 1.13e-6 in S (HF135) and 8e-8 in the sorptivity (paper_vg).
        assert!(worst < 1e-5, "{name}: {worst}");
        assert!(rel < 5e-7, "{name}: {rel}");
    }
}

#[test]
fn an_inlet_exactly_at_saturation_is_the_limit_of_one_just_below() {
    // van Genuchten's D is infinite at S = 1 (as (1 - S)^-m); the stretched variable handles it.
    // An inlet eps below saturation misses ~eps^(1-m) of the flux integral F_b, so the
    // differences to the inlet at 1 fall by 100^-(1-m) per factor 100 in eps: measured 0.1411
    // against 0.14118 (0.06 %).
    let table = reference_json("richards_similarity.json");
    let (h, si, _) = case(&table["hf135_vg"]);
    let fb = |eps: f64| Similarity::solve(&h, si, 1.0 - eps).unwrap().flux_integral;
    let at = fb(0.0);
    let d: Vec<f64> = [1e-7, 1e-9, 1e-11].iter().map(|&e| at - fb(e)).collect();
    let m = 1.0 - 1.0 / 2.3521;
    let expected = 100f64.powf(-(1.0 - m));
    for w in d.windows(2) {
        let ratio = w[1] / w[0];
        eprintln!("ratio {ratio:.5} expected {expected:.5}");
        assert!((ratio / expected - 1.0).abs() < 5e-3, "{ratio} {expected}");
    }
}

use bmac::flow::richards::column::{Column, ColumnSegment, ColumnSettings};

/// HF135 (the fronts reference's material) on a 60 mm path of `cells`, run to `t`.
fn hf135_column(cells: usize, t: f64) -> (Column, Similarity, Hydraulic) {
    let table = reference_json("richards_similarity.json");
    let (h, si, _) = case(&table["hf135_vg"]);
    let seg = ColumnSegment { length: 0.06, area: 1e-3 * 135e-6, rise: 0.0, hydraulic: h, initial: si, cells };
    let mut col = Column::new(&[seg], ColumnSettings::default());
    col.advance_to(t).unwrap();
    (col, Similarity::solve(&h, si, 1.0).unwrap(), h)
}

/// L1 distance (m) between the column's saturation and the similarity profile at its time.
fn l1_to_similarity(col: &Column, sim: &Similarity) -> f64 {
    let dx = 0.06 / col.len() as f64;
    let root_t = col.time.sqrt();
    col.centres().iter().enumerate().map(|(i, x)| (col.saturation(i) - sim.saturation(x / root_t)).abs() * dx).sum()
}

#[test]
fn the_column_conserves_mass_over_a_run() {
    // HF135, 100 cells, 60 s: stored volume change against the inlet's inflow, measured 2e-13
    // relative (Picard tolerance 1e-10 per step on the summed residuals).
    let (col, sim, h) = hf135_column(100, 60.0);
    let initial = 0.06 * 1e-3 * 135e-6 * h.water_content(sim.initial);
    let error = (col.volume() - initial - col.inflow).abs() / col.inflow;
    eprintln!("mass error {error:.3e} over {} steps, {} iterations", col.steps, col.iterations);
    assert!(error < 1e-12, "{error}");
}

#[test]
fn the_column_converges_to_the_similarity_solution() {
    // L1 error in S against the similarity profile at 60 s, 50/100/200 cells: measured
    // 3.0e-4, 1.3e-4, 5.3e-5 m (orders 1.2 and 1.3: first order in time and space where the
    // profile is steep; the van Genuchten D is singular at the inlet).
    let errors: Vec<f64> = [50, 100, 200]
        .iter()
        .map(|&n| {
            let (col, sim, _) = hf135_column(n, 60.0);
            l1_to_similarity(&col, &sim)
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).log2()).collect();
    eprintln!("L1 errors {errors:?}, orders {orders:?}");
    assert!(orders.iter().all(|&p| (1.0..1.8).contains(&p)), "{orders:?}");
    assert!(errors[2] < 1e-4, "{errors:?}");
}

#[test]
fn the_column_reproduces_porous_multiphase_foam_on_hf135() {
    // tools/reference/hf135_groundwaterfoam_60s.csv: porousMultiphaseFoam's groundwaterFoam
    // field at 60 s. The column at 400 cells (0.15 mm; OpenFOAM's is 0.05 mm).
    let text = std::fs::read_to_string(crate::common::design_path("../tools/reference/hf135_groundwaterfoam_60s.csv"))
        .unwrap();
    let (col, _, h) = hf135_column(400, 60.0);
    let xs = col.centres();
    let at = |x: f64| {
        let k = xs.partition_point(|&c| c < x).clamp(1, xs.len() - 1);
        let u = ((x - xs[k - 1]) / (xs[k] - xs[k - 1])).clamp(0.0, 1.0);
        col.saturation(k - 1) + u * (col.saturation(k) - col.saturation(k - 1))
    };
    let (mut worst, mut sum, mut count, mut front_ref) = (0.0f64, 0.0, 0, 0.0);
    let mut previous: Option<(f64, f64)> = None;
    for line in text.lines().filter(|l| !l.starts_with('#') && !l.starts_with("arc")) {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let s_ref = h.effective_saturation(v[1]);
        let e = (at(v[0]) - s_ref).abs();
        worst = worst.max(e);
        sum += e;
        count += 1;
        if let Some((x0, s0)) = previous {
            if s0 >= 0.5 && s_ref < 0.5 {
                front_ref = x0 + (s0 - 0.5) / (s0 - s_ref) * (v[0] - x0);
            }
        }
        previous = Some((v[0], s_ref));
    }
    let front = col.front(0.5);
    let front_error = (front - front_ref).abs() / front_ref;
    eprintln!("HF135 vs porousMultiphaseFoam: max |dS| {worst:.3e}, mean {:.3e}, front {front:.6e} vs {front_ref:.6e} ({front_error:.2e})", sum / count as f64);
    // Measured: mean |dS| 6.1e-3 (largest 4.5e-2, on the steep front, where 0.07 mm of shift
    // is 0.05 in S), the S = 0.5 fronts 0.16 % apart; the budget is 1 %.
    assert!(sum / (count as f64) < 0.01);
    assert!(front_error < 0.01);
}

#[test]
fn the_front_tends_to_lucas_washburn_as_n_grows() {
    // van Genuchten with alpha chosen so that the sorptivity is phi sqrt(psi) (Lucas-Washburn's
    // uptake) for each n; the paper starts at its residual. The S = 0.5 front tends to
    // sqrt(psi t) as n grows.
    let (phi, psi): (f64, f64) = (0.75, 8.344e-6);
    let errors: Vec<f64> = [4.0, 8.0, 16.0, 32.0]
        .iter()
        .map(|&n| {
            let h = Similarity::washburn_matched(n, phi, psi, GRADE41_CONDUCTIVITY).unwrap();
            let sim = Similarity::solve(&h, 0.0, 1.0).unwrap();
            assert!((sim.flux_integral / psi.sqrt() - 1.0).abs() < 1e-6);
            sim.boltzmann_at(0.5) / psi.sqrt() - 1.0
        })
        .collect();
    let orders: Vec<f64> = errors.windows(2).map(|w| (w[0] / w[1]).abs().log2()).collect();
    eprintln!("front/sqrt(psi t) - 1 at n = 4, 8, 16, 32: {errors:?}, orders {orders:?}");
    // Measured: 5.5 %, 3.3 %, 1.8 %, 0.94 %; orders in 1/n 0.75, 0.86, 0.93, tending to 1.
    assert!(errors.windows(2).all(|w| w[1].abs() < w[0].abs()));
    assert!(orders.windows(2).all(|w| w[1] > w[0]) && (orders[2] - 1.0).abs() < 0.1, "{orders:?}");
    assert!(errors[3] < 0.0095 * 1.01, "{errors:?}");
}

/// The seed laminate (Whatman 41 on tape, 4 mm) from the shipped seed design.
fn seed_laminate() -> (bmac::materials::Laminate, f64) {
    let spec = crate::common::shipped("seed-bmac.toml").spec;
    (spec.laminate, spec.strip_length)
}

/// A Whatman-41-like van Genuchten paper (n = 3) whose sorptivity is Lucas-Washburn's
/// phi sqrt(psi), starting at its residual content.
fn grade41_profile(n: f64) -> Similarity {
    let (phi, psi): (f64, f64) = (0.75, 8.344e-6);
    let h = Similarity::washburn_matched(n, phi, psi, GRADE41_CONDUCTIVITY).unwrap();
    Similarity::solve(&h, 0.0, 1.0).unwrap()
}

#[test]
fn the_richards_strip_is_the_wet_arc_when_saturated_throughout() {
    use bmac::sim::richards_strip::RichardsStrip;
    // At a late time S(x/sqrt t) -> 1 over the whole strip: the tip tends to the exact arc
    // R (1 - cos(L/R)) with R = 1/kappa_h(1) (brief, section 3). At t = 1e9 s the profile is
    // 1 - O(1e-5) on the strip (the profile's S -> 1 on a strip 20 mm against sqrt(psi t) =
    // 91 m): measured 1.8e-12 relative to the arc. At t = 10 s the Simpson error falls by a
    // measured 8.8 from 100 to 200 intervals (third order: the profile has a kink at its
    // sharp front, S = 0 with D(0) = 0).
    let (laminate, length) = seed_laminate();
    let strip = |intervals| RichardsStrip { laminate, length, profile: grade41_profile(3.0), intervals };
    let kappa = laminate.section_at(1.0).eigencurvature;
    let arc = (1.0 - (kappa * length).cos()) / kappa;
    let (_, z) = strip(200).tip(1e9);
    eprintln!("late travel {z:.9e} vs arc {arc:.9e} ({:.2e})", (z - arc).abs() / arc);
    assert!((z - arc).abs() / arc < 2e-11);
    let t = 10.0;
    let fine = strip(1600).tip(t).1;
    let (e1, e2) = ((strip(100).tip(t).1 - fine).abs(), (strip(200).tip(t).1 - fine).abs());
    eprintln!("Simpson errors at t = 10 s: {e1:.3e}, {e2:.3e}, ratio {:.2}", e1 / e2);
    assert!(e1 / e2 > 7.0, "{e1} {e2}");
}

#[test]
fn segments_in_series_conserve_mass_and_split_exactly() {
    // Two papers in series (HF135 1 mm wide, then the filter-paper-like van Genuchten
    // material 3 mm wide, rising 10 %): stored volume against the inflow, measured 3.6e-13.
    // And one segment cut into two equal halves is the same column: identical heads.
    let table = reference_json("richards_similarity.json");
    let (a, sa, _) = case(&table["hf135_vg"]);
    let (b, sb, _) = case(&table["paper_vg"]);
    let seg =
        |h, area, rise, initial, length, cells| ColumnSegment { length, area, rise, hydraulic: h, initial, cells };
    let path = [seg(a, 1e-3 * 135e-6, 0.0, sa, 0.01, 40), seg(b, 3e-3 * 180e-6, 0.1, sb, 0.03, 60)];
    let mut col = Column::new(&path, ColumnSettings::default());
    col.advance_to(30.0).unwrap();
    let initial = 0.01 * 1e-3 * 135e-6 * a.water_content(sa) + 0.03 * 3e-3 * 180e-6 * b.water_content(sb);
    let error = (col.volume() - initial - col.inflow).abs() / col.inflow;
    eprintln!("series: mass error {error:.3e}, front {:.4e} m", col.front(0.5));
    assert!(error < 1e-12, "{error}");
    assert!(col.front(0.5) > 0.01, "the liquid crosses into the second paper");
    let whole = [seg(a, 1e-3 * 135e-6, 0.0, sa, 0.02, 40)];
    let halves = [seg(a, 1e-3 * 135e-6, 0.0, sa, 0.01, 20), seg(a, 1e-3 * 135e-6, 0.0, sa, 0.01, 20)];
    let (mut c1, mut c2) =
        (Column::new(&whole, ColumnSettings::default()), Column::new(&halves, ColumnSettings::default()));
    c1.advance_to(5.0).unwrap();
    c2.advance_to(5.0).unwrap();
    let diff = c1.heads().iter().zip(c2.heads()).map(|(x, y)| (x - y).abs() / x.abs()).fold(0.0, f64::max);
    assert!(diff < 1e-12, "{diff}");
}

//! The reduced dynamic strip (`beam_model = "arc-modal"`) against the independent dynamic
//! reference table of `tools/reference/dynamic_strip.py`: a geometrically exact dynamic beam of
//! the seed strip, written in Python/scipy from docs/model.md alone, over ψ = 30 … 1000 mm²/s,
//! damping ratios 0.05 and 0.2, gaps 0.3 … 6 mm, clamp and tip feed, with and without weight.
//!
//! The table is on the mid-plane (the tip of the rod's line), so the runs observe the mid-plane
//! (`ClosingPoint::MidPlane`). The test holds it to the budget (1e-3) on the largest travel, overshoot included, on every
//! unloaded case, and on the actuation time wherever it does not warn `dynamics-unvalidated`
//! (early actuations: docs/model.md, "The reduced dynamic strip"). The stop's ringing (the
//! strip fed at its tip overshoots when the front reaches the clamp) failed by up to 1.7e-2
//! before the front's momentum was carried over at the stop.

use crate::common;

use bmac::sim::{ClosingPoint, ValveSpec};
use common::{parse, rel, seed_with};
use rayon::prelude::*;

/// One case of the table.
struct Case {
    psi: f64,
    zeta: f64,
    feed: String,
    gravity: String,
    gap_mm: f64,
    actuation: Option<f64>,
    travel_max_mm: f64,
    time_uncertainty: f64,
    travel_uncertainty: f64,
}

fn cases() -> Vec<Case> {
    let json = crate::common::reference_json("dynamic_strip.json");
    json["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| Case {
            psi: c["psi_mm2_s"].as_f64().unwrap(),
            zeta: c["zeta"].as_f64().unwrap(),
            feed: c["feed"].as_str().unwrap().to_string(),
            gravity: c["gravity"].as_str().unwrap().to_string(),
            gap_mm: c["gap_mm"].as_f64().unwrap(),
            actuation: c["actuation_time_s"].as_f64(),
            travel_max_mm: c["tip_travel_max_mm"].as_f64().unwrap(),
            time_uncertainty: c["actuation_time_uncertainty_rel"].as_f64().unwrap_or(0.0),
            travel_uncertainty: c["tip_travel_max_uncertainty_rel"].as_f64().unwrap_or(0.0),
        })
        .collect()
}

/// The seed design of one case, run to 30 wet periods past full wetting (as the reference).
fn design(c: &Case) -> String {
    let t_end = 400.0 / c.psi + 1.3;
    seed_with("grade = \"whatman-41\"", &format!("grade = \"whatman-41\"\nwashburn_mm2_per_s = {}", c.psi))
        .replace("side = \"clamp\"", &format!("side = \"{}\"", c.feed))
        .replace("gravity = \"none\"", &format!("gravity = \"{}\"", c.gravity))
        .replace("gap_mm = 3.0", &format!("gap_mm = {}", c.gap_mm))
        .replace(
            "fidelity = \"auto\"",
            &format!("fidelity = \"reduced\"\nbeam_mode = \"dynamic\"\ndamping_ratio = {}", c.zeta),
        )
        .replace("t_end_s = 300.0", &format!("t_end_s = {t_end}"))
}

/// One case run: its name, whether bmac warned `dynamics-unvalidated`, and the errors of the
/// actuation time and of the largest travel against the table (its uncertainty added).
fn compare(c: &Case) -> (String, bool, f64, f64) {
    // The table was computed on the mid-plane (its `travel` reading: z of the rod's line at
    // s = L), before the gap became the clearance to the facing surface: compare the
    // mid-plane's actuation and largest travel (h = 0).
    let spec = ValveSpec { closing_point: ClosingPoint::MidPlane, ..parse(&design(c)).unwrap().spec };
    let r = bmac::sim::run(&spec).unwrap();
    assert_eq!(r.beam_model.name(), "arc-modal");
    let name = format!("psi {} zeta {} {} {} gap {}", c.psi, c.zeta, c.feed, c.gravity, c.gap_mm);
    let time = match (c.actuation, r.actuation_time) {
        (Some(a), Some(b)) => rel(b, a),
        (None, None) => 0.0,
        _ => f64::INFINITY,
    };
    let travel = rel(r.tip_travel_max * 1e3, c.travel_max_mm);
    let warned = r.warnings.iter().any(|w| w.code == "dynamics-unvalidated");
    (name, warned, time + c.time_uncertainty, travel + c.travel_uncertainty)
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn the_reduced_dynamic_strip_meets_the_budget_where_it_does_not_warn() {
    let all = cases();
    assert!(all.len() >= 48, "the table holds {} cases", all.len());
    // Every unloaded case: the strip without weight (the reduced dynamic strip takes no dead
    // loads; under them it warns beam-mode-ignored and runs quasi-static).
    let cases: Vec<&Case> = all.iter().filter(|c| c.gravity == "none").collect();
    assert_eq!(cases.len(), 64, "unloaded cases");
    let errors: Vec<(String, bool, f64, f64)> = cases.par_iter().map(|&c| compare(c)).collect();
    for (name, warned, time, travel) in &errors {
        println!("{name}: actuation {time:.2e}, maximum travel {travel:.2e}{}", if *warned { " (warned)" } else { "" });
    }
    // The largest travel, overshoot included, on every case (measured worst 1.4e-4, the
    // reference's uncertainty included).
    let worst_travel = errors.iter().map(|e| e.3).fold(0.0, f64::max);
    assert!(worst_travel <= 1e-3, "largest travel off by {worst_travel:.2e}");
    // The actuation time where it does not warn (measured: 39 of 64 cases, worst 9.8e-4 with
    // the reference's uncertainty).
    let unwarned: Vec<_> = errors.iter().filter(|e| !e.1).collect();
    assert!(unwarned.len() >= 36, "only {} of 64 cases unwarned", unwarned.len());
    let over: Vec<_> = unwarned.iter().filter(|e| e.2 > 1e-3).collect();
    assert!(over.is_empty(), "{} unwarned cases over the 1e-3 budget: {over:?}", over.len());
    // The warning is not idle: most warned cases are over the budget (measured 19 of 25).
    let warned_over = errors.iter().filter(|e| e.1 && e.2 > 1e-3).count();
    assert!(warned_over >= errors.iter().filter(|e| e.1).count() / 2, "the warning fires where the budget holds");
}

#[test]
fn the_reduced_dynamic_strips_frames_are_its_own_shape() {
    // The seed valve at 0.5 mm closes at 0.03612 s under the reduced dynamic strip (0.036094 s
    // stepping the exact Ritz strip; the full dynamic beam, converged in its steps, 0.036133 s at
    // 200 cells: BENCHMARKS.md, "Dynamics"), 13 % before
    // the quasi-static arcs (0.041424 s): its frame at actuation must have the tip at the gap
    // (within the step's interpolation), not the arcs' shape at that time, and a frame after
    // the dynamics (t = 30 s) is the arcs' own.
    let text = seed_with("gap_mm = 3.0", "gap_mm = 0.5");
    let design = parse(&text).unwrap();
    let options = bmac::sim::RunOptions {
        request: bmac::sim::record::Request {
            frame_times: vec![0.02, 30.0],
            frame_at_actuation: true,
            ..Default::default()
        },
        ..Default::default()
    };
    let (r, recording) = bmac::sim::plan(&design.spec, &options).unwrap().run(&options);
    assert_eq!(r.beam_model.name(), "arc-modal");
    let t = r.actuation_time.unwrap();
    assert!(rel(t, 0.036133) < 1e-3, "{t}");
    let at = recording.frames.iter().find(|f| (f.time - t).abs() < 1e-12).expect("frame at actuation");
    let tip = at.tip().z;
    assert!(rel(tip, 0.5e-3) < 2e-3, "tip at actuation {tip}");
    // The arcs alone would put the tip well short of the gap then (0.036/0.041 of the way in √t).
    let quasi =
        bmac::sim::run(&parse(&text.replace("fidelity = \"auto\"", "fidelity = \"reduced\"")).unwrap().spec).unwrap();
    assert!(quasi.actuation_time.unwrap() > 1.1 * t);
    let late = recording.frames.iter().find(|f| f.time == 30.0).unwrap();
    let plain = {
        let o = bmac::sim::RunOptions {
            request: bmac::sim::record::Request { frame_times: vec![30.0], ..Default::default() },
            ..Default::default()
        };
        let spec = &parse(&text.replace("fidelity = \"auto\"", "fidelity = \"reduced\"")).unwrap().spec;
        bmac::sim::plan(spec, &o).unwrap().run(&o).1.frames[0].tip().z
    };
    assert!((late.tip().z - plain).abs() < 1e-12, "{} against {plain}", late.tip().z);
}

/// One case of the table of other strips (`tools/reference/dynamic_strips.py`: the seed's paper
/// at its catalogue ψ = 8.344 mm²/s and ζ = 0.05, lengths 10–30 mm, widths 2–8 mm, no weight).
struct StripCase {
    length_mm: f64,
    width_mm: f64,
    feed: String,
    gap_mm: f64,
    actuation: Option<f64>,
    travel_max_mm: f64,
    time_uncertainty: f64,
    travel_uncertainty: f64,
    t_end: f64,
}

fn strip_cases() -> Vec<StripCase> {
    let json = crate::common::reference_json("dynamic_strips.json");
    let f = |c: &serde_json::Value, k: &str| c[k].as_f64().unwrap_or(0.0);
    json["cases"]
        .as_array()
        .expect("cases")
        .iter()
        .map(|c| StripCase {
            length_mm: f(c, "length_mm"),
            width_mm: f(c, "width_mm"),
            feed: c["feed"].as_str().unwrap().to_string(),
            gap_mm: f(c, "gap_mm"),
            actuation: c["actuation_time_s"].as_f64(),
            travel_max_mm: f(c, "tip_travel_max_mm"),
            time_uncertainty: f(c, "actuation_time_uncertainty_rel"),
            travel_uncertainty: f(c, "tip_travel_max_uncertainty_rel"),
            t_end: f(c, "t_end_s"),
        })
        .collect()
}

/// What the reduced dynamic strip gives on one case of the strips table.
struct StripRun {
    name: String,
    warned: bool,
    actuation: Option<f64>,
    time_error: f64,
    travel_error: f64,
}

fn strip_run(c: &StripCase) -> StripRun {
    let text = seed_with("length_mm = 20.0", &format!("length_mm = {}", c.length_mm))
        .replace("width_mm = 4.0", &format!("width_mm = {}", c.width_mm))
        .replace("side = \"clamp\"", &format!("side = \"{}\"", c.feed))
        .replace("gap_mm = 3.0", &format!("gap_mm = {}", c.gap_mm))
        .replace("fidelity = \"auto\"", "fidelity = \"reduced\"\nbeam_mode = \"dynamic\"")
        .replace("t_end_s = 300.0", &format!("t_end_s = {}", c.t_end + 1.0));
    let spec = ValveSpec { closing_point: ClosingPoint::MidPlane, ..parse(&text).unwrap().spec };
    let r = bmac::sim::run(&spec).unwrap();
    assert_eq!(r.beam_model.name(), "arc-modal");
    let time_error = match (c.actuation, r.actuation_time) {
        (Some(a), Some(b)) => rel(b, a) + c.time_uncertainty,
        (None, None) => 0.0,
        _ => f64::INFINITY,
    };
    StripRun {
        name: format!("{:.3} x {} mm {} gap {}", c.length_mm, c.width_mm, c.feed, c.gap_mm),
        warned: r.warnings.iter().any(|w| w.code == "dynamics-unvalidated"),
        actuation: r.actuation_time,
        time_error,
        travel_error: rel(r.tip_travel_max * 1e3, c.travel_max_mm) + c.travel_uncertainty,
    }
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn the_reduced_dynamic_strip_meets_the_budget_on_other_strips() {
    let cases = strip_cases();
    assert!(cases.len() >= 48, "the strips table holds {} cases", cases.len());
    let runs: Vec<StripRun> = cases.par_iter().map(strip_run).collect();
    for r in &runs {
        println!(
            "{}: actuation {:?} off {:.2e}, maximum travel {:.2e}{}",
            r.name,
            r.actuation,
            r.time_error,
            r.travel_error,
            if r.warned { " (warned)" } else { "" }
        );
    }
    // The largest travel (measured worst 2.2e-5, the reference's uncertainty included).
    let worst_travel = runs.iter().map(|r| r.travel_error).fold(0.0, f64::max);
    assert!(worst_travel <= 1e-3, "largest travel off by {worst_travel:.2e}");
    // The actuation where it does not warn `dynamics-unvalidated` (measured worst 8.6e-4,
    // 16.667 x 8 mm at 0.5 mm; at the old tolerance of 1e-8 L five cases were over, worst
    // 2.2e-3).
    let over: Vec<&String> = runs.iter().filter(|r| !r.warned && r.time_error > 1e-3).map(|r| &r.name).collect();
    assert!(over.is_empty(), "{} unwarned actuations over the 1e-3 budget: {over:?}", over.len());
    // Width alone (no weight) changes nothing physical: the same length, feed and gap agree
    // (measured 5.7e-5 at most; 1.9e-3 at the old tolerance).
    for (a, b) in cases.iter().zip(&runs) {
        for (c, d) in cases.iter().zip(&runs) {
            let same = a.length_mm == c.length_mm && a.feed == c.feed && a.gap_mm == c.gap_mm;
            if let (true, Some(x), Some(y)) = (same, b.actuation, d.actuation) {
                assert!(rel(x, y) < 1e-4, "{} against {}: {x} and {y}", b.name, d.name);
            }
        }
    }
}

//! The full model's dynamic beam under step-size control, with its hand-over to the
//! quasi-static mode (issue 18, item 2), against the fixed steps it took before (80 a first
//! bending period through the whole run, `Stepping::Fixed`), on the same cells; and the step
//! count of the 20.26 mm strip the issue measured at 297 152 beam solves.

use crate::common;

use assert_cmd::Command;
use bmac::sim::coupled::{CoupledOptions, CoupledRun};
use bmac::sim::dynamic::{self, Stepping, STEPS_PER_PERIOD};
use bmac::sim::strip::StripModel;
use bmac::sim::{self, BeamModel, ValveSpec};
use common::{parse, rel, seed_with, shipped};

/// The seed valve with `edits`, full model, dynamic beam, on `cells` cells.
fn seed_dynamic(cells: usize, edits: &[(&str, &str)]) -> ValveSpec {
    let mut text =
        seed_with("fidelity = \"auto\"", &format!("fidelity = \"full\"\nbeam_mode = \"dynamic\"\ncells = {cells}"));
    for (from, to) in edits {
        assert!(text.contains(from), "no `{from}` in the seed");
        text = text.replacen(from, to, 1);
    }
    parse(&text).unwrap().spec
}

fn fixed(spec: &ValveSpec, per_period: f64) -> CoupledRun {
    let (run, _) =
        dynamic::run_with(spec, &StripModel::new(spec), &CoupledOptions::default(), Stepping::Fixed(per_period));
    assert!(run.status.is_ok(), "{:?}", run.status);
    run
}

/// The controlled run of `spec` against the fixed steps at `per_period` a period: the relative
/// differences of the actuation time and of the largest travel, and the controlled steps.
fn against_fixed(spec: &ValveSpec, per_period: f64) -> (f64, f64, u64) {
    let new = sim::run(spec).unwrap();
    assert!(new.status.is_ok(), "{:?}", new.status);
    assert_eq!(new.beam_model, BeamModel::FdmDynamic);
    let old = fixed(spec, per_period);
    let (t, t_old) = (new.actuation_time.unwrap(), old.actuation_time.unwrap());
    (
        rel(t, t_old),
        rel(new.tip_travel_max, old.tip_travel_max),
        new.counters.dynamic_steps + new.counters.rejected_steps,
    )
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn controlled_steps_keep_the_fixed_steps_answers() {
    // Where the fixed steps' own time error is small (the strip closes many periods after the
    // wetting starts), the controlled steps stay within 1e-3 of them at the same cells: measured
    // 5e-6 to 4.7e-4 here at 40 cells (the controlled steps' own error: 1e-4 or less at a ten
    // times tighter budget), 1e-5 or less on the same cases at 200 (BENCHMARKS.md, "Dynamics").
    let cases: [(&str, &[(&str, &str)]); 5] = [
        ("clamp-fed, gap 3 mm", &[]),
        ("tip-fed, gap 3 mm", &[("side = \"clamp\"", "side = \"tip\"")]),
        ("tip-fed, gap 0.5 mm", &[("side = \"clamp\"", "side = \"tip\""), ("gap_mm = 3.0", "gap_mm = 0.5")]),
        ("under its weight, gap 3 mm", &[("gravity = \"none\"", "gravity = \"toward-tape\"")]),
        (
            "a 10 mm channel, gap 3 mm",
            &[("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 4.0")],
        ),
    ];
    for (name, edits) in cases {
        let (dt, dz, steps) = against_fixed(&seed_dynamic(40, edits), STEPS_PER_PERIOD);
        println!("{name}: actuation {dt:+.2e}, largest travel {dz:+.2e}, {steps} steps");
        assert!(dt.abs() < 1e-3 && dz.abs() < 1e-3, "{name}: {dt:.2e}, {dz:.2e}");
    }
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn controlled_steps_converge_where_the_fixed_steps_do_not() {
    // The seed strip at gap 0.5 mm closes within its first bending period, where 80 fixed steps a
    // period are 2-3e-3 late against their own limit (at 200 cells: 0.036210 s at 80 a period,
    // 0.036152 at 320, 0.036133 at 640; here 3.1e-3 against 640). The controlled steps are within
    // 1e-3 of 640 a period (7.2e-4 here, 2e-5 at 200 cells).
    let spec = seed_dynamic(40, &[("gap_mm = 3.0", "gap_mm = 0.5")]);
    let (coarse, _, _) = against_fixed(&spec, STEPS_PER_PERIOD);
    let (fine, dz, steps) = against_fixed(&spec, 640.0);
    println!("gap 0.5 mm: against 80 a period {coarse:+.2e}, against 640 {fine:+.2e} ({dz:+.2e}), {steps} steps");
    assert!(fine.abs() < 1e-3 && dz.abs() < 1e-3, "{fine:.2e} {dz:.2e}");
    assert!(coarse.abs() > fine.abs());
}

/// `bmac run` of the 20.26 mm strip before its steps were controlled (release binary of commit
/// 530100e, 200 cells, 80 fixed steps a period: 297 053 beam steps, 41.5 s).
const OLD_ACTUATION: f64 = 0.3105567694053575;
const OLD_TRAVEL_MAX: f64 = 3.581453373344778e-3;

#[test]
fn the_20mm_strip_takes_a_few_thousand_steps() {
    let design = shipped("full-dynamic-20mm.toml");
    // The old run observed the mid-plane (before the gap was the clearance to the facing
    // surface): so does this one.
    let spec = ValveSpec { closing_point: sim::ClosingPoint::MidPlane, ..design.spec };
    let r = sim::run(&spec).unwrap();
    assert!(r.status.is_ok(), "{:?}", r.status);
    assert_eq!(r.beam_model, BeamModel::FdmDynamic);
    let (steps, rejected) = (r.counters.dynamic_steps, r.counters.rejected_steps);
    println!(
        "20.26 mm strip: {steps} steps, {rejected} rejected, actuation {:.6} s ({:+.1e}), largest travel {:.6} mm ({:+.1e})",
        r.actuation_time.unwrap(),
        rel(r.actuation_time.unwrap(), OLD_ACTUATION),
        r.tip_travel_max * 1e3,
        rel(r.tip_travel_max, OLD_TRAVEL_MAX)
    );
    // Measured 1 965 and 6: the vibration the wetting starts needs ~30 steps a period until it
    // has decayed below the budget (about 0.8 s), then a hundred quasi-static steps to t_end.
    assert!(steps + rejected < 3000, "{steps} + {rejected}");
    assert!(rejected * 20 < steps, "{rejected} of {steps} rejected");
    assert!(rel(r.actuation_time.unwrap(), OLD_ACTUATION) < 1e-3);
    assert!(rel(r.tip_travel_max, OLD_TRAVEL_MAX) < 1e-3);
    let detail = r.status_detail().unwrap();
    assert!(detail.contains(&format!("{steps} time steps taken, {rejected} rejected")), "{detail}");
}

#[test]
fn status_detail_reports_the_steps_of_a_dynamic_strip() {
    let out = Command::cargo_bin("bmac")
        .unwrap()
        .args(["run", "--format", "json"])
        .arg(common::design_path("full-dynamic-20mm.toml"))
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["status"], "ok");
    let detail = v["status_detail"].as_str().unwrap();
    assert!(detail.starts_with("dynamic strip: ") && detail.contains("rejected by the error control"), "{detail}");
    // A quasi-static run has nothing to report there.
    let seed = Command::cargo_bin("bmac")
        .unwrap()
        .args(["run", "--format", "json"])
        .arg(common::design_path("seed-bmac.toml"))
        .output()
        .unwrap();
    let v: serde_json::Value = serde_json::from_slice(&seed.stdout).unwrap();
    assert!(v["status_detail"].is_null(), "{}", v["status_detail"]);
}

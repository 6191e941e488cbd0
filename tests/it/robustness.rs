//! Stress tests of input handling and numerical stability: every numeric key of a design set
//! to extreme values either is rejected with a located error or runs to a result whose numbers
//! are finite (or whose status says why not). Nothing panics.

use crate::common;

use bmac::sim;

const EXTREMES: [&str; 13] =
    ["0.0", "-1.0", "1e-300", "1e-9", "1e-3", "0.5", "3.0", "1e3", "1e5", "1e9", "1e300", "inf", "nan"];

/// `key = value` lines of a design, with their line index.
fn numeric_lines(text: &str) -> Vec<(usize, String)> {
    text.lines()
        .enumerate()
        .filter_map(|(i, l)| {
            let (key, value) = l.split_once('=')?;
            let v = value.split('#').next()?.trim();
            v.parse::<f64>().ok().map(|_| (i, key.trim().to_string()))
        })
        .collect()
}

/// An ok run reports finite numbers within physical bounds (a point of an inextensible strip
/// of length L moves at most 2L; events lie in [0, t_end]); a failed one a typed status with
/// its counters. Returns the failure kind, if any.
fn check_result(label: &str, spec: &sim::ValveSpec, r: &sim::RunResult) -> Option<&'static str> {
    assert!(r.curvature_wet.is_finite(), "{label}");
    if !r.status.is_ok() {
        let detail = r.status.detail().unwrap_or_default();
        assert!(r.status.kind().is_some() && detail.contains("t = "), "{label}: {:?}", r.status);
        return r.status.kind();
    }
    assert!(r.tip_travel_max.is_finite(), "{label}: travel {}", r.tip_travel_max);
    assert!(r.tip_travel_max.abs() <= 2.0 * spec.strip_length * (1.0 + 1e-12), "{label}: {}", r.tip_travel_max);
    if let Some(t) = r.actuation_time {
        assert!(t.is_finite() && (0.0..=spec.t_end).contains(&t), "{label}: actuation {t}");
        assert!(r.tip_travel_max >= spec.gap * (1.0 - 1e-9), "{label}: closes below the gap");
    } else {
        assert!(r.tip_travel_max < spec.gap, "{label}: reaches the gap but never closes");
    }
    if let Some(t) = r.full_wet_time {
        assert!(t.is_finite() && t > 0.0 && t <= spec.t_end, "{label}: wetting {t}");
    }
    None
}

/// Rejected with a located error, refused by the work budget, ran, and the failures by kind.
#[derive(Debug, Default)]
struct Tally {
    rejected: usize,
    refused: usize,
    ran: usize,
    failures: Vec<(String, &'static str)>,
}

fn sweep(text: &str, fidelity: &str) -> Tally {
    let mut tally = Tally::default();
    let lines: Vec<&str> = text.lines().collect();
    for (i, key) in numeric_lines(text) {
        if key == "schema_version" {
            continue;
        }
        for v in EXTREMES {
            let mut changed: Vec<String> = lines.iter().map(|s| s.to_string()).collect();
            changed[i] = format!("{key} = {v}");
            let mut design = changed.join("\n");
            design = design.replace("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\""));
            let label = format!("{key} = {v} ({fidelity})");
            match common::parse(&design) {
                Err(e) => {
                    let msg = e.to_string();
                    assert!(msg.contains("test.toml:"), "{label}: unlocated error {msg}");
                    tally.rejected += 1;
                }
                Ok(d) => {
                    let mut spec = d.spec;
                    spec.cells = spec.cells.min(60);
                    spec.beam_nodes = spec.beam_nodes.min(60);
                    match sim::run(&spec) {
                        Ok(r) => {
                            if let Some(kind) = check_result(&label, &spec, &r) {
                                tally.failures.push((label, kind));
                            }
                            tally.ran += 1;
                        }
                        Err(e) => {
                            let msg = e.to_string();
                            assert!(msg.contains("max_work") || msg.contains("MB"), "{label}: {msg}");
                            tally.refused += 1;
                        }
                    }
                }
            }
        }
    }
    tally
}

/// The seed design with every property written out, so that each can be swept.
fn explicit_seed() -> String {
    common::seed_with(
        "grade = \"whatman-41\"",
        "grade = \"whatman-41\"\nthickness_um = 220.0\nbasis_weight_g_m2 = 85.0\nporosity = 0.75\nmodulus_dry_mpa = 286.0\n\
         modulus_wet_mpa = 20.0\nhygro_strain_max = 0.008\nhygro_strain_exponent = 1.0\nwashburn_mm2_per_s = 8.344\n\
         permeability_m2 = 2e-12",
    )
    .replace("kind = \"scotch-magic-810\"", "kind = \"scotch-magic-810\"\nthickness_um = 58.0\nmodulus_mpa = 300.0\ndensity_kg_m3 = 1440.0")
    .replace(
        "kind = \"water-20c\"",
        "kind = \"water-20c\"\ndensity_kg_m3 = 998.2\nviscosity_mpa_s = 1.002\nsurface_tension_mn_m = 72.7\n\
         contact_angle_deg = 0.0\nswelling_factor = 1.0",
    )
    .replace("side = \"clamp\"", "side = \"clamp\"\n[[feed.channel]]\nlength_mm = 5.0\nwidth_mm = 2.0")
        + "\n[load]\ndynamic_pressure_scale = 1.0\n"
}

fn report(name: &str, t: &Tally) {
    println!(
        "{name}: {} rejected with a located error, {} refused by the budget, {} ran",
        t.rejected, t.refused, t.ran
    );
    for (label, kind) in &t.failures {
        println!("  {label}: {kind}");
    }
}

#[test]
fn extreme_values_are_rejected_or_run_cleanly() {
    let t = sweep(&explicit_seed(), "auto");
    report("auto", &t);
    // Every one of the 13 extremes of the 24 numeric keys is accounted for.
    assert_eq!(t.rejected + t.refused + t.ran, 24 * 13);
    assert!(t.rejected > 100 && t.ran > 100, "{t:?}");
    // A run that fails is a strip buckling under a huge fluid-conveying compression (a wicking
    // rate of 1e9 mm²/s, or its term scaled by 1e9); nothing else fails.
    assert!(t.failures.iter().all(|(_, kind)| *kind == "buckling"), "{t:?}");
    assert_eq!(t.failures.len(), 2, "{t:?}");
}

#[test]
#[ignore = "slow tier (over 10 s, BENCHMARKS.md \"Test suite\"): cargo test --release -- --ignored"]
fn extreme_values_in_the_full_model() {
    let t = sweep(&explicit_seed().replace("gravity = \"none\"", "gravity = \"toward-tape\""), "full");
    report("full", &t);
    assert_eq!(t.rejected + t.refused + t.ran, 24 * 13);
    assert!(t.rejected > 100 && t.ran > 100, "{t:?}");
    // Besides those two, only a 100 m strip hanging under its own weight fails (the Newton
    // iteration of a strip folded far past a half turn), with a typed status.
    let allowed =
        |label: &str, kind: &str| kind == "buckling" || (kind == "beam-newton" && label.starts_with("length_mm = 1e5"));
    assert!(t.failures.iter().all(|(label, kind)| allowed(label, kind)), "{t:?}");
}

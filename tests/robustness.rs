//! Stress tests of input handling and numerical stability: every numeric key of a design set
//! to extreme values either is rejected with a located error or runs to a result whose numbers
//! are finite (or whose status says why not). Nothing panics.

mod common;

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

fn check_result(label: &str, r: &sim::RunResult) {
    if r.status.is_ok() {
        assert!(r.tip_travel_max.is_finite(), "{label}: travel {}", r.tip_travel_max);
        assert!(r.curvature_wet.is_finite(), "{label}");
        if let Some(t) = r.actuation_time {
            assert!(t.is_finite() && t >= 0.0, "{label}: actuation {t}");
        }
        if let Some(t) = r.full_wet_time {
            assert!(t.is_finite() && t > 0.0, "{label}: wetting {t}");
        }
    }
}

fn sweep(text: &str, fidelity: &str) -> (usize, usize) {
    let (mut rejected, mut ran) = (0, 0);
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
                    rejected += 1;
                }
                Ok(d) => {
                    let mut spec = d.spec;
                    spec.cells = spec.cells.min(60);
                    match sim::run(&spec) {
                        Ok(r) => check_result(&label, &r),
                        Err(e) => panic!("{label}: a validated design failed to choose a model: {e}"),
                    }
                    ran += 1;
                }
            }
        }
    }
    (rejected, ran)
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

#[test]
fn extreme_values_are_rejected_or_run_cleanly() {
    let text = explicit_seed();
    let (rejected, ran) = sweep(&text, "auto");
    println!("reduced: {rejected} rejected with a located error, {ran} ran");
    assert!(rejected > 0 && ran > 0);
}

#[test]
fn extreme_values_in_the_full_model() {
    let text = explicit_seed().replace("gravity = \"none\"", "gravity = \"toward-tape\"");
    let (rejected, ran) = sweep(&text, "full");
    println!("full: {rejected} rejected with a located error, {ran} ran");
    assert!(rejected > 0 && ran > 0);
}

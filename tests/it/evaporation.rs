//! Evaporation and a finite sample in the front models (issue 23, items 1–2), against the
//! independent reference `tools/reference/evaporation.py` (scipy quadrature of Darcy's law
//! with a distributed sink, written from the physics).

use bmac::flow::{FeedPath, WashburnPath};
use bmac::sim::coupled;
use serde_json::Value;

use crate::common::{parse, reference_json, reference_segment, rel, seed_with};

fn reference() -> Value {
    reference_json("evaporation.json")
}

fn numbers(v: &Value) -> Vec<f64> {
    v.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect()
}

/// The path and inlet head of a reference case's inputs.
fn path_of(case: &Value) -> (FeedPath, f64) {
    let inputs = &case["inputs"];
    let f = |v: &Value, k: &str| v[k].as_f64().unwrap_or_else(|| panic!("{k}"));
    let segments = inputs["segments"].as_array().unwrap().iter().map(|s| reference_segment(s, inputs)).collect();
    (FeedPath { segments }, f(inputs, "inlet_pressure"))
}

#[test]
fn a_uniform_strip_follows_the_closed_form_and_stalls_at_s_max() {
    let case = &reference()["uniform"];
    let (path, head) = path_of(case);
    let front = WashburnPath::new(&path, head);
    let mut worst: f64 = 0.0;
    for (s, t) in numbers(&case["positions"]).into_iter().zip(numbers(&case["times"])) {
        worst = worst.max(rel(front.time_at(s), t));
    }
    for (t, s) in numbers(&case["at_times"]).into_iter().zip(numbers(&case["fronts"])) {
        worst = worst.max(rel(front.position_at(t), s));
    }
    let s_max = case["s_max"].as_f64().unwrap();
    let stall = rel(front.reach(), s_max);
    println!("uniform strip: worst {worst:.2e}, stall {stall:.2e}");
    // Measured: 4e-15 on the times and fronts, 1e-16 on the stall; the issue asks for 1e-9.
    assert!(worst < 1e-9 && stall < 1e-9, "{worst} {stall}");
    assert!(front.stalls());
    assert!(front.time_at(s_max * (1.0 + 1e-9)).is_infinite());
}

#[test]
fn a_multi_segment_path_matches_the_quadrature_of_darcys_law() {
    let json = reference();
    let mut worst: f64 = 0.0;
    for key in ["multi", "stall"] {
        let case = &json[key];
        let (path, head) = path_of(case);
        let front = WashburnPath::new(&path, head);
        for (s, t) in numbers(&case["positions"]).into_iter().zip(numbers(&case["times"])) {
            worst = worst.max(rel(front.time_at(s), t));
            worst = worst.max(rel(front.position_at(t), s));
        }
        if let Some(v) = case.get("evaporated") {
            for (s, v) in numbers(&case["positions"]).into_iter().zip(numbers(v)) {
                worst = worst.max(rel(front.evaporated_to(s), v));
                worst = worst.max(rel(front.evaporated_at(front.time_at(s)), v));
            }
        }
        if let Some(stall) = case.get("stall") {
            worst = worst.max(rel(front.reach(), stall.as_f64().unwrap()));
        }
    }
    println!("multi-segment paths: worst {worst:.2e}");
    // Measured: 4e-13 (the reference's quadrature is to 1e-13); bound 1e-9.
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn a_finite_sample_runs_out_by_the_volume_balance() {
    let json = reference();
    let mut worst: f64 = 0.0;
    for key in ["multi", "stall"] {
        let case = &json[key];
        let (path, head) = path_of(case);
        let samples = numbers(&case["samples"]);
        let times = numbers(&case["exhausted_s"]);
        let places = numbers(&case["exhausted_at"]);
        for ((volume, t), s) in samples.into_iter().zip(times).zip(places) {
            let front = WashburnPath::new(&path, head).with_sample(volume);
            let (t_ex, s_ex) = front.exhaustion().expect("the sample runs out");
            worst = worst.max(rel(t_ex, t)).max(rel(s_ex, s));
            // The balance itself: pore volume behind the front plus evaporated is the sample.
            let intake = path.pore_volume_to(s_ex) + front.evaporated_at(t_ex);
            worst = worst.max(rel(intake, volume));
            assert_eq!(front.position_at(10.0 * t_ex), s_ex);
            assert!(front.time_at(s_ex * (1.0 + 1e-6)).is_infinite() || s_ex >= path.length());
        }
    }
    println!("sample exhaustion: worst {worst:.2e}");
    // Measured: 2e-13; bound 1e-9.
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn hsmac_with_a_sink_matches_the_reduced_front_to_its_discretisation_error() {
    let case = &reference()["multi"];
    let (path, head) = path_of(case);
    let mut spec = parse(&seed_with("fidelity = \"auto\"", "fidelity = \"full\"")).unwrap().spec;
    spec.path = path;
    spec.inlet_pressure = head;
    spec.t_end = 2000.0;
    // The HSMAC arrival times against the reference's, with and without evaporation.
    let mut error = |cells: usize, evaporation: f64, times: &str| {
        spec.cells = cells;
        spec.path.segments.iter_mut().for_each(|s| s.evaporation = evaporation);
        let (flow, status) = coupled::flow_only(&spec, &[]);
        assert!(status.is_ok());
        let mut worst: f64 = 0.0;
        for (s, t) in numbers(&case["positions"]).into_iter().zip(numbers(&case[times])) {
            worst = worst.max(rel(flow.time_at_position(s).unwrap(), t));
        }
        worst
    };
    let e = case["inputs"]["evaporation"].as_f64().unwrap();
    let (mut wet_worst, mut dry_worst): (f64, f64) = (0.0, 0.0);
    for cells in [50, 100, 200, 400] {
        let (wet, dry) = (error(cells, e, "times"), error(cells, 0.0, "times_without_evaporation"));
        println!("HSMAC at {cells} cells: arrival error {wet:.3e} with evaporation, {dry:.3e} without");
        (wet_worst, dry_worst) = (wet_worst.max(wet), dry_worst.max(dry));
    }
    // Measured (50, 100, 200, 400 cells): 7.6e-4, 2.6e-4, 2.9e-4, 3.9e-5 with evaporation;
    // 6.9e-4, 1.4e-4, 9.2e-5, 1.3e-4 without. This path's HSMAC error (papers of different
    // capillary pressure, an incline, a head) is not monotone in the grid with or without the
    // sinks; they add nothing beyond it: the worst with evaporation is 1.1x the worst without.
    assert!(wet_worst < 1e-3, "{wet_worst}");
    assert!(wet_worst < 2.0 * dry_worst, "{wet_worst} vs {dry_worst}");
}

#[test]
fn humidity_and_temperature_give_carriers_rate_and_conflicts_are_errors() {
    let with = |extra: &str| parse(&seed_with("gravity = \"none\"", &format!("gravity = \"none\"\n{extra}")));
    let d = with("relative_humidity = 0.5\ntemperature_c = 25.0").unwrap();
    let e = d.spec.path.strip().evaporation;
    // Carrier's equation by hand: 0.089 · 3.1687 kPa · 0.5 / 2441.98 kJ/kg / 998.2 kg/m³
    // (water at 20 °C, the seed's fluid) = 5.7847e-8 m/s.
    assert!(rel(e, 5.7847e-8) < 1e-4, "{e}");
    let strip = d.spec.path.strip();
    assert_eq!(strip.exposed_faces, 1.0);
    for (extra, key) in [
        ("relative_humidity = 0.5", "temperature_c"),
        ("temperature_c = 25.0", "relative_humidity"),
        ("evaporation_um_per_s = 0.1\nrelative_humidity = 0.5\ntemperature_c = 25.0", "not both"),
        ("evaporation_um_per_s = -1.0", "evaporation_um_per_s"),
    ] {
        let err = with(extra).unwrap_err().to_string();
        assert!(err.contains(key) && err.contains("test.toml"), "{extra}: {err}");
    }
    let channel = "[[feed.channel]]\nlength_mm = 10.0\nwidth_mm = 2.0\nbacked = true\n\n[[feed.channel]]\nlength_mm = 5.0\nwidth_mm = 2.0\n\n[valve]";
    let d = parse(
        &seed_with("[valve]", channel).replace("gravity = \"none\"", "gravity = \"none\"\nevaporation_um_per_s = 0.1"),
    )
    .unwrap();
    let faces: Vec<f64> = d.spec.path.segments.iter().map(|s| s.exposed_faces).collect();
    assert_eq!(faces, [1.0, 2.0, 1.0]);
    assert_eq!(d.spec.path.segments[1].evaporation, 1e-7);
}

#[test]
fn a_stalling_front_warns_with_its_stall_length() {
    // The seed strip made 200 mm long, with 0.06 µm/s: it stalls at sqrt(psi phi h / e).
    let text = seed_with("length_mm = 20.0", "length_mm = 200.0")
        .replace("gravity = \"none\"", "gravity = \"none\"\nevaporation_um_per_s = 0.06");
    let spec = parse(&text).unwrap().spec;
    let strip = spec.path.strip();
    let m = strip.medium;
    let s_max = (m.washburn() * m.porosity * m.thickness / 0.06e-6).sqrt();
    let result = bmac::sim::run(&spec).unwrap();
    let w = result.warnings.iter().find(|w| w.code == "front-stalls").expect("front-stalls");
    assert!(w.message.contains(&format!("{:.3} mm", s_max * 1e3)), "{}: {s_max}", w.message);
    assert!(w.message.contains("evaporation"), "{}", w.message);
}

/// The seed strip with `[sample] volume_ul = v` and `fidelity`.
fn seed_with_sample(volume_ul: f64, fidelity: &str) -> bmac::sim::ValveSpec {
    let text = seed_with("fidelity = \"auto\"", &format!("fidelity = \"{fidelity}\""));
    parse(&format!("{text}\n[sample]\nvolume_ul = {volume_ul}\n")).unwrap().spec
}

#[test]
fn the_seed_strip_runs_out_of_a_small_sample_by_the_volume_balance() {
    // No channel, no evaporation: the front at s holds φ w h s, so a sample V runs out at
    // s = V/(φ w h), t = s²/ψ; at actuation (t_a) the valve took φ w h √(ψ t_a).
    let unlimited =
        bmac::sim::run(&parse(&seed_with("fidelity = \"auto\"", "fidelity = \"reduced\"")).unwrap().spec).unwrap();
    let t_a = unlimited.actuation_time.unwrap();
    let spec = seed_with_sample(1.0, "reduced");
    let strip = spec.path.strip();
    let (m, area) = (strip.medium, strip.area());
    let pores_per_length = m.porosity * area;
    let needed = pores_per_length * (m.washburn() * t_a).sqrt();
    let mut worst: f64 = 0.0;
    for volume_ul in [0.1 * needed * 1e9, 2.0 * needed * 1e9, 1.0] {
        let spec = seed_with_sample(volume_ul, "reduced");
        let r = bmac::sim::run(&spec).unwrap();
        let volume = volume_ul * 1e-9;
        let s = volume / pores_per_length;
        let t_ex = if s < strip.length { Some(s * s / m.washburn()) } else { None };
        match (r.sample.exhausted, t_ex) {
            (Some(a), Some(b)) => worst = worst.max(rel(a, b)),
            (a, b) => assert_eq!(a.is_some(), b.is_some(), "{volume_ul}: {a:?} vs {b:?}"),
        }
        let margin = r.sample.margin.unwrap();
        worst = worst.max(rel(margin, volume - needed));
        let warned = r.warnings.iter().any(|w| w.code == "sample-exhausted");
        assert_eq!(warned, volume < needed, "{volume_ul}");
        assert_eq!(r.closes, volume >= needed, "{volume_ul}");
    }
    println!("seed strip with a sample: worst {worst:.2e}");
    // Measured: 4e-16; bound 1e-9 (the issue's).
    assert!(worst < 1e-9, "{worst}");
}

#[test]
fn hsmac_stops_where_the_sample_runs_out() {
    // 1 µL in the seed strip: s = V/(φ w h) = 1.515 mm, t = s²/ψ = 0.275 s.
    let spec = seed_with_sample(1.0, "full");
    let strip = spec.path.strip();
    let s = 1e-9 / (strip.medium.porosity * strip.area());
    let t = s * s / strip.medium.washburn();
    let (flow, status) = coupled::flow_only(&spec, &[]);
    assert!(status.is_ok());
    let at = flow.sample_exhausted.expect("runs out");
    let stops = flow.position_at(spec.t_end);
    println!("HSMAC: runs out at {at} s ({t} exact), front {stops} m ({s} exact)");
    // Measured: 2.9e-7 on the time (the front's start: inertia and the initial fill) and
    // round-off on the place (the intake is counted exactly); bounds 10x and 1e-12.
    assert!(rel(at, t) < 3e-6 && rel(stops, s) < 1e-12, "{at} vs {t}, {stops} vs {s}");
}

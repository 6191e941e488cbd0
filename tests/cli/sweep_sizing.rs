//! Inverse sizing and a sweep over delay-channel length (issue 13, "what must be shown"):
//! `bmac size` and a grid sweep find the same channel length for a target actuation time, and
//! both match the closed form.
//!
//! **The closed form.** A delay channel of the strip's own paper and width, of length `ℓ`,
//! feeds a strip of length `L` at its free tip; no gravity, no inlet head. The path is then
//! one uniform strip of paper, so the front obeys Lucas–Washburn, `x(t)² = ψ t` (Lucas 1918;
//! Washburn, *Phys. Rev.* 17, 273, 1921), with `x` measured from the channel's inlet. The
//! liquid enters the strip at its tip, so at time `t` the last `l = x − ℓ` of the strip is wet.
//! The dry part, from the clamp, stays straight; the wet part bends at the wet bilayer's
//! eigencurvature `κ` (Timoshenko 1925) into a circular arc tangent to it, whose end moves
//! `(1 − cos κl)/κ` across the strip and turns by `κl`. The valve closes when the tip's facing
//! corner, `h/2` off the mid-plane (`h` the laminate), has moved the gap `g`: its travel is
//! `a (1 − cos κl)` with `a = 1/κ − h/2`, so at the wetted length `l_a = arccos(1 − g/a)/κ`
//! (the first crossing, `g < a`), which does not depend on `ℓ`. So the valve closes at
//! `t_a(ℓ) = (ℓ + l_a)²/ψ`, and the channel length for a target time `T` is
//! `ℓ* = √(ψ T) − l_a`.
//!
//! The same strip, fully wet, is one arc of length `L`: its corner's maximum travel is
//! `a (1 − cos κL)`, so the strip length for a target travel `D` is `arccos(1 − D/a)/κ`
//! (below a half turn, where the travel grows with `L`).

use crate::common::bmac;
use std::path::Path;

const BASE: &str = r#"schema_version = 1
name = "tip-fed-with-channel"
[strip]
length_mm = 20.0
width_mm = 4.0
[paper]
grade = "whatman-41"
[tape]
kind = "scotch-magic-810"
[fluid]
kind = "water-20c"
[feed]
side = "tip"
[[feed.channel]]
length_mm = 10.0
width_mm = 4.0
[valve]
gap_mm = 3.0
[environment]
gravity = "none"
[solver]
t_end_s = 600.0
"#;

const TARGET: f64 = 120.0;

/// ψ (mm²/s), κ (1/mm), the gap (mm) and `a = 1/κ − h/2` (mm) of the base design, from its
/// materials.
fn groups() -> (f64, f64, f64, f64) {
    let design = bmac::design::parse(
        &bmac::design::SourceFile::new("base.toml", BASE.into()),
        &bmac::design::Catalog::builtin(),
    )
    .unwrap();
    let spec = &design.spec;
    let psi = spec.path.strip().medium.washburn() * 1e6;
    assert_eq!(spec.path.segments.len(), 2);
    assert_eq!(spec.path.segments[0].medium, spec.path.strip().medium, "the channel is the strip's paper");
    assert_eq!(spec.path.segments[0].width, spec.path.strip().width, "and its width");
    let kappa = bmac::sim::run(spec).unwrap().curvature_wet * 1e-3;
    let h = (spec.laminate.paper.thickness + spec.laminate.tape.thickness) * 1e3;
    (psi, kappa, spec.gap * 1e3, 1.0 / kappa - 0.5 * h)
}

/// The closed-form channel length for a target time, mm, and the wetted length at
/// actuation, mm.
fn closed_form(target: f64) -> (f64, f64) {
    let (psi, kappa, gap, a) = groups();
    let wetted = (1.0 - gap / a).acos() / kappa;
    ((psi * target).sqrt() - wetted, wetted)
}

fn json(out: &[u8]) -> serde_json::Value {
    serde_json::from_slice(out).unwrap_or_else(|e| panic!("{e}: {}", String::from_utf8_lossy(out)))
}

fn write_base(dir: &Path) -> std::path::PathBuf {
    let base = dir.join("base.toml");
    std::fs::write(&base, BASE).unwrap();
    base
}

#[test]
fn size_finds_the_closed_form_channel_length() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_base(dir.path());
    let (expected, wetted) = closed_form(TARGET);
    assert!(expected > 5.0 && expected < 35.0 && wetted < 20.0, "a meaningful case: {expected} {wetted}");
    let out = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "120", "--within", "0,40", "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out.stdout);
    assert_eq!(v["key"], "feed.channel[0].length_mm");
    assert_eq!(v["status"], "ok");
    assert_eq!(v["fidelity"], "reduced");
    let value = v["value"].as_f64().unwrap();
    let time = v["actuation_time_s"].as_f64().unwrap();
    assert!((time - TARGET).abs() <= 1e-9 * TARGET, "time {time}");
    // Time to 1e-9 relative is length to about 5e-10 of the path, ~2e-8 mm.
    assert!((value - expected).abs() < 1e-6, "size {value} vs closed form {expected}");
    let margin = v["margin_mm"].as_f64().unwrap();
    assert!((margin - (v["tip_travel_max_mm"].as_f64().unwrap() - 3.0)).abs() < 1e-12);
}

#[test]
fn a_sweep_over_channel_length_recovers_the_sized_length() {
    let dir = tempfile::tempdir().unwrap();
    write_base(dir.path());
    let sweep = dir.path().join("sweep.toml");
    std::fs::write(
        &sweep,
        r#"schema_version = 1
base = "base.toml"
[[vary]]
key = "feed.channel[0].length_mm"
linspace = [0.0, 40.0, 41]
[target]
actuation_time_s = 120.0
[[objective]]
metric = "actuation_error_s"
sense = "min"
"#,
    )
    .unwrap();
    let results = dir.path().join("results.csv");
    let out = bmac().args(["sweep", "run"]).arg(&sweep).arg("--out").arg(&results).output().unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let (psi, _, _, _) = groups();
    let (expected, wetted) = closed_form(TARGET);

    // Every row is the closed form; the best row is next to the sized length.
    let mut reader = csv::Reader::from_path(&results).unwrap();
    let headers = reader.headers().unwrap().clone();
    let col = |name: &str| headers.iter().position(|h| h == name).unwrap();
    let (len_at, time_at, err_at) =
        (col("feed.channel[0].length_mm"), col("actuation_time_s"), col("actuation_error_s"));
    let mut best = (f64::INFINITY, f64::NAN);
    let mut rows = 0;
    for r in reader.records() {
        let r = r.unwrap();
        let length: f64 = r[len_at].parse().unwrap();
        let time: f64 = r[time_at].parse().unwrap();
        let closed = (length + wetted).powi(2) / psi;
        assert!((time - closed).abs() <= 1e-9 * closed, "length {length}: {time} vs {closed}");
        let error: f64 = r[err_at].parse().unwrap();
        assert!((error - (time - TARGET).abs()).abs() < 1e-12);
        if error < best.0 {
            best = (error, length);
        }
        rows += 1;
    }
    assert_eq!(rows, 41);

    let sized = bmac()
        .arg("size")
        .arg(dir.path().join("base.toml"))
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "120", "--within", "0,40", "--format", "json"])
        .output()
        .unwrap();
    let sized = json(&sized.stdout)["value"].as_f64().unwrap();
    let spacing = 1.0;
    assert!((best.1 - sized).abs() < spacing, "grid best {} vs sized {sized}", best.1);
    assert!((best.1 - expected).abs() < spacing, "grid best {} vs closed form {expected}", best.1);
    assert!(best.1 == sized.floor() || best.1 == sized.ceil(), "the best grid point brackets the root");

    // The run's selected design is that row, and `sweep rank` agrees.
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains(&format!("feed.channel[0].length_mm = {:.1}", best.1)), "{stdout}");
    let ranked = bmac()
        .args(["sweep", "rank"])
        .arg(&results)
        .arg("--sweep")
        .arg(&sweep)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert_eq!(ranked.status.code(), Some(0), "{}", String::from_utf8_lossy(&ranked.stderr));
    let v = json(&ranked.stdout);
    assert_eq!(v["selected"]["feed.channel[0].length_mm"].as_f64(), Some(best.1));
    assert_eq!(v["selected"]["pareto_rank"], 1);
}

#[test]
fn size_for_a_travel_and_for_an_unreachable_time() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_base(dir.path());
    let (_, kappa, _, a) = groups();
    let expected = (1.0 - 5.0 / a).acos() / kappa;
    let out = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "strip.length_mm", "--target-travel", "5", "--within", "5,40", "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out.stdout);
    let value = v["value"].as_f64().unwrap();
    assert!((value - expected).abs() < 1e-6, "strip length {value} vs closed form {expected}");
    assert!((v["tip_travel_max_mm"].as_f64().unwrap() - 5.0).abs() <= 5e-9);

    // 2000 s is beyond the slowest channel in [0, 40] mm (and beyond t_end): exit 1, with the range.
    let out = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "2000", "--within", "0,40"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let (psi, _, _, _) = groups();
    let (_, wetted) = closed_form(TARGET);
    let fastest = wetted * wetted / psi;
    assert!(stderr.contains("outside what `feed.channel[0].length_mm` in [0, 40] reaches"), "{stderr}");
    assert!(stderr.contains(&format!("{} s (at 0)", bmac::size::g(fastest))), "{stderr}");
    let out = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "2000", "--within", "0,40", "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let v = json(&out.stdout);
    assert_eq!(v["status"], "target-unreachable");
    assert!((v["achievable"]["min"].as_f64().unwrap() - fastest).abs() < 1e-9 * fastest);

    // A name key or an unknown key is a usage error.
    for key in ["paper.grade", "strip.lenght_mm"] {
        let out = bmac().arg("size").arg(&base).args(["--vary", key, "--target-time", "100"]).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{key}");
    }
}

/// The seed design shortened to valve A's 15 × 3 mm strip (clamp-fed Grade 41 on Scotch
/// tape, gap 3 mm so that `auto` keeps the reduced model).
fn valve_a_strip(dir: &Path) -> std::path::PathBuf {
    let text = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/seed-bmac.toml"))
        .unwrap()
        .replacen("length_mm = 20.0", "length_mm = 15.0", 1)
        .replacen("width_mm = 4.0", "width_mm = 3.0", 1);
    let path = dir.join("valve-a-strip.toml");
    std::fs::write(&path, text).unwrap();
    path
}

/// Issue 19, item 5: `--vary tape.thickness_um --target-travel 3.416051788467889 --within
/// 30,120` on the 15 mm seed strip reported "not-converged … a jump?". The travel is smooth
/// there; the Illinois root finder tested a halved end weight (2.85e-9) instead of the end's
/// value (5.7e-9) against the 3.4e-9 tolerance and stopped early. The reference root was
/// the issue's 118.482077 µm, on the mid-plane; on the tip's facing corner it is
/// 117.674019185 µm (`tools/reference/facing_corner.py`, which gives back the issue's
/// 118.4820765 on the mid-plane). bmac's root was 4.6e-7 µm from the issue's, within its rounding and the 1e-9 tolerance on the travel
/// (dq/dx = -0.022 mm/µm, so 3.4e-9 mm is 1.5e-7 µm). The 64-interval scan of the old search
/// solved the bracket [117.1875, 118.59375]; the ladder of `--within 30,120` now brackets in
/// [116, 120], where the old root finder happened to converge, so the old bracket is also
/// asked for directly: there the old finder stopped at 118.4820768 with a travel of
/// 3.416051783 mm and exit 1.
#[test]
fn sizing_the_tape_for_a_travel_converges_where_the_jump_test_fired() {
    let dir = tempfile::tempdir().unwrap();
    let design = valve_a_strip(dir.path());
    let target = 3.416051788467889;
    for within in ["30,120", "117.1875,118.59375"] {
        let out = bmac()
            .arg("size")
            .arg(&design)
            .args(["--vary", "tape.thickness_um", "--target-travel", &target.to_string(), "--within", within])
            .args(["--format", "json"])
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(0), "{within}: {}", String::from_utf8_lossy(&out.stderr));
        let v = json(&out.stdout);
        assert_eq!(v["status"], "ok");
        let value = v["value"].as_f64().unwrap();
        assert!(
            (value - 117.674019185).abs() < 1e-6,
            "{within}: tape thickness {value} vs the reference 117.674019185 µm"
        );
        let travel = v["tip_travel_max_mm"].as_f64().unwrap();
        assert!((travel - target).abs() <= 1e-9 * target, "{within}: travel {travel}");
    }
}

#[test]
fn size_steps_out_from_the_design_value_by_doubling() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_base(dir.path());
    let (expected, _) = closed_form(TARGET);
    // No --within: the ladder starts at the design's 10 mm and doubles or halves.
    let out = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "120", "--format", "json"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(0), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out.stdout);
    assert!((v["value"].as_f64().unwrap() - expected).abs() < 1e-6);
    assert_eq!(v["nominal"], 10.0);
    assert_eq!(v["default_within"], true);
    // The key's hard range: zero (no channel) to a kilometre.
    assert_eq!(v["within"], serde_json::json!([0.0, 1e6]));
    let (a, b) = (v["bracket"][0].as_f64().unwrap(), v["bracket"][1].as_f64().unwrap());
    assert!(a < expected && expected < b, "bracket [{a}, {b}] holds {expected}");
    let ladder = [10.0, 20.0, 5.0, 40.0, 2.5, 80.0];
    assert!(ladder.contains(&a) && ladder.contains(&b) && b / a == 2.0, "neighbouring ladder points: [{a}, {b}]");
    // Every run was reduced, and the pilot's estimate counted the same runs.
    let runs = v["evaluations"].as_u64().unwrap();
    assert_eq!(
        v["models"],
        serde_json::json!([{"fidelity": "reduced", "beam_model": "arc-exact", "runs": runs, "node_steps": v["work"]["node_steps"]}])
    );
    assert_eq!(v["estimate"]["runs"].as_u64(), Some(runs));
    assert!(v["max_work"].as_f64().unwrap() == 1e9, "the design's [solver] max_work");

    // The text summary names the models.
    let text = bmac()
        .arg("size")
        .arg(&base)
        .args(["--vary", "feed.channel[0].length_mm", "--target-time", "120"])
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&text.stdout);
    assert!(stdout.contains(&format!("{runs}: {runs} reduced (arc-exact)")), "{stdout}");
}

#[test]
fn a_search_over_max_work_is_refused_before_it_runs() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_base(dir.path());
    let args = ["--vary", "feed.channel[0].length_mm", "--target-time", "120", "--max-work", "100"];
    let out = bmac().arg("size").arg(&base).args(args).args(["--format", "json"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("node-steps") && stderr.contains("--max-work") && stderr.contains("reduced arc-exact"),
        "{stderr}"
    );
    let v = json(&out.stdout);
    assert_eq!(v["status"], "over-budget");
    assert_eq!(v["max_work"], 100.0);
    let estimate = v["estimate"]["node_steps"].as_f64().unwrap();
    assert!(estimate > 100.0, "{estimate}");

    // A dynamic-beam design: each run is a full dynamic run (about 6e5 node-steps since the
    // beam's steps follow the transient); the pilot plans them all and the search is refused
    // without running one.
    let dynamic = dir.path().join("dynamic.toml");
    std::fs::write(
        &dynamic,
        BASE.replace("t_end_s = 600.0", "t_end_s = 600.0\nfidelity = \"full\"\nbeam_mode = \"dynamic\""),
    )
    .unwrap();
    let out = bmac().arg("size").arg(&dynamic).args(&args[..4]).args(["--max-work", "1e6"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("full fdm-dynamic") && stderr.contains("over the limit of 1.00e6"), "{stderr}");
    assert!(out.stdout.is_empty());
}

#[test]
fn size_prints_progress_lines_off_a_terminal_unless_quiet() {
    let dir = tempfile::tempdir().unwrap();
    let base = write_base(dir.path());
    let args = ["--vary", "feed.channel[0].length_mm", "--target-time", "120"];
    let out = bmac().arg("size").arg(&base).args(args).env("BMAC_PROGRESS_INTERVAL_S", "0").output().unwrap();
    assert_eq!(out.status.code(), Some(0));
    let stderr = String::from_utf8_lossy(&out.stderr);
    let lines: Vec<&str> = stderr.lines().filter(|l| l.starts_with("progress: ")).collect();
    assert!(!lines.is_empty(), "{stderr}");
    for l in &lines {
        assert!(l.contains(" runs (") && l.contains(" runs/s, ETA ") && l.ends_with(" elapsed"), "{l}");
    }
    let quiet =
        bmac().arg("size").arg(&base).args(args).arg("--quiet").env("BMAC_PROGRESS_INTERVAL_S", "0").output().unwrap();
    assert_eq!(quiet.status.code(), Some(0));
    assert!(quiet.stderr.is_empty(), "{}", String::from_utf8_lossy(&quiet.stderr));
    assert_eq!(quiet.stdout, out.stdout);
}

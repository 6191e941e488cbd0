//! `bmac run --plot DIR` end to end (issue 9): the four charts exist as SVG and PNG, are not
//! empty, carry their axis labels (with units) and legends, the centreline chart has equal axis
//! scales, the outputs of `--series` are the same with and without `--plot`, and the PNG text
//! is drawn with no system fonts.
//!
//! `BMAC_RUN_PLOTS=DIR cargo test --release --test run_plots` keeps the seed's plots in DIR.

use crate::common::{self, bmac};

use std::path::Path;

use bmac::output::run_plots::PLOT_STEMS;

/// Width and height of a PNG, from its IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], &[0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a], "PNG signature");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

/// Dark pixels in the top `rows` rows of a PNG (the title band).
fn dark_pixels_on_top(bytes: &[u8], rows: u32) -> usize {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    let w = info.width as usize;
    buf[..w * rows as usize * 3].chunks(3).filter(|p| p[0] < 100 && p[1] < 100 && p[2] < 100).count()
}

/// Tick labels of an SVG chart: `(value, x, y)` of every `<text>` whose content is a number
/// and whose font is the smallest in the file (the tick font).
fn ticks(svg: &str) -> Vec<(f64, f64, f64, String)> {
    let mut out = Vec::new();
    let mut rest = svg;
    while let Some(start) = rest.find("<text ") {
        let tag_end = start + rest[start..].find('>').unwrap();
        let tag = &rest[start..tag_end];
        let close = tag_end + rest[tag_end..].find("</text>").unwrap();
        let body = rest[tag_end + 1..close].trim();
        let attr = |name: &str| -> Option<String> {
            let key = format!(" {name}=\"");
            let s = tag.find(&key)? + key.len();
            Some(tag[s..s + tag[s..].find('"')?].to_string())
        };
        if let (Ok(v), Some(x), Some(y), Some(size)) = (body.parse::<f64>(), attr("x"), attr("y"), attr("font-size")) {
            out.push((v, x.parse().unwrap(), y.parse().unwrap(), size));
        }
        rest = &rest[close..];
    }
    let smallest = out.iter().map(|t| t.3.parse::<f64>().unwrap()).fold(f64::INFINITY, f64::min);
    out.retain(|t| t.3.parse::<f64>().unwrap() == smallest);
    out
}

/// Pixels per data unit along x (labels on one row) and y (labels in one column).
fn scales(svg: &str) -> (f64, f64) {
    let t = ticks(svg);
    let bottom = t.iter().map(|t| t.2).fold(f64::NEG_INFINITY, f64::max);
    let left = t.iter().map(|t| t.1).fold(f64::INFINITY, f64::min);
    let xs: Vec<_> = t.iter().filter(|t| t.2 == bottom).collect();
    let ys: Vec<_> = t.iter().filter(|t| t.1 == left && t.2 != bottom).collect();
    assert!(xs.len() >= 3 && ys.len() >= 3, "tick labels found: {t:?}");
    let per = |a: f64, b: f64, pa: f64, pb: f64| ((pb - pa) / (b - a)).abs();
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    (per(x0.0, x1.0, x0.1, x1.1), per(y0.0, y1.0, y0.2, y1.2))
}

#[test]
fn seed_run_writes_four_charts_with_labels_and_legends() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("plots");
    let out = bmac().arg("run").arg(common::design_path("seed-bmac.toml")).arg("--plot").arg(&dir).output().unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stdout).contains("plots             8 files in"));
    for stem in PLOT_STEMS {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        assert_eq!(png_size(&png), (960, 600), "{stem}");
        assert!(png.len() > 10_000, "{stem}.png has {} bytes", png.len());
        let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
        assert!(svg.starts_with("<svg") && svg.len() > 10_000, "{stem}.svg");
        assert!(svg.contains("seed-bmac: "), "{stem}: title names the design");
    }
    let svg = |stem: &str| std::fs::read_to_string(dir.join(format!("{stem}.svg"))).unwrap();
    let has = |stem: &str, texts: &[&str]| {
        let s = svg(stem);
        for t in texts {
            assert!(s.contains(t), "{stem}.svg lacks {t:?}");
        }
    };
    // The actuation at 1.79 s and the travel's approach to its maximum (about 44 s) are more
    // than a tenth of the axis apart: a log time axis (issue 20).
    has(
        "tip_travel",
        &[
            "time (s, log scale)",
            "tip travel toward the tape side (mm)",
            "gap 3 mm",
            "actuation 1.79 s",
            "closes at 1.79 s",
        ],
    );
    // The reduced model's front is the exact Lucas-Washburn curve: one curve (issue 20).
    has("front", &["time (s)", "front position along the path (mm)", "front = Lucas-Washburn (exact)"]);
    assert!(!svg("front").contains("front (reduced model)"), "one curve, not two identical ones");
    has(
        "shapes",
        &[
            "x along the undeformed strip (mm)",
            "z toward the tape side (mm)",
            "t = 0 s",
            "t = 1.79 s (actuation)",
            "gap 3 mm",
        ],
    );
    has("saturation", &["position along the path (mm)", "saturation (liquid fraction of the pores)", "t = 0 s"]);
    // Shapes and profiles spread over the wetting (full wetting at 47.9 s), not over t_end = 300 s.
    let shapes = svg("shapes");
    assert_eq!(shapes.matches(">\nt = ").count() + shapes.matches(">t = ").count(), 8, "7 shapes and the actuation");
    assert!(shapes.contains("t = 47.9 s") && !shapes.contains("t = 300 s"));

    // Equal axis scales on the centreline chart; the time axis of the time charts ends after
    // full wetting (1.25 x 47.9 s), not at t_end.
    let (sx, sy) = scales(&shapes);
    assert!((sx / sy - 1.0).abs() < 0.03, "x {sx} px/mm, z {sy} px/mm");
    let t_max = ticks(&svg("front")).iter().filter(|t| t.0 > 0.0).map(|t| t.0).fold(0.0, f64::max);
    assert!((40.0..=60.0).contains(&t_max), "largest time tick {t_max}");

    if let Some(keep) = std::env::var_os("BMAC_RUN_PLOTS") {
        let keep = Path::new(&keep);
        std::fs::create_dir_all(keep).unwrap();
        for e in std::fs::read_dir(&dir).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), keep.join(e.file_name())).unwrap();
        }
    }
}

#[test]
fn equal_scales_hold_for_a_delay_channel_valve_and_the_full_model() {
    let root = tempfile::tempdir().unwrap();
    let full = root.path().join("full.toml");
    std::fs::write(&full, common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 60")).unwrap();
    for (name, design) in [("b", common::design_path("assay-valve-b-substrate.toml")), ("full", full)] {
        let dir = root.path().join(name);
        bmac().arg("run").arg(&design).arg("--plot").arg(&dir).assert().success();
        let (sx, sy) = scales(&std::fs::read_to_string(dir.join("shapes.svg")).unwrap());
        assert!((sx / sy - 1.0).abs() < 0.03, "{name}: x {sx} px/mm, z {sy} px/mm");
        let front = std::fs::read_to_string(dir.join("front.svg")).unwrap();
        assert!(front.contains("Lucas-Washburn (exact)"));
        if name == "full" {
            assert!(front.contains("front (HSMAC, full model)"));
        } else {
            assert!(front.contains("strip starts (35 mm)"), "the delay channel's end is marked");
        }
    }
}

#[test]
fn series_csv_is_the_same_with_and_without_plots_and_animation() {
    let root = tempfile::tempdir().unwrap();
    let seed = common::design_path("seed-bmac.toml");
    let (a, b) = (root.path().join("a.csv"), root.path().join("b.csv"));
    bmac().arg("run").arg(&seed).arg("--series").arg(&a).args(["--series-samples", "50"]).assert().success();
    bmac()
        .arg("run")
        .arg(&seed)
        .arg("--series")
        .arg(&b)
        .args(["--series-samples", "50", "--vtk-frames", "7"])
        .arg("--vtk")
        .arg(root.path().join("v"))
        .arg("--plot")
        .arg(root.path().join("p"))
        .assert()
        .success();
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
    let (fa, fb) = (root.path().join("fa.csv"), root.path().join("fb.csv"));
    bmac().arg("run").arg(&seed).arg("--fields").arg(&fa).args(["--field-times", "8,24"]).assert().success();
    bmac()
        .arg("run")
        .arg(&seed)
        .arg("--fields")
        .arg(&fb)
        .args(["--field-times", "8,24"])
        .arg("--plot")
        .arg(root.path().join("p2"))
        .assert()
        .success();
    assert_eq!(std::fs::read(&fa).unwrap(), std::fs::read(&fb).unwrap());
}

#[test]
fn existing_plots_are_kept_without_force() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("p");
    let seed = common::design_path("seed-bmac.toml");
    bmac().arg("run").arg(&seed).arg("--plot").arg(&dir).assert().success();
    let before = std::fs::read(dir.join("front.png")).unwrap();
    std::fs::write(dir.join("front.png"), b"mine").unwrap();
    let out = bmac().arg("run").arg(&seed).arg("--plot").arg(&dir).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty(), "refused before solving");
    assert_eq!(std::fs::read(dir.join("front.png")).unwrap(), b"mine");
    bmac().arg("run").arg(&seed).arg("--plot").arg(&dir).arg("--force").assert().success();
    assert_eq!(std::fs::read(dir.join("front.png")).unwrap(), before);
}

#[test]
fn plots_render_text_with_no_system_fonts() {
    // No environment at all and fontconfig pointed at nothing: glyphs can only come from the
    // font compiled into the binary.
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("p");
    let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("bmac"))
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .arg("--plot")
        .arg(&dir)
        .env_clear()
        .env("FONTCONFIG_FILE", "/dev/null")
        .env("FONTCONFIG_PATH", "/nonexistent")
        .env("HOME", "/nonexistent")
        .env("XDG_DATA_DIRS", "/nonexistent")
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    for stem in PLOT_STEMS {
        let png = std::fs::read(dir.join(format!("{stem}.png"))).unwrap();
        let ink = dark_pixels_on_top(&png, 600 / 16);
        assert!(ink > 500, "{stem}: title glyphs drawn ({ink} dark pixels)");
    }
}

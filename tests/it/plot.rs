//! Charts: files written, PNG and SVG well formed, text from the embedded font only, and
//! degenerate data handled without a panic.
//!
//! `BMAC_PLOT_EXAMPLES=DIR cargo test --release --test plot examples` also keeps one example of
//! each chart kind in DIR, to look at.

use std::path::Path;

use bmac::output::plot::{
    render_png, render_svg, write_chart, Axis, Category, Chart, Draw, HistogramChart, LineChart, PlotError, RefLine,
    ScatterChart, ScatterPoint, Series, DEFAULT_SIZE,
};

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0d, 0x0a, 0x1a, 0x0a];

fn travel_chart() -> LineChart {
    let t: Vec<f64> = (0..=60).map(|i| i as f64 * 0.05).collect();
    let travel: Vec<(f64, f64)> = t.iter().map(|&t| (t, 8.11 * (1.0 - (-t / 1.2).exp()))).collect();
    let front: Vec<(f64, f64)> = t.iter().map(|&t| (t, 2.4 * t.sqrt())).collect();
    LineChart::new("Tip travel of the seed valve", "time (s)", "tip travel (mm)")
        .with_series(Series::line("tip travel (reduced model)", travel))
        .with_series(Series::line("front position", front).dashed())
        .with_series(Series::markers("measured", vec![(0.5, 2.6), (1.0, 4.5), (1.5, 5.7), (2.5, 7.1)]))
        .with_hline(RefLine::new(3.0, "gap 3 mm"))
        .with_vline(RefLine::new(0.62, "actuation 0.62 s"))
}

fn log_chart() -> LineChart {
    let pts: Vec<(f64, f64)> = (0..30).map(|i| 10f64.powf(-3.0 + i as f64 * 0.15)).map(|h| (h, 0.8 * h * h)).collect();
    let first: Vec<(f64, f64)> = pts.iter().map(|&(h, e)| (h, e * 50.0 / h)).collect();
    LineChart::new("Convergence", "cell size (m)", "error in actuation time (s)")
        .with_series(Series::line("second order", pts).drawn(Draw::LineAndMarkers))
        .with_series(Series::line("first order", first).drawn(Draw::LineAndMarkers).dashed())
        .log_x()
        .log_y()
}

fn pareto_chart() -> ScatterChart {
    let mut c = ScatterChart::new("Sweep: actuation time against travel", "actuation time (s)", "tip travel (mm)");
    for i in 0..40 {
        let x = 0.5 + (i as f64 * 0.37) % 6.0;
        let y = 2.0 + ((i * 7) % 11) as f64 * 0.8;
        let category = if y < 3.5 { Category::Infeasible } else { Category::Normal };
        c = c.with_point(ScatterPoint::new(x, y, category));
    }
    c.with_point(ScatterPoint::new(1.79, 8.11, Category::Selected).labelled("seed-bmac"))
        .with_point(ScatterPoint::new(6.2, 9.5, Category::Normal).labelled("case 17"))
}

fn histogram_chart() -> HistogramChart {
    // A deterministic bell-ish sample: sums of uniform pseudo-randoms.
    let mut state = 12345u64;
    let mut next = || {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (state >> 11) as f64 / (1u64 << 53) as f64
    };
    let values: Vec<f64> = (0..2000).map(|_| 1.5 + 0.2 * ((0..6).map(|_| next()).sum::<f64>() - 3.0)).collect();
    HistogramChart::new("Actuation time under uncertainty", "actuation time (s)", "2000 samples", values, 30)
        .with_marker(RefLine::new(1.37, "P5 1.37 s"))
        .with_marker(RefLine::new(1.50, "median 1.50 s"))
        .with_marker(RefLine::new(1.63, "P95 1.63 s"))
}

fn all_examples() -> Vec<(&'static str, Chart)> {
    vec![
        ("line", travel_chart().into()),
        ("line_log", log_chart().into()),
        ("scatter", pareto_chart().into()),
        ("histogram", histogram_chart().into()),
    ]
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], &PNG_SIGNATURE, "PNG signature");
    assert_eq!(&bytes[12..16], b"IHDR");
    let w = u32::from_be_bytes(bytes[16..20].try_into().unwrap());
    let h = u32::from_be_bytes(bytes[20..24].try_into().unwrap());
    (w, h)
}

/// Decoded RGB8 pixels.
fn decode(bytes: &[u8]) -> (u32, u32, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::Cursor::new(bytes));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb);
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Number of dark pixels (text-like) in rows `rows` of an RGB image.
fn dark_pixels(w: u32, rgb: &[u8], rows: std::ops::Range<u32>) -> usize {
    let mut n = 0;
    for y in rows {
        for x in 0..w {
            let i = ((y * w + x) * 3) as usize;
            if rgb[i] < 100 && rgb[i + 1] < 100 && rgb[i + 2] < 100 {
                n += 1;
            }
        }
    }
    n
}

#[test]
fn every_chart_kind_writes_an_svg_and_a_png() {
    let dir = tempfile::tempdir().unwrap();
    for (stem, chart) in all_examples() {
        let files = write_chart(dir.path(), stem, &chart, false).unwrap();
        assert_eq!(files.len(), 2);
        assert_eq!(files[0], dir.path().join(format!("{stem}.svg")));
        assert_eq!(files[1], dir.path().join(format!("{stem}.png")));
        let svg = std::fs::read_to_string(&files[0]).unwrap();
        assert!(svg.starts_with("<svg"), "{stem}: SVG root");
        assert!(svg.contains(chart.title()), "{stem}: title in the SVG");
        let png = std::fs::read(&files[1]).unwrap();
        assert_eq!(png_size(&png), DEFAULT_SIZE, "{stem}: PNG size");
        assert!(png.len() > 5_000, "{stem}: PNG is not trivially empty");
    }
    let svg = std::fs::read_to_string(dir.path().join("line.svg")).unwrap();
    for legend in ["tip travel (reduced model)", "front position", "measured", "gap 3 mm", "actuation 0.62 s"] {
        assert!(svg.contains(legend), "legend entry {legend:?} in the SVG");
    }
    for axis in ["time (s)", "tip travel (mm)"] {
        assert!(svg.contains(axis), "axis label {axis:?} in the SVG");
    }
    let svg = std::fs::read_to_string(dir.path().join("scatter.svg")).unwrap();
    for text in ["designs", "infeasible", "selected", "seed-bmac", "case 17"] {
        assert!(svg.contains(text), "{text:?} in the scatter SVG");
    }
    let svg = std::fs::read_to_string(dir.path().join("histogram.svg")).unwrap();
    for text in ["2000 samples", "P5 1.37 s", "median 1.50 s", "P95 1.63 s", "count"] {
        assert!(svg.contains(text), "{text:?} in the histogram SVG");
    }
}

#[test]
fn examples() {
    // Kept for eyeballing when BMAC_PLOT_EXAMPLES names a folder.
    let Some(dir) = std::env::var_os("BMAC_PLOT_EXAMPLES") else { return };
    let dir = Path::new(&dir);
    std::fs::create_dir_all(dir).unwrap();
    let degenerate: Vec<(&str, Chart)> = vec![
        (
            "single_point",
            LineChart::new("One point", "x (m)", "y (m)").with_series(Series::line("a", vec![(1.0, 2.0)])).into(),
        ),
        (
            "narrow_log",
            LineChart::new("Narrow log axis", "x (m)", "y (m)")
                .with_series(Series::line("a", vec![(2.0, 1.0), (3.0, 1.5)]))
                .log_x()
                .into(),
        ),
        ("equal_histogram", HistogramChart::new("All equal", "x (s)", "values", vec![3.0; 10], 5).into()),
    ];
    for (stem, chart) in all_examples().into_iter().chain(degenerate) {
        write_chart(dir, stem, &chart, true).unwrap();
    }
}

#[test]
fn png_has_the_requested_size() {
    let chart: Chart = travel_chart().into();
    for (w, h) in [(640, 400), (1600, 1000), (300, 700)] {
        let png = render_png(&chart, w, h).unwrap();
        assert_eq!(png_size(&png), (w, h));
        let (dw, dh, rgb) = decode(&png);
        assert_eq!((dw, dh), (w, h));
        assert_eq!(rgb.len(), (w * h * 3) as usize);
    }
    for (w, h) in [(0, 400), (100, 100), (640, 100_000)] {
        assert!(matches!(render_png(&chart, w, h), Err(PlotError::Invalid(_))), "{w}x{h}");
    }
}

/// The title band of a PNG has glyphs when there is a title and none without one.
fn check_title_glyphs() {
    let with_title: Chart = travel_chart().into();
    let mut untitled = travel_chart();
    untitled.title = String::new();
    let untitled: Chart = untitled.into();
    let (w, h) = DEFAULT_SIZE;
    let band = 0..(h / 16);
    let (_, _, rgb) = decode(&render_png(&with_title, w, h).unwrap());
    let text = dark_pixels(w, &rgb, band.clone());
    let (_, _, rgb) = decode(&render_png(&untitled, w, h).unwrap());
    let blank = dark_pixels(w, &rgb, band);
    assert_eq!(blank, 0, "no title, no ink in the title band");
    assert!(text > 500, "title glyphs drawn: {text} dark pixels");
}

#[test]
fn text_is_drawn_with_no_system_fonts() {
    // Run the check in a child process with no environment at all and fontconfig pointed at
    // nothing: the glyphs can only come from the embedded font.
    if std::env::var_os("BMAC_PLOT_CHILD").is_some() {
        check_title_glyphs();
        return;
    }
    let out = std::process::Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "plot::text_is_drawn_with_no_system_fonts", "--test-threads=1", "--nocapture"])
        .env_clear()
        .env("BMAC_PLOT_CHILD", "1")
        .env("FONTCONFIG_FILE", "/dev/null")
        .env("FONTCONFIG_PATH", "/nonexistent")
        .env("HOME", "/nonexistent")
        .env("XDG_DATA_DIRS", "/nonexistent")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "child failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    assert!(stdout.contains("1 passed"), "the child ran the check:\n{stdout}");
}

#[test]
fn no_system_font_backend_is_compiled_in() {
    // plotters' `ttf` feature brings font-kit, which searches the system's fonts.
    let lock = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("Cargo.lock")).unwrap();
    for name in ["font-kit", "yeslogic-fontconfig-sys", "servo-fontconfig", "freetype"] {
        assert!(!lock.contains(&format!("name = \"{name}\"")), "{name} in Cargo.lock");
    }
}

#[test]
fn degenerate_data_errors_or_is_skipped_never_panics() {
    let nan = f64::NAN;
    let inf = f64::INFINITY;
    // Nothing at all.
    let empty: Chart = LineChart::new("empty", "x", "y").into();
    assert!(matches!(render_svg(&empty), Err(PlotError::NoData(_))));
    let empty_series: Chart = LineChart::new("empty", "x", "y").with_series(Series::line("a", vec![])).into();
    assert!(matches!(render_png(&empty_series, 400, 300), Err(PlotError::NoData(_))));
    let all_nan: Chart =
        LineChart::new("nan", "x", "y").with_series(Series::line("a", vec![(nan, 1.0), (1.0, inf)])).into();
    assert!(matches!(render_svg(&all_nan), Err(PlotError::NoData(_))));
    // Only non-positive values on a log axis.
    let log_bad: Chart =
        LineChart::new("log", "x", "y").with_series(Series::line("a", vec![(0.0, 1.0), (-1.0, 2.0)])).log_x().into();
    assert!(matches!(render_svg(&log_bad), Err(PlotError::NoData(_))));

    // These render, skipping what cannot be drawn.
    let renders: Vec<Chart> = vec![
        LineChart::new("single point", "x", "y").with_series(Series::line("a", vec![(1.0, 2.0)])).into(),
        LineChart::new("all equal", "x", "y").with_series(Series::line("a", vec![(1.0, 2.0), (1.0, 2.0)])).into(),
        LineChart::new("zeros", "x", "y").with_series(Series::line("a", vec![(0.0, 0.0), (0.0, 0.0)])).into(),
        LineChart::new("some nan", "x", "y")
            .with_series(Series::line("a", vec![(0.0, 1.0), (nan, 2.0), (2.0, -inf), (3.0, 4.0)]))
            .with_series(Series::line("empty", vec![]))
            .with_vline(RefLine::new(nan, "ignored"))
            .into(),
        LineChart::new("log with zeros", "x", "y")
            .with_series(Series::line("a", vec![(0.0, 1.0), (1.0, 0.0), (2.0, 3.0), (30.0, 4.0)]))
            .with_hline(RefLine::new(-1.0, "skipped on a log axis"))
            .log_x()
            .log_y()
            .into(),
        LineChart::new("narrow log", "x", "y")
            .with_series(Series::line("a", vec![(2.0, 1.0), (3.0, 1.5)]))
            .log_x()
            .into(),
        LineChart::new("tiny", "x (m)", "y (m)")
            .with_series(Series::line("a", vec![(1e-9, 1e-12), (2e-9, 3e-12)]))
            .into(),
        LineChart::new("huge", "x", "y").with_series(Series::line("a", vec![(1e9, -1e12), (2e9, 3e12)])).into(),
        LineChart::new("offset", "x", "y")
            .with_series(Series::line("a", vec![(1.0, 1.0), (1.0 + 1e-9, 1.0 + 1e-9)]))
            .into(),
        ScatterChart::new("one point", "x", "y").with_point(ScatterPoint::new(1.0, 1.0, Category::Selected)).into(),
        HistogramChart::new("all equal", "x", "v", vec![3.0; 10], 5).into(),
        HistogramChart::new("zeros", "x", "v", vec![0.0; 3], 5).into(),
        HistogramChart::new("with nan", "x", "v", vec![1.0, nan, 2.0, inf, 2.5], 3)
            .with_marker(RefLine::new(inf, "ignored"))
            .into(),
    ];
    for chart in &renders {
        render_svg(chart).unwrap_or_else(|e| panic!("{}: {e}", chart.title()));
        render_png(chart, 480, 320).unwrap_or_else(|e| panic!("{}: {e}", chart.title()));
    }

    let no_values: Chart = HistogramChart::new("none", "x", "v", vec![nan], 5).into();
    assert!(matches!(render_svg(&no_values), Err(PlotError::NoData(_))));
    let no_bins: Chart = HistogramChart::new("bins", "x", "v", vec![1.0, 2.0], 0).into();
    assert!(matches!(render_svg(&no_bins), Err(PlotError::Invalid(_))));
    let mut fixed = LineChart::new("fixed", "x", "y").with_series(Series::line("a", vec![(0.0, 1.0), (1.0, 2.0)]));
    fixed.x = Axis { range: Some((2.0, 1.0)), ..Axis::new("x") };
    assert!(matches!(render_svg(&fixed.into()), Err(PlotError::Invalid(_))));
}

#[test]
fn write_chart_refuses_to_overwrite_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    let chart: Chart = travel_chart().into();
    write_chart(dir.path(), "travel", &chart, false).unwrap();
    let err = write_chart(dir.path(), "travel", &chart, false).unwrap_err();
    assert!(matches!(err, PlotError::Write(_)), "{err}");
    assert!(err.to_string().contains("already exists"), "{err}");
    write_chart(dir.path(), "travel", &chart, true).unwrap();
    // Only an existing PNG also blocks both files.
    std::fs::remove_file(dir.path().join("travel.svg")).unwrap();
    assert!(write_chart(dir.path(), "travel", &chart, false).is_err());
    assert!(!dir.path().join("travel.svg").exists(), "nothing written when one target exists");
    for bad in ["", "../x", "a/b", ".hidden"] {
        assert!(matches!(write_chart(dir.path(), bad, &chart, true), Err(PlotError::Invalid(_))), "{bad:?}");
    }
}

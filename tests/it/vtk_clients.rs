//! The VTK files opened by real clients: `tests/clients/check_vtk.py` reads every `.vtu` with
//! meshio and pyvista and the `.pvd` with `pyvista.PVDReader`, checks array names, times,
//! positive cell volumes and the expected tips, and renders a PNG and a GIF off-screen.
//!
//! It needs the Python clients' virtual environment, made by `bash .ci/py-clients.sh`
//! (`target/py-clients`, or the folder named by `BMAC_PY_CLIENTS`). Without it the test prints
//! a skip message and passes.

use crate::vtk_support;

use std::path::{Path, PathBuf};
use std::process::Command;

use bmac::output::vtk::{AnimationWriter, Compression, Frame, VtkOptions};
use vtk_support::{fill_frame, pad, section, station, LENGTH};

fn python() -> Option<PathBuf> {
    let venv = std::env::var_os("BMAC_PY_CLIENTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/py-clients"));
    let py = venv.join("bin/python");
    if py.exists() {
        Some(py)
    } else if std::env::var_os("BMAC_REQUIRE_PY_CLIENTS").is_some() {
        panic!("BMAC_REQUIRE_PY_CLIENTS is set but there are no Python clients at {}", venv.display());
    } else {
        // Straight to the process's stderr, past the test harness's capture, so it shows.
        use std::io::Write as _;
        let _ = writeln!(
            std::io::stderr(),
            "SKIP vtk_clients: no Python clients at {} (run `bash .ci/py-clients.sh` to create them)",
            venv.display()
        );
        None
    }
}

fn check(py: &Path, dir: &Path, expected: Option<&serde_json::Value>, render: bool) {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/check_vtk.py");
    let mut cmd = Command::new(py);
    cmd.arg(&script).arg(dir).env("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow");
    if let Some(e) = expected {
        let path = dir.with_extension("expected.json");
        std::fs::write(&path, serde_json::to_vec_pretty(e).unwrap()).unwrap();
        cmd.arg(path);
    }
    let (png, gif) = (dir.with_extension("png"), dir.with_extension("gif"));
    if render {
        cmd.arg("--png").arg(&png).arg("--gif").arg(&gif);
    }
    let out = cmd.output().expect("run check_vtk.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let stderr = String::from_utf8_lossy(&out.stderr);
    println!("{stdout}");
    assert!(out.status.success(), "check_vtk.py failed on {}:\n{stdout}\n{stderr}", dir.display());
    assert!(stdout.contains("check_vtk: OK"), "{stdout}");
    if render {
        assert!(std::fs::metadata(&png).unwrap().len() > 1000, "PNG written");
        assert!(std::fs::metadata(&gif).unwrap().len() > 1000, "GIF written");
        if let Some(keep) = std::env::var_os("BMAC_VTK_RENDER_DIR") {
            let keep = PathBuf::from(keep);
            std::fs::create_dir_all(&keep).unwrap();
            std::fs::copy(&png, keep.join(png.file_name().unwrap())).unwrap();
            std::fs::copy(&gif, keep.join(gif.file_name().unwrap())).unwrap();
        }
    }
}

/// Wet curvature at which a strip wetted to its tip reaches `z = gap` at the tip.
fn kappa_reaching(gap: f64) -> f64 {
    let z = |k: f64| (1.0 - (k * LENGTH).cos()) / k;
    let (mut lo, mut hi) = (1e-6, std::f64::consts::PI / LENGTH);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if z(mid) < gap {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// A strip curling into an arc: the front runs to the tip while the wet curvature grows; one
/// frame (the "actuation" frame) has the curvature whose tip reaches the gap. Returns the
/// expected-values JSON.
fn write_run(
    dir: &Path,
    n: usize,
    compression: Compression,
    frames: usize,
    stop_after: Option<usize>,
) -> serde_json::Value {
    let gap = pad().near_face;
    let kappa_act = kappa_reaching(gap);
    let opts = VtkOptions { compression, ..VtkOptions::default() };
    let mut w = AnimationWriter::create(dir, section(), Some(pad()), opts).unwrap();
    let mut frame = Frame::default();
    let mut tips = Vec::new();
    let mut times = Vec::new();
    for k in 0..frames {
        if stop_after == Some(k) {
            // An interrupted run: the writer is dropped without finish.
            drop(w);
            return serde_json::json!({ "times": times, "tips": tips, "gap_m": gap, "tolerance_m": 1e-9 });
        }
        let u = k as f64 / (frames - 1) as f64;
        let (t, kappa, front) = if k == frames - 1 {
            (1.79, kappa_act, LENGTH) // the actuation frame, last
        } else {
            (0.25 * k as f64, 0.8 * kappa_act * u, LENGTH * u)
        };
        fill_frame(&mut frame, t, n, kappa, front);
        w.push(&frame).unwrap();
        let tip = station(LENGTH, kappa, front);
        tips.push(serde_json::json!({ "time": t, "x": tip.x, "z": tip.z }));
        times.push(t);
    }
    let summary = w.finish().unwrap();
    assert_eq!(summary.frames.len(), frames);
    let last = station(LENGTH, kappa_act, LENGTH);
    assert!((last.z - gap).abs() < 1e-12, "actuation frame's tip at the gap");
    tips.push(serde_json::json!({ "time": 1.79, "z": gap }));
    serde_json::json!({ "times": times, "tips": tips, "gap_m": gap, "tolerance_m": 1e-9 })
}

#[test]
fn meshio_and_pyvista_open_every_file() {
    let Some(py) = python() else { return };
    let root = tempfile::tempdir().unwrap();

    // Uncompressed, 200 intervals (+ the front station), rendered to PNG and GIF.
    let dir = root.path().join("plain");
    let expected = write_run(&dir, 200, Compression::None, 8, None);
    check(&py, &dir, Some(&expected), true);

    // zlib, with 256 intervals: 4096 cells, so each Float64 cell array is exactly one 32 KiB
    // compression block (the zlib header then has np = 0: "last block full").
    let dir = root.path().join("zlib");
    let expected = write_run(&dir, 256, Compression::Zlib { level: 6 }, 4, None);
    check(&py, &dir, Some(&expected), false);

    // Interrupted after 3 of 8 frames: the folder still opens, with the frames written so far.
    let dir = root.path().join("interrupted");
    let expected = write_run(&dir, 50, Compression::None, 8, Some(3));
    assert_eq!(expected["times"].as_array().unwrap().len(), 3);
    check(&py, &dir, Some(&expected), false);
}

#[test]
fn the_check_script_catches_a_wrong_tip() {
    let Some(py) = python() else { return };
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("run");
    let mut expected = write_run(&dir, 20, Compression::None, 3, None);
    let tips = expected["tips"].as_array_mut().unwrap();
    let z = tips[1]["z"].as_f64().unwrap();
    tips[1]["z"] = serde_json::json!(z + 2e-9);
    let path = root.path().join("wrong.json");
    std::fs::write(&path, serde_json::to_vec(&expected).unwrap()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/check_vtk.py");
    let out = Command::new(&py).arg(script).arg(&dir).arg(&path).output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "a tip 2e-9 m off must fail");
    assert!(stderr.contains("tip z at t = 0.25"), "{stderr}");
}

//! The VTK output budget (issue 20): the estimate of `bmac::output::vtk_size::animation_bytes`
//! against the bytes `bmac run --vtk` really writes, for the reduced, quasi-static and dynamic
//! models, zlib on and off; and the refusal, before solving, of an animation over the limit.

use crate::common::{self, bmac};

use std::path::Path;

use bmac::output::vtk_size::animation_bytes;

/// Total bytes of the files in `dir` and the number of frame files.
fn folder_size(dir: &Path) -> (f64, usize) {
    let mut bytes = 0;
    let mut frames = 0;
    for e in std::fs::read_dir(dir).unwrap() {
        let e = e.unwrap();
        bytes += e.metadata().unwrap().len();
        let name = e.file_name().to_string_lossy().to_string();
        frames += usize::from(name.ends_with(".vtu") && !name.ends_with("_pad.vtu"));
    }
    (bytes as f64, frames)
}

/// Run `design` with `--vtk` (`frames` frames) and compare the folder with the estimate for
/// the frames written, of `stations` stations each. Returns the relative error.
fn relative_error(root: &Path, name: &str, design: &str, frames: usize, zlib: bool) -> f64 {
    let path = root.join(format!("{name}.toml"));
    std::fs::write(&path, design).unwrap();
    let dir = root.join(format!("{name}-{zlib}"));
    let mut cmd = bmac();
    cmd.arg("run").arg(&path).arg("--vtk").arg(&dir).args(["--vtk-frames", &frames.to_string()]);
    if zlib {
        cmd.arg("--vtk-zlib");
    }
    cmd.assert().success();
    let (written, n) = folder_size(&dir);
    assert_eq!(n, frames + 1, "{name}: the frames asked for and the actuation frame");
    // The stations of a frame: the beam nodes (the design's cells) and the wetting front.
    let cells: usize = design
        .lines()
        .find_map(|l| l.trim().strip_prefix("cells = ").map(|v| v.trim().parse().unwrap()))
        .unwrap_or(200);
    let estimate = animation_bytes(cells + 1, n, zlib);
    (estimate - written) / written
}

/// Measured (this machine): reduced +0.4 % / +6.6 %, quasi-static +0.0 % / +4.7 %, dynamic
/// +0.0 % / −0.9 % (uncompressed / zlib; the reduced model's dry first frame has no front
/// station). Before the fix the budget counted 120 bytes a node a frame, 33×
/// under the uncompressed size. The tolerance is 20 %; the uncompressed size is checked
/// to 1 % (it differs only in the digits of each frame's time and tip).
#[test]
fn vtk_budget_estimate_matches_the_bytes_written() {
    let root = tempfile::tempdir().unwrap();
    let seed = std::fs::read_to_string(common::design_path("seed-bmac.toml")).unwrap();
    let quasi_static = common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 40")
        .replace("t_end_s = 300.0", "t_end_s = 5.0");
    let dynamic = common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 30\nbeam_mode = \"dynamic\"")
        .replace("t_end_s = 300.0", "t_end_s = 5.0");
    for (name, design, frames) in
        [("reduced", &seed, 30), ("quasi-static", &quasi_static, 20), ("dynamic", &dynamic, 20)]
    {
        for zlib in [false, true] {
            let err = relative_error(root.path(), name, design, frames, zlib);
            let tol = if zlib { 0.20 } else { 0.01 };
            assert!(err.abs() < tol, "{name}, zlib {zlib}: estimate off by {:+.1} %", 100.0 * err);
        }
    }
}

#[test]
fn an_animation_over_the_budget_is_refused_before_solving() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("big");
    let seed = common::design_path("seed-bmac.toml");
    let out = bmac().arg("run").arg(&seed).arg("--vtk").arg(&dir).args(["--vtk-frames", "5000"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    // 5001 frames of about 806 kB: 4.0 GB, against the 1 GiB limit.
    for want in ["4052 MB", "1074 MB", "--vtk-frames", "--vtk-zlib"] {
        assert!(err.contains(want), "{want} in {err}");
    }
    assert!(out.stdout.is_empty(), "nothing solved or printed");
    assert!(!dir.join("strip.pvd").exists(), "nothing written");
}

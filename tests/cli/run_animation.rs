//! `bmac run --vtk DIR` end to end (issue 9): real runs of the seed design with the reduced
//! model, the full quasi-static model and the full dynamic model, read back with vtkio and,
//! when the Python clients' virtual environment exists (`bash .ci/py-clients.sh`), with meshio
//! and pyvista through `tests/clients/check_vtk.py` (`BMAC_REQUIRE_PY_CLIENTS=1`, as `.ci/run`
//! sets it, turns a missing environment into a failure instead of a skip).
//!
//! Checked on every frame: array names, hexahedra with positive corner Jacobians, the time in
//! the file equal to the `.pvd`'s, and the tip (`TipPosition`) equal to the `--series` row of
//! the same time (every frame has a series row: `--vtk-frames N+1` with `--series-samples N`,
//! and the actuation row; `TipPosition` is the mid-plane's tip, the series' `midplane_travel_mm`);
//! the actuation frame's highest point, the tip's facing corner, on the pad's near face to 1e-9
//! m, and the pad's near face at the gap above the flat strip's facing surface (issue 20: it
//! stood at the gap above the mid-plane, so at actuation the tape face was 0.139 mm inside the
//! pad); the `.pvd` in time order; `--force` and the checks before solving; a run stopped midway leaves a `.pvd` that
//! opens.

use crate::common::{self, bmac};

use std::path::{Path, PathBuf};
use std::process::Command;

use bmac::output::vtk::{CELL_ARRAYS, POINT_ARRAY};
use vtkio::model::{Attribute, CellType, DataArray, DataSet, Vtk};

/// `(timestep, part, file)` of each DataSet of a `.pvd`.
fn pvd_rows(xml: &str) -> Vec<(f64, u32, String)> {
    let attr = |line: &str, name: &str| -> String {
        let key = format!("{name}=\"");
        let start = line.find(&key).unwrap_or_else(|| panic!("{name} in {line}")) + key.len();
        line[start..start + line[start..].find('"').unwrap()].to_string()
    };
    xml.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet "))
        .map(|l| (attr(l, "timestep").parse().unwrap(), attr(l, "part").parse().unwrap(), attr(l, "file")))
        .collect()
}

/// Values of a field-data array (written as ASCII text).
fn field_values(text: &str, name: &str) -> Vec<f64> {
    let start = text.find(&format!("Name=\"{name}\"")).unwrap_or_else(|| panic!("{name} in the file"));
    let open = start + text[start..].find('>').unwrap() + 1;
    let close = open + text[open..].find('<').unwrap();
    text[open..close].split_whitespace().map(|v| v.parse().unwrap()).collect()
}

/// Smallest corner Jacobian determinant of each hexahedron (VTK node order).
fn min_corner_jacobians(points: &[f64], connectivity: &[u64]) -> Vec<f64> {
    const NEIGHBOURS: [[usize; 3]; 8] =
        [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]];
    let p = |i: u64| [points[3 * i as usize], points[3 * i as usize + 1], points[3 * i as usize + 2]];
    connectivity
        .chunks(8)
        .map(|c| {
            NEIGHBOURS
                .iter()
                .enumerate()
                .map(|(corner, nb)| {
                    let o = p(c[corner]);
                    let e: Vec<[f64; 3]> = nb
                        .iter()
                        .map(|&k| {
                            let q = p(c[k]);
                            [q[0] - o[0], q[1] - o[1], q[2] - o[2]]
                        })
                        .collect();
                    let (a, b, d) = (e[0], e[1], e[2]);
                    let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                    cross[0] * d[0] + cross[1] * d[1] + cross[2] * d[2]
                })
                .fold(f64::INFINITY, f64::min)
        })
        .collect()
}

/// One `.vtu` read back with vtkio.
struct Vtu {
    points: Vec<f64>,
    cells: usize,
    cell_arrays: Vec<(String, Vec<f64>)>,
    point_arrays: Vec<String>,
    min_jacobian: f64,
    text: String,
}

impl Vtu {
    fn read(path: &Path) -> Vtu {
        let bytes = std::fs::read(path).unwrap();
        let vtk = Vtk::parse_xml(&bytes[..]).unwrap_or_else(|e| panic!("vtkio reads {}: {e}", path.display()));
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an UnstructuredGrid") };
        assert_eq!(pieces.len(), 1);
        let piece = pieces.into_iter().next().unwrap().into_loaded_piece_data(None).unwrap();
        assert!(piece.cells.types.iter().all(|t| *t == CellType::Hexahedron), "{}: hexahedra", path.display());
        let cells = piece.cells.types.len();
        let (connectivity, _) = piece.cells.cell_verts.into_xml();
        let points = piece.points.cast_into::<f64>().unwrap();
        let min_jacobian = min_corner_jacobians(&points, &connectivity).into_iter().fold(f64::INFINITY, f64::min);
        let arrays = |attrs: Vec<Attribute>| -> Vec<(String, Vec<f64>)> {
            attrs
                .into_iter()
                .map(|a| match a {
                    Attribute::DataArray(DataArray { name, data, .. }) => (name, data.cast_into::<f64>().unwrap()),
                    Attribute::Field { name, .. } => panic!("unexpected field {name}"),
                })
                .collect()
        };
        let cell_arrays = arrays(piece.data.cell);
        let point_arrays = arrays(piece.data.point).into_iter().map(|a| a.0).collect();
        Vtu {
            points,
            cells,
            cell_arrays,
            point_arrays,
            min_jacobian,
            text: String::from_utf8_lossy(&bytes).into_owned(),
        }
    }

    fn cell(&self, name: &str) -> &[f64] {
        &self.cell_arrays.iter().find(|a| a.0 == name).unwrap_or_else(|| panic!("cell array {name}")).1
    }
}

/// `(time, tip travel m)` of a series CSV (time in s, travel in mm).
fn series_rows(path: &Path) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap_or_else(|| panic!("{name} column"));
    let (t, tip) = (col("time_s"), col("midplane_travel_mm"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[t].parse::<f64>().unwrap(), f[tip].parse::<f64>().unwrap() * 1e-3)
        })
        .collect()
}

/// The Python clients, if their virtual environment exists.
fn python() -> Option<PathBuf> {
    let venv = std::env::var_os("BMAC_PY_CLIENTS")
        .map(PathBuf::from)
        .unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("target/py-clients"));
    let py = venv.join("bin/python");
    if py.exists() {
        return Some(py);
    }
    if std::env::var_os("BMAC_REQUIRE_PY_CLIENTS").is_some() {
        panic!("BMAC_REQUIRE_PY_CLIENTS is set but there are no Python clients at {}", venv.display());
    }
    use std::io::Write as _;
    let _ = writeln!(
        std::io::stderr(),
        "SKIP the meshio/pyvista part of run_animation: no Python clients at {} (run `bash .ci/py-clients.sh`)",
        venv.display()
    );
    None
}

/// Run `tests/clients/check_vtk.py DIR EXPECTED.json`, asserting it passes.
fn check_with_clients(dir: &Path, expected: &serde_json::Value) {
    let Some(py) = python() else { return };
    let path = dir.with_extension("expected.json");
    std::fs::write(&path, serde_json::to_vec_pretty(expected).unwrap()).unwrap();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/clients/check_vtk.py");
    let out = Command::new(py)
        .arg(script)
        .arg(dir)
        .arg(&path)
        .env("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
        .output()
        .expect("run check_vtk.py");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success() && stdout.contains("check_vtk: OK"),
        "check_vtk.py failed on {}:\n{stdout}\n{}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    println!("{stdout}");
}

/// Write `design` text into `root`, run it with `--vtk` (`frames` frames over `t_end`) and a
/// series of `frames − 1` samples, and check everything. Returns the number of frames.
fn run_and_check(root: &Path, name: &str, design: &str, frames: usize) -> usize {
    let design_path = root.join(format!("{name}.toml"));
    std::fs::write(&design_path, design).unwrap();
    let (dir, series) = (root.join(name), root.join(format!("{name}.csv")));
    let out = bmac()
        .arg("run")
        .arg(&design_path)
        .arg("--vtk")
        .arg(&dir)
        .args(["--vtk-frames", &frames.to_string(), "--series-samples", &(frames - 1).to_string()])
        .arg("--series")
        .arg(&series)
        .args(["--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{name}: {}", String::from_utf8_lossy(&out.stderr));
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let gap = report["gap_mm"].as_f64().unwrap() * 1e-3;
    // The pad's near face: the gap above the flat strip's facing surface, half the laminate
    // above the mid-plane (the frames' reference line).
    let pad_face = gap + 0.5 * report["laminate_thickness_mm"].as_f64().unwrap() * 1e-3;
    let actuation = report["actuation_time_s"].as_f64().expect("the seed valve closes");
    let rows = series_rows(&series);

    // The collection: strip frames in strictly increasing time, the pad at every time.
    let rows_pvd = pvd_rows(&std::fs::read_to_string(dir.join("strip.pvd")).unwrap());
    let strip: Vec<(f64, String)> = rows_pvd.iter().filter(|r| r.1 == 0).map(|r| (r.0, r.2.clone())).collect();
    let pads: Vec<f64> = rows_pvd.iter().filter(|r| r.1 == 1).map(|r| r.0).collect();
    assert!(strip.windows(2).all(|w| w[0].0 < w[1].0), "{name}: .pvd in time order");
    assert_eq!(pads, strip.iter().map(|s| s.0).collect::<Vec<_>>(), "{name}: pad at every time");
    assert!(rows_pvd.iter().filter(|r| r.1 == 1).all(|r| r.2 == "strip_pad.vtu"));
    let vtu_files =
        std::fs::read_dir(&dir).unwrap().filter(|e| e.as_ref().unwrap().path().extension().unwrap() == "vtu");
    assert_eq!(vtu_files.count(), strip.len() + 1, "{name}: the folder holds the listed frames and the pad");

    // Every frame has its series row, the actuation frame too (the frames end where the run's
    // series ends); the other rows are those packed around the actuation (issue 20).
    let has_frame = |t: f64| strip.iter().any(|s| (s.0 - t).abs() <= 1e-9 * t.max(1.0));
    let on_frames = rows.iter().filter(|r| has_frame(r.0)).count();
    assert_eq!(strip.len(), on_frames, "{name}: {} frames for {on_frames} series rows on them", strip.len());
    assert!(rows.len() > on_frames, "{name}: rows packed around the actuation");
    // (serde_json's default float parsing may be off by an ulp.)
    let is_act = |t: f64| (t - actuation).abs() <= 1e-14 * actuation;
    let n_act = strip.iter().filter(|s| is_act(s.0)).count();
    assert_eq!(n_act, 1, "{name}: one frame at the actuation time {actuation}");

    let mut expected_tips = Vec::new();
    let mut act_tip = f64::NAN;
    for (t, file) in &strip {
        let vtu = Vtu::read(&dir.join(file));
        let names: Vec<&str> = vtu.cell_arrays.iter().map(|a| a.0.as_str()).collect();
        assert_eq!(names, CELL_ARRAYS, "{name} {file}");
        assert_eq!(vtu.point_arrays, vec![POINT_ARRAY.to_string()]);
        assert!(vtu.min_jacobian > 0.0, "{name} {file}: min corner Jacobian {}", vtu.min_jacobian);
        assert_eq!(vtu.cells % 16, 0, "2 + 2 cells through, 4 across");
        assert_eq!(field_values(&vtu.text, "TimeValue"), vec![*t], "{name} {file}: TimeValue equals the .pvd");
        let sat = vtu.cell("saturation");
        let layer = vtu.cell("layer");
        for (a, l) in sat.iter().zip(layer) {
            // Paper cells carry the saturation; tape cells NaN (issue 20).
            let ok = if *l == 0.0 { (0.0..=1.0).contains(a) } else { a.is_nan() };
            assert!(ok, "{name} {file}: saturation {a} on a cell of layer {l}");
        }
        assert!(layer.contains(&0.0) && layer.contains(&1.0), "paper and tape cells");
        assert!(vtu.points.iter().all(|v| v.is_finite()));
        let tip = field_values(&vtu.text, "TipPosition");
        assert_eq!(tip.len(), 3);
        assert_eq!(tip[1], 0.0);
        if is_act(*t) {
            // At actuation the strip touches the pad: its highest point (the tip's facing
            // corner) is on the pad's near face.
            act_tip = vtu.points.chunks(3).map(|p| p[2]).fold(f64::NEG_INFINITY, f64::max);
        }
        // The series CSV has ten significant digits (of mm); the frame's tip is exact.
        let row = rows.iter().find(|r| (r.0 - t).abs() <= 1e-9 * t.max(1.0)).unwrap_or_else(|| panic!("row at {t}"));
        assert!((tip[2] - row.1).abs() < 1e-12, "{name} t = {t}: frame tip z {} vs series {}", tip[2], row.1);
        expected_tips.push(serde_json::json!({ "time": t, "z": row.1 }));
    }
    assert!((act_tip - pad_face).abs() < 1e-9, "{name}: actuation frame's highest z {act_tip} vs the pad {pad_face}");

    // The pad: its near face at the gap above the flat strip's facing surface.
    let pad = Vtu::read(&dir.join("strip_pad.vtu"));
    assert_eq!(pad.cell("layer"), &[2.0]);
    let z_min = pad.points.chunks(3).map(|p| p[2]).fold(f64::INFINITY, f64::min);
    assert!((z_min - pad_face).abs() < 1e-15, "{name}: pad's near face {z_min} vs {pad_face}");

    let times: Vec<f64> = strip.iter().map(|s| s.0).collect();
    check_with_clients(
        &dir,
        &serde_json::json!({ "times": times, "tips": expected_tips, "gap_m": pad_face, "tolerance_m": 1e-9 }),
    );
    strip.len()
}

#[test]
fn reduced_model_animation_of_the_seed_valve() {
    let root = tempfile::tempdir().unwrap();
    let seed = std::fs::read_to_string(common::design_path("seed-bmac.toml")).unwrap();
    let n = run_and_check(root.path(), "seed", &seed, 101);
    assert_eq!(n, 102, "101 frames over [0, t_end] and the actuation frame");
}

#[test]
fn full_quasi_static_model_animation() {
    let root = tempfile::tempdir().unwrap();
    let text = common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 60");
    // The full model's flow ends at full wetting (about 48 s of t_end = 300 s); the full strip
    // then holds its shape, so every frame up to t_end is there.
    let n = run_and_check(root.path(), "full", &text, 101);
    assert_eq!(n, 102, "101 frames over [0, t_end] and the actuation frame");
}

#[test]
fn full_dynamic_model_animation() {
    let root = tempfile::tempdir().unwrap();
    let text = common::seed_with("fidelity = \"auto\"", "fidelity = \"full\"\ncells = 30\nbeam_mode = \"dynamic\"")
        .replace("t_end_s = 300.0", "t_end_s = 60.0");
    let n = run_and_check(root.path(), "dynamic", &text, 61);
    assert!(n >= 40, "{n} frames");
}

#[test]
fn zlib_frames_read_back() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("z");
    let seed = common::design_path("seed-bmac.toml");
    bmac().arg("run").arg(&seed).arg("--vtk").arg(&dir).args(["--vtk-frames", "3", "--vtk-zlib"]).assert().success();
    let plain = root.path().join("p");
    bmac().arg("run").arg(&seed).arg("--vtk").arg(&plain).args(["--vtk-frames", "3"]).assert().success();
    for k in 0..4 {
        let file = format!("strip_{k:06}.vtu");
        let (z, p) = (Vtu::read(&dir.join(&file)), Vtu::read(&plain.join(&file)));
        assert!(z.text.contains("compressor=\"vtkZLibDataCompressor\""));
        assert!(z.text.len() < p.text.len() / 2, "{} vs {}", z.text.len(), p.text.len());
        assert_eq!(z.points, p.points);
        // Bit for bit, the tape's NaNs included.
        let bits = |v: &Vtu| -> Vec<(String, Vec<u64>)> {
            v.cell_arrays.iter().map(|(n, a)| (n.clone(), a.iter().map(|x| x.to_bits()).collect())).collect()
        };
        assert!(bits(&z) == bits(&p), "{file}: cell arrays differ between zlib and plain");
    }
}

#[test]
fn vtk_every_spaces_frames_and_adds_the_actuation_time() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("v");
    let out = bmac()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .arg("--vtk")
        .arg(&dir)
        .args(["--vtk-every", "0.5", "--vtk-until", "4", "--format", "json"])
        .output()
        .unwrap();
    assert!(out.status.success());
    let report: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    let act = report["actuation_time_s"].as_f64().unwrap();
    let times: Vec<f64> = pvd_rows(&std::fs::read_to_string(dir.join("strip.pvd")).unwrap())
        .into_iter()
        .filter(|r| r.1 == 0)
        .map(|r| r.0)
        .collect();
    let mut want: Vec<f64> = (0..=8).map(|k| k as f64 * 0.5).collect();
    want.push(act);
    want.sort_by(f64::total_cmp);
    assert_eq!(times.len(), want.len());
    for (t, w) in times.iter().zip(&want) {
        assert!((t - w).abs() <= 1e-14 * w, "{times:?} vs {want:?}");
    }
}

#[test]
fn existing_animation_is_kept_without_force_and_replaced_with_it() {
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("a");
    let seed = common::design_path("seed-bmac.toml");
    let run = |frames: &str, force: bool| {
        let mut cmd = bmac();
        cmd.arg("run").arg(&seed).arg("--vtk").arg(&dir).args(["--vtk-frames", frames]);
        if force {
            cmd.arg("--force");
        }
        cmd.output().unwrap()
    };
    assert!(run("10", false).status.success());
    let pvd = std::fs::read_to_string(dir.join("strip.pvd")).unwrap();
    assert_eq!(pvd_rows(&pvd).len(), 2 * 11);

    // Refused before solving: exit 2, no report, nothing changed.
    let out = run("5", false);
    assert_eq!(out.status.code(), Some(2));
    assert!(out.stdout.is_empty());
    assert!(String::from_utf8_lossy(&out.stderr).contains("--force"));
    assert_eq!(std::fs::read_to_string(dir.join("strip.pvd")).unwrap(), pvd);

    // With --force: replaced, and the old run's extra frames removed.
    assert!(run("5", true).status.success());
    let rows = pvd_rows(&std::fs::read_to_string(dir.join("strip.pvd")).unwrap());
    assert_eq!(rows.len(), 2 * 6);
    let mut files: Vec<String> =
        std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    files.sort();
    let mut want: Vec<String> = (0..6).map(|k| format!("strip_{k:06}.vtu")).collect();
    want.push("strip.pvd".into());
    want.push("strip_pad.vtu".into());
    want.sort();
    assert_eq!(files, want);
}

#[test]
fn unwritable_folder_and_bad_flags_are_refused_before_solving() {
    let root = tempfile::tempdir().unwrap();
    let seed = common::design_path("seed-bmac.toml");
    let file = root.path().join("plain-file");
    std::fs::write(&file, "x").unwrap();
    for dir in [file.clone(), file.join("sub")] {
        let out = bmac().arg("run").arg(&seed).arg("--vtk").arg(&dir).output().unwrap();
        assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
        assert!(out.stdout.is_empty(), "nothing solved or printed");
    }
    let dir = root.path().join("never");
    for args in [
        vec!["--vtk-frames", "1"],
        vec!["--vtk-every", "0"],
        vec!["--vtk-every", "1e-9"],
        vec!["--vtk-until", "301"],
        vec!["--vtk-frames", "5", "--vtk-every", "1"],
    ] {
        let out = bmac().arg("run").arg(&seed).arg("--vtk").arg(&dir).args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", String::from_utf8_lossy(&out.stderr));
        assert!(!dir.exists(), "{args:?} wrote nothing");
    }
    for flag in [vec!["--vtk-zlib"], vec!["--vtk-frames", "5"], vec!["--vtk-every", "1"]] {
        let out = bmac().arg("run").arg(&seed).args(&flag).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{flag:?} needs --vtk");
    }
}

#[test]
fn a_run_stopped_midway_leaves_an_animation_that_opens() {
    // The sixth frame cannot be written (a folder has its name): the run stops there with an
    // error, and the collection lists the five frames written before, all present.
    let root = tempfile::tempdir().unwrap();
    let dir = root.path().join("cut");
    std::fs::create_dir_all(dir.join("strip_000005.vtu")).unwrap();
    let out = bmac()
        .arg("run")
        .arg(common::design_path("seed-bmac.toml"))
        .arg("--vtk")
        .arg(&dir)
        .args(["--vtk-frames", "20", "--force"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("strip_000005.vtu"));
    std::fs::remove_dir(dir.join("strip_000005.vtu")).unwrap();
    let rows = pvd_rows(&std::fs::read_to_string(dir.join("strip.pvd")).unwrap());
    let strip: Vec<&(f64, u32, String)> = rows.iter().filter(|r| r.1 == 0).collect();
    assert_eq!(strip.len(), 5);
    assert!(strip.windows(2).all(|w| w[0].0 < w[1].0));
    for (_, _, file) in &rows {
        let vtu = Vtu::read(&dir.join(file));
        assert!(vtu.min_jacobian > 0.0);
    }
    let times: Vec<f64> = strip.iter().map(|r| r.0).collect();
    check_with_clients(&dir, &serde_json::json!({ "times": times }));
}

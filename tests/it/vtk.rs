//! VTK animation folders through the public API: the `.pvd` collection (order, validity after
//! every frame), file naming, refusal to overwrite, and bad input. The vtkio round trip and
//! the cell-volume check are the module's own tests (`src/output/vtk.rs`), which keep every
//! vtkio type inside the module; `tests/it/vtk_clients.rs` opens the files with meshio and pyvista.

use crate::vtk_support;

use bmac::output::vtk::{
    pvd_xml, write_animation, AnimationWriter, Compression, Frame, VtkError, VtkOptions, FIELD_ARRAYS,
};
use vtk_support::{animation, frame, pad, section, LENGTH};

/// `(timestep, part, file)` of each DataSet line of a `.pvd`, checking the document's frame.
fn pvd_rows(xml: &str) -> Vec<(f64, u32, String)> {
    assert!(xml.starts_with("<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\""), "{xml}");
    assert!(xml.ends_with("  </Collection>\n</VTKFile>\n"), "{xml}");
    assert_eq!(xml.matches("<Collection>").count(), 1);
    let attr = |line: &str, name: &str| -> String {
        let key = format!("{name}=\"");
        let start = line.find(&key).unwrap_or_else(|| panic!("{name} in {line}")) + key.len();
        line[start..start + line[start..].find('"').unwrap()].to_string()
    };
    xml.lines()
        .filter(|l| l.trim_start().starts_with("<DataSet "))
        .map(|l| {
            assert!(l.trim_end().ends_with("/>"), "{l}");
            (attr(l, "timestep").parse().unwrap(), attr(l, "part").parse().unwrap(), attr(l, "file"))
        })
        .collect()
}

#[test]
fn pvd_lists_frames_in_time_order_and_is_valid_after_every_frame() {
    let dir = tempfile::tempdir().unwrap();
    let mut w = AnimationWriter::create(dir.path(), section(), Some(pad()), VtkOptions::default()).unwrap();
    assert!(dir.path().join("strip_pad.vtu").exists(), "pad written at creation");
    assert!(!w.pvd_path().exists(), "no collection before the first frame");
    // Pushed out of order: the collection is sorted by time, file names follow push order.
    let times = [0.5, 0.0, 2.0, 1.0];
    for (k, &t) in times.iter().enumerate() {
        let path = w.push(&frame(t, 40, 30.0 * t, LENGTH * t / 2.0)).unwrap();
        assert_eq!(path, dir.path().join(format!("strip_{k:06}.vtu")));
        // An interrupted run stops here: the collection must already be complete and valid.
        let rows = pvd_rows(&std::fs::read_to_string(w.pvd_path()).unwrap());
        assert_eq!(rows.len(), 2 * (k + 1), "strip and pad at every time");
        let mut want: Vec<f64> = times[..=k].to_vec();
        want.sort_by(f64::total_cmp);
        let strip: Vec<f64> = rows.iter().filter(|r| r.1 == 0).map(|r| r.0).collect();
        let pads: Vec<f64> = rows.iter().filter(|r| r.1 == 1).map(|r| r.0).collect();
        assert_eq!(strip, want);
        assert_eq!(pads, want);
        assert!(rows.iter().filter(|r| r.1 == 1).all(|r| r.2 == "strip_pad.vtu"));
        for (_, _, file) in &rows {
            assert!(dir.path().join(file).exists(), "{file} listed and present");
        }
    }
    assert_eq!(w.frames(), 4);
    let summary = w.finish().unwrap();
    assert_eq!(summary.pvd, dir.path().join("strip.pvd"));
    assert_eq!(summary.pad, Some(dir.path().join("strip_pad.vtu")));
    let t: Vec<f64> = summary.frames.iter().map(|f| f.0).collect();
    assert_eq!(t, vec![0.0, 0.5, 1.0, 2.0]);
    assert_eq!(summary.frames[0].1, dir.path().join("strip_000001.vtu"));
    // Each frame carries its own time.
    for (t, path) in &summary.frames {
        let text = String::from_utf8_lossy(&std::fs::read(path).unwrap()).into_owned();
        let needle = format!("Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{t}<", FIELD_ARRAYS[0]);
        assert!(text.contains(&needle), "{needle} in {}", path.display());
    }
}

#[test]
fn times_in_the_collection_read_back_exactly() {
    let entries: Vec<(f64, String)> =
        [1.0 / 3.0, 1e-7, 1.79, 0.0, 12345.678901234567].iter().map(|&t| (t, format!("f{t}.vtu"))).collect();
    let rows = pvd_rows(&pvd_xml(&entries, None));
    let mut want: Vec<f64> = entries.iter().map(|e| e.0).collect();
    want.sort_by(f64::total_cmp);
    assert_eq!(rows.iter().map(|r| r.0).collect::<Vec<_>>(), want);
    assert!(rows.iter().all(|r| r.1 == 0));
}

#[test]
fn nothing_is_overwritten_unless_asked() {
    let dir = tempfile::tempdir().unwrap();
    write_animation(dir.path(), section(), Some(pad()), animation(3, 20, 40.0), VtkOptions::default()).unwrap();
    let err = AnimationWriter::create(dir.path(), section(), Some(pad()), VtkOptions::default()).unwrap_err();
    assert!(matches!(err, VtkError::Write(_)), "{err}");
    assert!(err.to_string().contains("already exists"), "{err}");
    // Another stem in the same folder is fine.
    let other = VtkOptions { stem: "valve-b".into(), ..VtkOptions::default() };
    let s = write_animation(dir.path(), section(), None, animation(2, 20, 40.0), other).unwrap();
    assert_eq!(s.pvd, dir.path().join("valve-b.pvd"));
    assert_eq!(s.pad, None);
    // Overwriting when asked.
    let again = VtkOptions { overwrite: true, compression: Compression::Zlib { level: 1 }, ..VtkOptions::default() };
    let s = write_animation(dir.path(), section(), Some(pad()), animation(3, 20, 40.0), again).unwrap();
    assert_eq!(s.frames.len(), 3);
    assert!(String::from_utf8_lossy(&std::fs::read(&s.frames[1].1).unwrap()).contains("vtkZLibDataCompressor"));
}

#[test]
fn bad_input_is_refused_without_writing() {
    let dir = tempfile::tempdir().unwrap();
    for stem in ["", ".x", "a/b", "a b", "x\"y"] {
        let o = VtkOptions { stem: stem.into(), ..VtkOptions::default() };
        assert!(
            matches!(AnimationWriter::create(dir.path(), section(), None, o), Err(VtkError::Invalid(_))),
            "{stem:?}"
        );
    }
    for level in [0, 10] {
        let o = VtkOptions { compression: Compression::Zlib { level }, ..VtkOptions::default() };
        assert!(matches!(AnimationWriter::create(dir.path(), section(), None, o), Err(VtkError::Invalid(_))));
    }
    let mut w = AnimationWriter::create(dir.path(), section(), None, VtkOptions::default()).unwrap();
    let mut f = frame(0.0, 10, 0.0, 0.0);
    f.intervals.pop();
    assert!(matches!(w.push(&f), Err(VtkError::Invalid(_))));
    assert!(!dir.path().join("strip_000000.vtu").exists());
    assert!(!w.pvd_path().exists());
    w.push(&frame(0.0, 10, 0.0, 0.0)).unwrap();
    let dup = w.push(&frame(0.0, 10, 5.0, 0.01)).unwrap_err();
    assert!(dup.to_string().contains("already written"), "{dup}");
    assert_eq!(w.frames(), 1);
    let empty = AnimationWriter::create(&dir.path().join("sub/dir"), section(), None, VtkOptions::default()).unwrap();
    assert!(dir.path().join("sub/dir").is_dir(), "folders are created");
    assert!(matches!(empty.finish(), Err(VtkError::NoFrames)));
    assert!(Frame::default().stations.is_empty());
}

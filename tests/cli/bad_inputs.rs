//! The battery of malformed design files in `tests/bad_inputs/` (`expected.csv` gives each
//! file's line, key and message fragment): every one exits 2 before any solving, names the file,
//! line and key on stderr, prints nothing on stdout, and writes no output. Two are made here
//! rather than committed: a 10 MB file (200 000 comment lines, then an unknown key) and one with
//! a byte that is not UTF-8.

use std::path::{Path, PathBuf};

fn generated(dir: &Path) -> Vec<PathBuf> {
    let seed = std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("designs/seed-bmac.toml")).unwrap();
    let padding = "# ................................................. padding to ten megabytes\n".repeat(200_000);
    let huge = dir.join("huge_file.toml");
    let text = padding + &seed.replace("length_mm = 20.0", "lenght_mm = 20.0");
    std::fs::write(&huge, text).unwrap();
    let not_utf8 = dir.join("not_utf8.toml");
    std::fs::write(&not_utf8, b"schema_version = 1\nname = \"valve \xff\"\n").unwrap();
    vec![huge, not_utf8]
}

#[test]
fn every_bad_input_exits_2_with_its_line_and_key_and_writes_nothing() {
    let folder = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_inputs");
    let dir = tempfile::tempdir().unwrap();
    let extra = generated(dir.path());
    assert!(std::fs::metadata(&extra[0]).unwrap().len() > 10_000_000);
    let mut reader = csv::Reader::from_path(folder.join("expected.csv")).unwrap();
    let mut checked = 0;
    for row in reader.records() {
        let row = row.unwrap();
        let (file, line, key, fragment) = (&row[0], &row[1], &row[2], &row[3]);
        let path = extra.iter().find(|p| p.ends_with(file)).cloned().unwrap_or_else(|| folder.join(file));
        let series = dir.path().join(format!("{file}.csv"));
        let out = assert_cmd::Command::cargo_bin("bmac")
            .unwrap()
            .arg("run")
            .arg(&path)
            .arg("--series")
            .arg(&series)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{file}: {stderr}");
        assert!(out.stdout.is_empty(), "{file}: stdout {}", String::from_utf8_lossy(&out.stdout));
        assert!(stderr.contains(&format!("{file}:{line}:")), "{file}: no line {line} in {stderr}");
        assert!(key.is_empty() || stderr.contains(&format!("`{key}`")), "{file}: no key {key} in {stderr}");
        assert!(stderr.contains(fragment), "{file}: no `{fragment}` in {stderr}");
        assert!(!stderr.contains("panicked"), "{file}: {stderr}");
        assert!(!series.exists(), "{file}: wrote {}", series.display());
        checked += 1;
    }
    assert_eq!(checked, 23);
}

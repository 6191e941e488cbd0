//! A reader that goes away early (`bmac sweep rank r.csv --format csv --top 0 | head -1`):
//! the command stops writing quietly and exits 0, with no panic on stderr (issue 20; before,
//! it exited 101 with a backtrace).

use std::io::{BufRead, BufReader};
use std::process::{Command, Stdio};

const BASE: &str = r#"schema_version = 1
name = "pipe-test"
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
"#;

/// 100 × 30 = 3000 reduced cases: the ranked CSV is about a megabyte, far more than a pipe
/// holds (64 KiB on Linux), so the writer meets the closed pipe.
const SWEEP: &str = r#"schema_version = 1
base = "base.toml"
sampler = "grid"
[[vary]]
key = "feed.channel[0].length_mm"
linspace = [0.0, 30.0, 100]
[[vary]]
key = "strip.length_mm"
linspace = [10.0, 20.0, 30]
[[objective]]
metric = "uptake_ul"
sense = "min"
"#;

#[test]
fn a_closed_pipe_ends_the_command_with_exit_0_and_no_panic() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    std::fs::write(d.join("base.toml"), BASE).unwrap();
    std::fs::write(d.join("sweep.toml"), SWEEP).unwrap();
    let bin = env!("CARGO_BIN_EXE_bmac");
    let ran = Command::new(bin).current_dir(d).args(["sweep", "run", "sweep.toml", "--out", "r.csv"]).output().unwrap();
    assert!(ran.status.success(), "{}", String::from_utf8_lossy(&ran.stderr));
    let mut child = Command::new(bin)
        .current_dir(d)
        .args(["sweep", "rank", "r.csv", "--format", "csv", "--top", "0"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut reader = BufReader::new(child.stdout.take().unwrap());
    let mut first = String::new();
    reader.read_line(&mut first).unwrap();
    assert!(first.starts_with("position,score,case_id") && first.trim_end().ends_with(",tied_with_best"), "{first}");
    drop(reader);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "stderr: {stderr}");
    assert!(!stderr.contains("panicked") && !stderr.contains("Broken pipe"), "stderr: {stderr}");
}

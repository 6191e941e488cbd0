//! The fuzz harness over the design parser, the validator and the sweep parser: mutations of
//! the shipped designs, templates and sweep files (proptest chooses the seeds), and every file
//! of the committed corpus `tests/fuzz_corpus/` (inputs kept by `examples/fuzz.rs`, crashes
//! among them, which stay here as regression tests). No input may panic or give an error that
//! is not located in its file.

use crate::fuzz_support;

use fuzz_support::{check_design, check_sweep, mutate, Rng};
use proptest::prelude::*;

const DESIGNS: [&str; 4] = [
    include_str!("../../designs/seed-bmac.toml"),
    include_str!("../../designs/assay-valve-b-substrate.toml"),
    include_str!("../../templates/basic.toml"),
    include_str!("../../templates/delay-channel.toml"),
];

proptest! {
    #![proptest_config(ProptestConfig { cases: 300, ..ProptestConfig::default() })]

    #[test]
    fn mutated_designs_parse_or_fail_with_a_located_error(seed in 1u64..u64::MAX, which in 0usize..4) {
        let text = mutate(DESIGNS[which], &mut Rng(seed));
        check_design(&text);
    }

    #[test]
    fn mutated_sweeps_parse_or_fail_with_a_located_error(seed in 1u64..u64::MAX) {
        let text = mutate(include_str!("../../templates/sweep.toml"), &mut Rng(seed));
        check_sweep(&text);
    }
}

#[test]
fn the_committed_corpus_passes() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzz_corpus");
    let mut count = 0;
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        let text = String::from_utf8_lossy(&std::fs::read(&path).unwrap()).into_owned();
        let name = path.file_name().unwrap().to_string_lossy().into_owned();
        if name.starts_with("sweep-") {
            check_sweep(&text);
        } else if name.ends_with(".toml") {
            check_design(&text);
        } else {
            continue;
        }
        count += 1;
    }
    assert!(count >= 20, "corpus of {count} files");
}

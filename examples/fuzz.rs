//! The bounded-time fuzz driver: `cargo run --release --example fuzz -- SECONDS [SEED]`.
//! Mutates the shipped designs, templates and sweep file, checks each input as `tests/it/fuzz.rs`
//! does, and keeps in `tests/fuzz_corpus/` the first input of every new outcome (error kind or
//! result) and every input that panicked (`crash-*.toml`, which the test then replays).

#[path = "../tests/fuzz_support/mod.rs"]
mod fuzz_support;

use std::collections::BTreeSet;
use std::panic::{catch_unwind, AssertUnwindSafe};

use fuzz_support::{check_design, check_sweep, mutate, Rng};

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(60.0);
    let mut rng = Rng(args.get(2).and_then(|s| s.parse().ok()).unwrap_or(0x9e37_79b9_7f4a_7c15));
    let sources = [
        ("design", include_str!("../designs/seed-bmac.toml")),
        ("design", include_str!("../designs/assay-valve-b-substrate.toml")),
        ("design", include_str!("../templates/basic.toml")),
        ("design", include_str!("../templates/delay-channel.toml")),
        ("sweep", include_str!("../templates/sweep.toml")),
    ];
    let corpus = std::path::Path::new("tests/fuzz_corpus");
    std::fs::create_dir_all(corpus).expect("corpus folder");
    let mut seen = BTreeSet::new();
    std::panic::set_hook(Box::new(|_| {}));
    let (start, mut runs, mut crashes) = (std::time::Instant::now(), 0u64, 0u64);
    while start.elapsed().as_secs_f64() < seconds {
        let (kind, source) = sources[rng.below(sources.len())];
        let text = mutate(source, &mut rng);
        let outcome =
            catch_unwind(AssertUnwindSafe(|| if kind == "sweep" { check_sweep(&text) } else { check_design(&text) }));
        runs += 1;
        let (name, keep) = match outcome {
            Ok(what) => (format!("{kind}-{:03}.toml", seen.len()), seen.insert(format!("{kind}: {what}"))),
            Err(_) => {
                crashes += 1;
                (format!("crash-{kind}-{runs}.toml"), true)
            }
        };
        if keep {
            let name = if kind == "design" { name.replacen("design-", "", 1) } else { name };
            std::fs::write(corpus.join(name), &text).expect("write corpus");
        }
    }
    println!("{runs} inputs in {seconds} s, {} distinct outcomes kept, {crashes} crashes", seen.len());
}

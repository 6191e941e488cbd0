//! Mutations of valid design and sweep files for the fuzz harness (`tests/it/fuzz.rs`,
//! `examples/fuzz.rs`), and the check every mutated file must pass: parsing and validation
//! either succeed or fail with an error located in the file; nothing panics; a design that
//! parses plans (or is refused by its budget) and, when small, runs to a result.
#![allow(dead_code)]

use bmac::design::{Catalog, SourceFile};

/// Tokens that exercise the parser: TOML syntax, extreme numbers, keys and names.
pub const TOKENS: [&str; 32] = [
    "=",
    "[",
    "]",
    "[[",
    "]]",
    "\"",
    "'",
    "#",
    "\n",
    ",",
    "{",
    "}",
    ".",
    "0",
    "-0.0",
    "1e308",
    "-1e308",
    "1e-308",
    "nan",
    "inf",
    "-inf",
    "1e999",
    "true",
    "18446744073709551616",
    "length_mm",
    "[strip]",
    "[[feed.channel]]",
    "grade = \"whatman-1\"",
    "side = \"tip\"",
    "cells = 4",
    "\u{0}",
    "\u{feff}",
];

/// A small deterministic generator (xorshift64*), so a fuzz run is reproducible from its seed.
pub struct Rng(pub u64);

impl Rng {
    pub fn next(&mut self) -> u64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        self.0.wrapping_mul(0x2545_f491_4f6c_dd1d)
    }

    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n.max(1) as u64) as usize
    }
}

/// `text` with one to four random edits: a byte range deleted, a token inserted, a line
/// duplicated or two lines swapped, a number replaced.
pub fn mutate(text: &str, rng: &mut Rng) -> String {
    let mut out: Vec<u8> = text.as_bytes().to_vec();
    for _ in 0..1 + rng.below(4) {
        let at = rng.below(out.len() + 1);
        match rng.below(5) {
            0 => {
                let end = (at + 1 + rng.below(12)).min(out.len());
                out.drain(at.min(end)..end);
            }
            1 => {
                let token = TOKENS[rng.below(TOKENS.len())].as_bytes();
                out.splice(at..at, token.iter().copied());
            }
            2 | 3 => {
                let s = String::from_utf8_lossy(&out).into_owned();
                let mut lines: Vec<&str> = s.lines().collect();
                let (i, j) = (rng.below(lines.len()), rng.below(lines.len()));
                if rng.below(2) == 0 {
                    let line = lines[i];
                    lines.insert(j, line);
                } else {
                    lines.swap(i, j);
                }
                out = lines.join("\n").into_bytes();
            }
            _ => {
                let numbers = ["0", "-1", "1e-300", "3.5", "1e300", "nan"];
                let s = String::from_utf8_lossy(&out).into_owned();
                let replaced = match s.find(|c: char| c.is_ascii_digit()) {
                    Some(i) => format!("{}{}{}", &s[..i], numbers[rng.below(numbers.len())], &s[i + 1..]),
                    None => s,
                };
                out = replaced.into_bytes();
            }
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// Check one mutated design text: Ok, or an error located in `fuzz.toml`. Returns a short
/// description of the outcome (for the corpus).
pub fn check_design(text: &str) -> String {
    let file = SourceFile::new("fuzz.toml", text.to_string());
    match bmac::design::parse(&file, &Catalog::builtin()) {
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with("fuzz.toml"), "unlocated error: {shown}");
            outcome_kind(shown.split(": ").last().unwrap_or(""))
        }
        Ok(design) => {
            let mut spec = design.spec;
            (spec.cells, spec.beam_nodes) = (spec.cells.min(40), spec.beam_nodes.min(40));
            spec.max_work = spec.max_work.min(2e7);
            match bmac::sim::run(&spec) {
                Err(budget) => format!("refused: {}", outcome_kind(&budget.to_string())),
                Ok(r) => {
                    assert!(r.status.is_ok() || r.status.kind().is_some());
                    assert!(!r.status.is_ok() || r.tip_travel_max.is_finite(), "travel {}", r.tip_travel_max);
                    format!("ran: {}", r.status.name())
                }
            }
        }
    }
}

/// The kind of an outcome: its words without names, numbers or quoted parts (so the corpus
/// keeps one input per kind of error, not one per value).
pub fn outcome_kind(message: &str) -> String {
    let mut out = String::new();
    let mut quoted = false;
    for c in message.chars() {
        match c {
            '`' | '"' => quoted = !quoted,
            _ if quoted || c.is_ascii_digit() => {}
            _ => out.push(c),
        }
    }
    out.split_whitespace().take(6).collect::<Vec<_>>().join(" ")
}

/// Check one mutated sweep text: Ok, or an error located in `fuzz.toml`.
pub fn check_sweep(text: &str) -> String {
    let file = SourceFile::new("fuzz.toml", text.to_string());
    match bmac::sweep::parse(&file) {
        Err(e) => {
            let shown = e.to_string();
            assert!(shown.starts_with("fuzz.toml"), "unlocated error: {shown}");
            outcome_kind(shown.split(": ").last().unwrap_or(""))
        }
        Ok(sweep) => match sweep.plan() {
            Ok(_) => "plan".into(),
            Err(e) => format!("plan refused: {}", outcome_kind(&e.to_string())),
        },
    }
}

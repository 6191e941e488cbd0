//! The layering of the crate, read from the parsed source (`syn`), not grepped as text: every
//! `use` tree of every file in `src/` (grouped `use crate::{a, b::c}` imports resolved, `super::`
//! and `self::` resolved against the file's module) and every path written out in code
//! (`crate::x::f()`), for every top-level module.
//!
//! - No module imports one from a layer above it ([`LAYERS`], lowest first), and no two
//!   top-level modules import each other. The physics and numerics (`materials`, `flow`, `beam`,
//!   `sim`, `numerics`) sit below the test oracle (`analytic`), the files (`design`, `files`),
//!   `output`, `cli` and `sweep`, and know none of them.
//! - The physics and numerics touch no files and no terminal: no `std::fs`, no
//!   `std::io::stdout`/`stderr`, no `print!`/`println!`/`eprint!`/`eprintln!`/`dbg!`.
//!
//! The imports that run up a layer today are listed in [`KNOWN_EXCEPTIONS`], each with the
//! move of issue 21 that removes it; any other one fails, and so does an exception that no
//! longer matches an import (delete it once its move has landed).

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

use syn::visit::Visit;

/// The top-level modules of `src/`, lowest layer first. A module may use modules of its own
/// layer or of the layers below. `files` is the ground-floor file module of issue 21 (atomic
/// writes, output folders), listed before it exists so that its move passes as it lands.
const LAYERS: &[&[&str]] = &[
    &["numerics", "files"],
    &["materials"],
    &["flow", "beam"],
    &["sim"],
    &["design", "analytic", "calibrate"],
    &["robust", "reproduce"],
    &["sweep", "size"],
    &["output"],
    &["cli"],
    &["main"],
];

/// The physics and numerics: no files, terminals, oracle or file-module imports.
const PHYSICS: &[&str] = &["materials", "flow", "beam", "sim", "numerics"];

/// Top-level modules the physics may not import even where the layer order would allow it.
const PHYSICS_FORBIDDEN: &[&str] = &["files"];

/// Imports that run up a layer today, as `(file under src/, imported path prefix)`: none since
/// issue 21 moved `robust/sensitivity.rs` into `sweep/` and the atomic writes into `files/`.
const KNOWN_EXCEPTIONS: &[(&str, &str)] = &[];

fn layer_of(module: &str) -> usize {
    LAYERS
        .iter()
        .position(|layer| layer.contains(&module))
        .unwrap_or_else(|| panic!("the top-level module `{module}` is in no layer of tests/it/architecture.rs"))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The module path of a file under `src/`: `sweep/run.rs` → `[sweep, run]`, `sweep/mod.rs` →
/// `[sweep]`, `main.rs` → `[main]`, `lib.rs` → `[]`.
fn module_path(relative: &Path) -> Vec<String> {
    let mut parts: Vec<String> = relative.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    let file = parts.pop().unwrap();
    let stem = file.trim_end_matches(".rs");
    if stem != "mod" && !(parts.is_empty() && stem == "lib") {
        parts.push(stem.to_string());
    }
    parts
}

/// One import or path of a file, resolved to the crate: `["sweep", "run", "PipelineError"]`.
#[derive(Debug)]
struct Reference {
    path: Vec<String>,
    line: usize,
}

/// A path, its line, and the inline modules it is written in.
type Located = (Vec<String>, usize, Vec<String>);

/// Everything of one file that the checks need.
#[derive(Default)]
struct Collected {
    /// Full paths of the `use` trees (`crate::{a, b::c}` expanded), unresolved, with their
    /// lines and the inline modules (`mod tests { .. }`) they are in.
    uses: Vec<Located>,
    /// Paths written in code (`crate::x::f`, `std::fs::write`, `fs::write`), likewise.
    paths: Vec<Located>,
    /// Names of the macros invoked, with their lines (the paths in their tokens go to `paths`).
    macros: Vec<(String, usize)>,
    /// The inline modules the visitor is in.
    inline: Vec<String>,
    /// Local names brought in by `use` (`use std::fs;` → `fs` → `std::fs`).
    aliases: BTreeMap<String, Vec<String>>,
}

fn flatten(tree: &syn::UseTree, prefix: &mut Vec<String>, out: &mut Vec<(Vec<String>, Option<String>)>) {
    match tree {
        syn::UseTree::Path(p) => {
            prefix.push(p.ident.to_string());
            flatten(&p.tree, prefix, out);
            prefix.pop();
        }
        syn::UseTree::Name(n) => {
            let name = n.ident.to_string();
            if name == "self" {
                out.push((prefix.clone(), prefix.last().cloned()));
            } else {
                let mut full = prefix.clone();
                full.push(name.clone());
                out.push((full, Some(name)));
            }
        }
        syn::UseTree::Rename(r) => {
            let mut full = prefix.clone();
            full.push(r.ident.to_string());
            out.push((full, Some(r.rename.to_string())));
        }
        syn::UseTree::Glob(_) => out.push((prefix.clone(), None)),
        syn::UseTree::Group(g) => {
            for item in &g.items {
                flatten(item, prefix, out);
            }
        }
    }
}

/// Paths inside a macro's tokens (`format!("{}", crate::x::y)`, `writeln!(std::io::stderr())`):
/// runs of `ident :: ident ...`.
fn token_paths(tokens: proc_macro2::TokenStream, line: usize, inline: &[String], out: &mut Vec<Located>) {
    use proc_macro2::TokenTree;
    let mut run: Vec<String> = Vec::new();
    let mut colons = 0;
    let flush = |run: &mut Vec<String>, out: &mut Vec<Located>| {
        if run.len() > 1 {
            out.push((std::mem::take(run), line, inline.to_vec()));
        }
        run.clear();
    };
    for token in tokens {
        match token {
            TokenTree::Ident(ident) if run.is_empty() || colons == 2 => {
                run.push(ident.to_string());
                colons = 0;
            }
            TokenTree::Punct(p) if p.as_char() == ':' && !run.is_empty() && colons < 2 => colons += 1,
            TokenTree::Group(g) => {
                flush(&mut run, out);
                colons = 0;
                token_paths(g.stream(), line, inline, out);
            }
            other => {
                flush(&mut run, out);
                colons = 0;
                if let TokenTree::Ident(ident) = other {
                    run.push(ident.to_string());
                }
            }
        }
    }
    flush(&mut run, out);
}

impl<'ast> Visit<'ast> for Collected {
    fn visit_item_use(&mut self, item: &'ast syn::ItemUse) {
        let line = item.use_token.span.start().line;
        let mut flat = Vec::new();
        flatten(&item.tree, &mut Vec::new(), &mut flat);
        for (path, name) in flat {
            if let Some(name) = name {
                self.aliases.insert(name, path.clone());
            }
            self.uses.push((path, line, self.inline.clone()));
        }
    }

    fn visit_path(&mut self, path: &'ast syn::Path) {
        let segments: Vec<String> = path.segments.iter().map(|s| s.ident.to_string()).collect();
        let line = path.segments.first().map_or(0, |s| s.ident.span().start().line);
        self.paths.push((segments, line, self.inline.clone()));
        syn::visit::visit_path(self, path);
    }

    fn visit_item_mod(&mut self, item: &'ast syn::ItemMod) {
        self.inline.push(item.ident.to_string());
        syn::visit::visit_item_mod(self, item);
        self.inline.pop();
    }

    fn visit_macro(&mut self, mac: &'ast syn::Macro) {
        let line = mac.bang_token.span.start().line;
        if let Some(last) = mac.path.segments.last() {
            self.macros.push((last.ident.to_string(), line));
        }
        token_paths(mac.tokens.clone(), line, &self.inline, &mut self.paths);
        syn::visit::visit_macro(self, mac);
    }
}

/// A path as the crate sees it, if it names an item of the crate: `crate::`, `self::`,
/// `super::` (against `module`) and, in `main.rs`, `bmac::`.
fn in_crate(path: &[String], module: &[String], is_main: bool) -> Option<Vec<String>> {
    let first = path.first()?.as_str();
    let rest = |n: usize| path[n..].to_vec();
    match first {
        "crate" => Some(rest(1)),
        "bmac" if is_main => Some(rest(1)),
        "self" => Some([module.to_vec(), rest(1)].concat()),
        "super" => {
            let mut base = module.to_vec();
            let mut n = 0;
            while path.get(n).is_some_and(|s| s == "super") {
                base.pop();
                n += 1;
            }
            Some([base, rest(n)].concat())
        }
        _ => None,
    }
}

/// A path with its first segment expanded through the file's `use` aliases (`fs::write` →
/// `std::fs::write`), once.
fn expanded(path: &[String], aliases: &BTreeMap<String, Vec<String>>) -> Vec<String> {
    match path.first().and_then(|first| aliases.get(first)) {
        Some(full) if full.len() > 1 => [full.clone(), path[1..].to_vec()].concat(),
        _ => path.to_vec(),
    }
}

fn starts_with(path: &[String], prefix: &str) -> bool {
    let prefix: Vec<&str> = prefix.split("::").collect();
    path.len() >= prefix.len() && path.iter().zip(&prefix).all(|(a, b)| a == b)
}

/// Every file of `src/` with its top-level module, its resolved crate references and its I/O.
struct Source {
    file: String,
    top: String,
    references: Vec<Reference>,
    io: Vec<String>,
}

fn read_sources() -> Vec<Source> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    files.sort();
    let mut sources = Vec::new();
    for path in files {
        let relative = path.strip_prefix(&src).unwrap().to_path_buf();
        let file = relative.to_string_lossy().replace('\\', "/");
        let module = module_path(&relative);
        let Some(top) = module.first().cloned() else { continue }; // lib.rs: the `mod` list
        let text = std::fs::read_to_string(&path).unwrap();
        let ast = syn::parse_file(&text).unwrap_or_else(|e| panic!("{file}: {e}"));
        let mut c = Collected::default();
        c.visit_file(&ast);
        let is_main = file == "main.rs";
        let mut references = Vec::new();
        let mut io = Vec::new();
        for (path, line, inline) in c.uses.iter().chain(&c.paths) {
            let full = expanded(path, &c.aliases);
            let here = [module.clone(), inline.clone()].concat();
            if let Some(resolved) = in_crate(&full, &here, is_main).filter(|r| !r.is_empty()) {
                references.push(Reference { path: resolved, line: *line });
            }
            for banned in ["std::fs", "std::io::stdout", "std::io::stderr", "std::io::Stdout", "std::io::Stderr"] {
                if starts_with(&full, banned) {
                    io.push(format!("{file}:{line}: `{}`", full.join("::")));
                }
            }
        }
        for (name, line) in &c.macros {
            if ["print", "println", "eprint", "eprintln", "dbg"].contains(&name.as_str()) {
                io.push(format!("{file}:{line}: `{name}!`"));
            }
        }
        sources.push(Source { file, top, references, io });
    }
    sources
}

#[test]
fn no_module_imports_a_layer_above_it_or_a_module_that_imports_it() {
    let sources = read_sources();
    let tops: BTreeSet<&str> = sources.iter().map(|s| s.top.as_str()).collect();
    // Every top-level module of src/ is read (`files` once it exists).
    for needed in LAYERS.iter().flat_map(|layer| layer.iter()).filter(|m| **m != "files") {
        assert!(tops.contains(needed), "no file of the top-level module `{needed}` was read");
    }
    let mut violations = Vec::new();
    let mut used_exceptions = BTreeSet::new();
    // Which top-level module uses which, for the mutual-import check.
    let mut edges: BTreeMap<(&str, &str), String> = BTreeMap::new();
    for s in &sources {
        let here = layer_of(&s.top);
        for r in &s.references {
            let target = r.path[0].as_str();
            if target == s.top || !tops.contains(target) {
                continue; // within the module, or an item of the crate root
            }
            let joined = r.path.join("::");
            let exception =
                KNOWN_EXCEPTIONS.iter().position(|(file, prefix)| *file == s.file && starts_with(&r.path, prefix));
            if let Some(k) = exception {
                used_exceptions.insert(k);
                continue;
            }
            edges.entry((s.top.as_str(), target)).or_insert_with(|| format!("{}:{}", s.file, r.line));
            if layer_of(target) > here {
                violations.push(format!("{}:{}: `{}` uses `crate::{joined}`, a layer above it", s.file, r.line, s.top));
            }
            if PHYSICS.contains(&s.top.as_str()) && PHYSICS_FORBIDDEN.contains(&target) {
                violations.push(format!("{}:{}: the physics layer `{}` uses `crate::{joined}`", s.file, r.line, s.top));
            }
        }
    }
    for ((a, b), at) in &edges {
        if a < b {
            if let Some(back) = edges.get(&(*b, *a)) {
                violations.push(format!("`{a}` and `{b}` import each other ({at}, {back})"));
            }
        }
    }
    for (k, (file, prefix)) in KNOWN_EXCEPTIONS.iter().enumerate() {
        if !used_exceptions.contains(&k) {
            violations.push(format!("the known exception ({file}, {prefix}) matches no import: remove it"));
        }
    }
    let checked: usize = sources.iter().map(|s| s.references.len()).sum();
    assert!(sources.len() >= 100 && checked >= 300, "only {} files, {checked} crate references read", sources.len());
    assert!(violations.is_empty(), "layer violations:\n{}", violations.join("\n"));
}

#[test]
fn physics_layers_touch_no_files_or_terminals() {
    let sources = read_sources();
    let mut checked = 0;
    let mut found = Vec::new();
    for s in sources.iter().filter(|s| PHYSICS.contains(&s.top.as_str())) {
        found.extend(s.io.iter().cloned());
        checked += 1;
    }
    assert!(checked >= 25, "only {checked} files checked");
    assert!(found.is_empty(), "the physics and numerics do I/O:\n{}", found.join("\n"));
    // The check sees I/O where there is some: the command line prints and writes files.
    let cli: Vec<&String> = sources.iter().filter(|s| s.top == "cli").flat_map(|s| &s.io).collect();
    assert!(cli.iter().any(|l| l.contains("std::fs")) && cli.iter().any(|l| l.contains("println!")), "{cli:?}");
}

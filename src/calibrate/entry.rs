//! The catalog entry of a calibrated paper, in the format of `data/catalog.toml` (which
//! `--catalog FILE` reads): every property with its quality and source. Fitted values are
//! `measured`, with the fit and its interval as the source; the others are the base paper's,
//! with the base's own quality and source (or the design file's line when the design set them).

use crate::design::keys;
use crate::design::{Design, Origin};
use crate::materials::Paper;

/// One fitted property: its catalog key (e.g. `hygro_strain_max`), value in the key's unit,
/// and the source text.
#[derive(Debug, Clone, PartialEq)]
pub struct Fitted {
    /// Catalog key.
    pub key: &'static str,
    /// Value, in the key's unit.
    pub value: f64,
    /// Where it comes from (the data file, the fit, the interval).
    pub source: String,
}

/// Whether `name` can be a catalog entry name: letters, digits, `-` and `_`.
pub fn valid_name(name: &str) -> bool {
    !name.is_empty() && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_')
}

fn quoted(s: &str) -> String {
    let mut out = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => out.push_str("\\\""),
            '\\' => out.push_str("\\\\"),
            '\n' => out.push(' '),
            c => out.push(c),
        }
    }
    out.push('"');
    out
}

/// The base paper's quality and source of `key`, from where `design` took it.
fn provenance(design: Option<&Design>, base_name: &str, key: &str) -> (String, String) {
    let found = design.and_then(|d| d.resolved.iter().find(|v| v.key == format!("paper.{key}")));
    match found.map(|v| &v.origin) {
        Some(Origin::Catalog { quality, source, .. }) => (quality.clone(), source.clone()),
        Some(Origin::Design { line }) => ("estimate".into(), format!("given in the base design file, line {line}")),
        _ => ("estimate".into(), format!("taken from {base_name}")),
    }
}

/// A `[paper.NAME]` entry: the base paper `base` (SI; from `design` when there is one, named
/// `base_name`) with the `fitted` properties replaced.
pub fn paper_entry(
    name: &str,
    description: &str,
    base: &Paper,
    base_name: &str,
    design: Option<&Design>,
    fitted: &[Fitted],
) -> String {
    let mut out = format!(
        "# Written by `bmac fit`: load it with `bmac --catalog FILE` and use `grade = {}`.\n[paper.{name}]\ndescription = {}\n",
        quoted(name),
        quoted(description)
    );
    for (k, si) in keys::PAPER.iter().zip(base.to_si()) {
        let (value, quality, source) = match fitted.iter().find(|f| f.key == k.name) {
            Some(f) => (f.value, "measured".to_string(), f.source.clone()),
            None => {
                let (q, s) = provenance(design, base_name, k.name);
                (si / k.to_si, q, s)
            }
        };
        out.push_str(&format!(
            "{} = {{ value = {value:e}, quality = {}, source = {} }}\n",
            k.name,
            quoted(&quality),
            quoted(&source)
        ));
    }
    out
}

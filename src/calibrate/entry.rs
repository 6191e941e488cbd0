//! The catalog entry of a calibrated paper, in the format of `data/catalog.toml` (which
//! `--catalog FILE` reads): every property with its quality and source. Fitted values are
//! `measured`, with the fit and its interval as the source; the others are the base paper's,
//! with the base's own quality and source (or the design file's line when the design set them).

use crate::design::catalog::PaperEntry;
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

/// Where the base paper's values come from: a design (each value's origin), or a catalog entry
/// (each value's quality and source).
#[derive(Debug, Clone, Copy)]
pub enum Base<'a> {
    /// The paper of a design.
    Design(&'a Design),
    /// A catalog entry.
    Entry(&'a PaperEntry),
    /// Neither: every value is an estimate taken from the base.
    Unknown,
}

/// The base paper's quality and source of `key`: kept as they are, from where `base` took it.
fn provenance(base: Base, base_name: &str, key: &str) -> (String, String) {
    let origin = match base {
        Base::Design(d) => d.resolved.iter().find(|v| v.key == format!("paper.{key}")).map(|v| &v.origin),
        Base::Entry(e) => {
            if let Some((_, value, _)) = e.properties().into_iter().find(|p| p.0 == key) {
                return (value.quality.as_str().to_string(), value.source.clone());
            }
            None
        }
        Base::Unknown => None,
    };
    match origin {
        Some(Origin::Catalog { quality, source, .. }) => (quality.clone(), source.clone()),
        Some(Origin::Design { line }) => ("estimate".into(), format!("given in the base design file, line {line}")),
        _ => ("estimate".into(), format!("taken from {base_name}")),
    }
}

/// A `[paper.NAME]` entry: the base paper `base` (SI; from `from`, named `base_name`) with the
/// `fitted` properties replaced; every other value keeps its quality and source.
pub fn paper_entry(
    name: &str,
    description: &str,
    base: &Paper,
    base_name: &str,
    from: Base,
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
                let (q, s) = provenance(from, base_name, k.name);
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

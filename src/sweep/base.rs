//! The base design as a sweep sees it: its keys (the [`KeyCatalog`] the sweep file is checked
//! against, so that errors point at the value's line and column in the sweep file), the hash
//! that case ids are built on, and the order in which a case's values are applied.

use sha2::{Digest, Sha256};

use super::sample::Plan;
use super::spec::{KeyCatalog, Param, ParamValue};
use crate::design::apply::{KeyError, KeyValue, KeyedDesign, ValueError};
use crate::design::{Catalog, Design, DesignInputs};

/// A sweep value as the design layer takes it.
pub fn key_value(value: &ParamValue) -> KeyValue<'_> {
    match value {
        ParamValue::Number(x) => KeyValue::Number(*x),
        ParamValue::Name(s) => KeyValue::Name(s),
    }
}

/// The base design's keys through [`KeyedDesign`]: which keys exist (channels by index, so
/// `feed.channel[3]` is unknown for a design with one channel) and each key's rule.
#[derive(Debug, Clone, Copy)]
pub struct BaseKeys<'a>(pub KeyedDesign<'a>);

impl<'a> BaseKeys<'a> {
    /// The keys of `design`, names resolved in `catalog`.
    pub fn new(design: &'a Design, catalog: &'a Catalog) -> BaseKeys<'a> {
        BaseKeys(KeyedDesign { design, catalog })
    }
}

impl KeyCatalog for BaseKeys<'_> {
    fn knows(&self, key: &str) -> bool {
        self.0.knows(key)
    }

    fn check(&self, key: &str, value: &ParamValue) -> Result<(), KeyError> {
        self.0.check(key, key_value(value))
    }

    fn nominal(&self, key: &str) -> Result<f64, KeyError> {
        self.0.number(&self.0.design.inputs, key).map(|(v, _)| v)
    }

    fn keys(&self) -> Vec<String> {
        self.0.keys()
    }
}

/// The order in which a case's values are applied: name keys first (a grade or kind swap
/// resets the catalog-derived properties, which a number key of the same case then
/// overrides), then number keys, each group in file order.
pub fn apply_order(params: &[Param]) -> Vec<usize> {
    let (names, numbers): (Vec<usize>, Vec<usize>) = (0..params.len()).partition(|&i| params[i].is_name());
    names.into_iter().chain(numbers).collect()
}

/// The inputs of case `k` of `plan`: its values applied to the base of `keyed` in
/// [`apply_order`]; `Err` names the key whose value the base does not take.
pub fn case_inputs(keyed: &KeyedDesign, plan: &Plan, k: u64) -> Result<DesignInputs, ValueError> {
    let case = plan.case(k);
    let params = plan.params();
    let mut inputs = keyed.design.inputs.clone();
    for i in apply_order(params) {
        let (key, value) = (&params[i].key, &case.values[i]);
        keyed.apply(&mut inputs, key, key_value(value)).map_err(|why| ValueError {
            key: key.clone(),
            value: value.to_string(),
            why,
        })?;
    }
    Ok(inputs)
}

/// The hash of the resolved base that case ids are built on: 16 hex digits of the SHA-256 of
/// the resolved inputs (SI values and settings, not the file's text, so comments and layout
/// do not change ids) and of the catalog entries that the sweep's name values can swap in (so
/// a changed catalog entry changes the ids of the cases that use it).
pub fn base_hash(design: &Design, catalog: &Catalog, params: &[Param]) -> String {
    let mut h = Sha256::new();
    h.update(b"bmac-base\n");
    h.update(format!("{:?}\n", design.inputs).as_bytes());
    for p in params.iter().filter(|p| p.is_name()) {
        let section = catalog_section(&p.key);
        if let super::spec::Domain::Values(values) = &p.domain {
            for v in values.iter().filter_map(ParamValue::as_name) {
                let entry = match section {
                    Some("paper") => catalog.paper.get(v).map(|e| format!("{e:?}")),
                    Some("tape") => catalog.tape.get(v).map(|e| format!("{e:?}")),
                    Some("fluid") => catalog.fluid.get(v).map(|e| format!("{e:?}")),
                    _ => None,
                };
                if let Some(entry) = entry {
                    h.update(format!("{}={v}:{entry}\n", p.key).as_bytes());
                }
            }
        }
    }
    h.finalize()[..8].iter().map(|b| format!("{b:02x}")).collect()
}

/// The catalog section a name key draws from, if any.
fn catalog_section(key: &str) -> Option<&'static str> {
    if key == "paper.grade" || (key.starts_with("feed.channel[") && key.ends_with("].grade")) {
        Some("paper")
    } else if key == "tape.kind" {
        Some("tape")
    } else if key == "fluid.kind" {
        Some("fluid")
    } else {
        None
    }
}

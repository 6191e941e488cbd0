//! Stable case ids: the same case has the same id in every plan, shard and rerun.
//!
//! The id is the first 8 bytes, as 16 lowercase hex digits, of the SHA-256 of a canonical
//! text of the sweep schema version, the base design's hash (supplied by the caller; a hash
//! of the *resolved* base rather than of its text keeps ids through comment edits) and the
//! case's parameters sorted by key:
//!
//! ```text
//! bmac-case
//! schema_version=1
//! base=<byte length>:<base hash>
//! <key>=n:<number>            numbers in their shortest round-trip form (ryu), `-0` as `0`
//! <key>=s:<byte length>:<name>
//! ```
//!
//! Keys are dotted design keys (no `=` or newline, see
//! [`canonical_key`](crate::design::keys::canonical_key)) and names are length-prefixed, so the
//! text, and hence the id, is a function of exactly these inputs. Ids do not depend on the
//! case's index, the sampler or the order of the `[[vary]]` tables.

use sha2::{Digest, Sha256};

use super::spec::ParamValue;

/// A number as the case id hashes it: the shortest text that reads back to the same `f64`
/// (ryu's, the same on every platform), `-0` as `0`, so two numbers share a form exactly when
/// they are equal.
pub fn canonical_number(x: f64) -> String {
    ryu::Buffer::new().format(x + 0.0).to_string()
}

/// The id of a case: 16 lowercase hex characters.
pub fn case_id(schema_version: u32, base_hash: &str, params: &[(&str, &ParamValue)]) -> String {
    use std::fmt::Write;
    let mut sorted: Vec<&(&str, &ParamValue)> = params.iter().collect();
    sorted.sort_by(|a, b| a.0.cmp(b.0));
    let mut hasher = Sha256::new();
    let mut line = String::with_capacity(96);
    // Writing to a String cannot fail.
    let _ = write!(line, "bmac-case\nschema_version={schema_version}\nbase={}:", base_hash.len());
    hasher.update(line.as_bytes());
    hasher.update(base_hash.as_bytes());
    hasher.update(b"\n");
    for (key, value) in sorted {
        line.clear();
        let _ = match value {
            ParamValue::Number(x) => writeln!(line, "{key}=n:{}", canonical_number(*x)),
            ParamValue::Name(s) => writeln!(line, "{key}=s:{}:{s}", s.len()),
        };
        hasher.update(line.as_bytes());
    }
    const HEX: &[u8; 16] = b"0123456789abcdef";
    hasher.finalize()[..8]
        .iter()
        .flat_map(|b| [HEX[usize::from(b >> 4)] as char, HEX[usize::from(b & 15)] as char])
        .collect()
}

/// Case ids of one plan computed fast: the hash state after the fixed head (schema version
/// and base) is kept, the keys are sorted once, and the text of a case is built in a reused
/// buffer. [`CaseIds::id`] equals [`case_id`] of the same case.
#[derive(Debug, Clone)]
pub struct CaseIds {
    head: Sha256,
    /// Parameter indices in key order.
    order: Vec<usize>,
    keys: Vec<String>,
}

impl CaseIds {
    /// Ids of cases over `keys` (in parameter order) of a base with hash `base_hash`.
    pub fn new(schema_version: u32, base_hash: &str, keys: &[&str]) -> CaseIds {
        let mut head = Sha256::new();
        head.update(format!("bmac-case\nschema_version={schema_version}\nbase={}:", base_hash.len()).as_bytes());
        head.update(base_hash.as_bytes());
        head.update(b"\n");
        let mut order: Vec<usize> = (0..keys.len()).collect();
        order.sort_by(|&a, &b| keys[a].cmp(keys[b]));
        CaseIds { head, order, keys: keys.iter().map(|k| k.to_string()).collect() }
    }

    /// The id of the case with `values` (in parameter order), as 16 ASCII hex digits;
    /// `line` is scratch space.
    pub fn id(&self, values: &[ParamValue], line: &mut String) -> [u8; 16] {
        assert_eq!(values.len(), self.keys.len(), "one value per key");
        let mut buf = std::mem::take(line).into_bytes();
        let id = self.id_with(&mut buf, |i, out| self.line(i, &values[i], out));
        *line = String::from_utf8(buf).unwrap_or_default();
        id
    }

    /// Parameter `i`'s line of the canonical text for `value` (`<key>=n:<number>\n` or
    /// `<key>=s:<length>:<name>\n`), appended to `out`.
    pub fn line(&self, i: usize, value: &ParamValue, out: &mut Vec<u8>) {
        out.extend_from_slice(self.keys[i].as_bytes());
        match value {
            ParamValue::Number(x) => {
                out.extend_from_slice(b"=n:");
                out.extend_from_slice(ryu::Buffer::new().format(x + 0.0).as_bytes());
            }
            ParamValue::Name(s) => {
                out.extend_from_slice(format!("=s:{}:", s.len()).as_bytes());
                out.extend_from_slice(s.as_bytes());
            }
        }
        out.push(b'\n');
    }

    /// The id of a case whose parameter `i` has the canonical line that `line_of(i, out)`
    /// appends (see [`CaseIds::line`]; a caller may keep the lines of repeated values).
    pub fn id_with(&self, buf: &mut Vec<u8>, mut line_of: impl FnMut(usize, &mut Vec<u8>)) -> [u8; 16] {
        let mut hasher = self.head.clone();
        for &i in &self.order {
            buf.clear();
            line_of(i, buf);
            hasher.update(&buf[..]);
        }
        const HEX: &[u8; 16] = b"0123456789abcdef";
        let digest = hasher.finalize();
        let mut out = [0u8; 16];
        for (j, b) in digest[..8].iter().enumerate() {
            out[2 * j] = HEX[usize::from(b >> 4)];
            out[2 * j + 1] = HEX[usize::from(b & 15)];
        }
        out
    }

    /// [`CaseIds::id`] as a `String`.
    pub fn id_string(&self, values: &[ParamValue]) -> String {
        let id = self.id(values, &mut String::new());
        id.iter().map(|&b| b as char).collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_numbers() {
        assert_eq!(canonical_number(15.0), "15.0");
        assert_eq!(canonical_number(-0.0), canonical_number(0.0));
        assert_eq!(canonical_number(0.1 + 0.2), "0.30000000000000004");
        assert_ne!(canonical_number(0.1 + 0.2), canonical_number(0.3));
        assert_eq!(canonical_number(1e-300), "1e-300");
    }

    #[test]
    fn fast_ids_equal_case_id() {
        let keys = ["strip.length_mm", "paper.grade", "feed.channel[0].length_mm"];
        let ids = CaseIds::new(1, "base-hash", &keys);
        for values in [
            vec![ParamValue::Number(15.0), ParamValue::Name("whatman-1".into()), ParamValue::Number(0.0)],
            vec![ParamValue::Number(-0.0), ParamValue::Name("".into()), ParamValue::Number(1e-300)],
        ] {
            let named: Vec<(&str, &ParamValue)> = keys.iter().copied().zip(&values).collect();
            assert_eq!(ids.id_string(&values), case_id(1, "base-hash", &named));
        }
    }
}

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
//! <key>=n:<number>            numbers as `{:.16e}` (17 significant digits, `-0` as `0`)
//! <key>=s:<byte length>:<name>
//! ```
//!
//! Keys are dotted design keys (no `=` or newline, see
//! [`canonical_key`](super::parse::canonical_key)) and names are length-prefixed, so the
//! text, and hence the id, is a function of exactly these inputs. Ids do not depend on the
//! case's index, the sampler or the order of the `[[vary]]` tables.

use sha2::{Digest, Sha256};

use super::parse::ParamValue;

/// A number as the case id hashes it: 17 significant digits in scientific form, `-0` as `0`
/// (so two numbers share a form exactly when they are equal).
pub fn canonical_number(x: f64) -> String {
    format!("{:.16e}", x + 0.0)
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
            ParamValue::Number(x) => writeln!(line, "{key}=n:{:.16e}", x + 0.0),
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn canonical_numbers() {
        assert_eq!(canonical_number(15.0), "1.5000000000000000e1");
        assert_eq!(canonical_number(-0.0), canonical_number(0.0));
        assert_eq!(canonical_number(0.1 + 0.2), "3.0000000000000004e-1");
        assert_ne!(canonical_number(0.1 + 0.2), canonical_number(0.3));
    }
}

//! Errors in design and catalog files, located at the file, line and key they come from.

use std::ops::Range;
use std::path::{Path, PathBuf};

use miette::{Diagnostic, NamedSource, SourceSpan};
use thiserror::Error;

use super::rules::Rule;

/// A bad design or catalog file. Every variant names the file; located ones also the line,
/// column and key, and show the source line.
#[derive(Debug, Error, Diagnostic)]
pub enum DesignError {
    /// The file could not be read.
    #[error("cannot read {}: {source}", path.display())]
    #[diagnostic(code(bmac::io))]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The file was read but is invalid at a known place.
    #[error(transparent)]
    #[diagnostic(transparent)]
    Invalid(Box<Located>),
}

/// Where an error is and what it says.
#[derive(Debug, Error, Diagnostic)]
#[error("{}", self.headline())]
#[diagnostic(code(bmac::design))]
pub struct Located {
    /// File name as given by the user.
    pub file: String,
    /// 1-based line, 0 if unknown.
    pub line: usize,
    /// 1-based column, 0 if unknown.
    pub column: usize,
    /// Dotted key path, e.g. `strip.length_mm`; empty if unknown.
    pub key: String,
    /// The message: rule and actual value.
    pub message: String,
    #[source_code]
    source_text: NamedSource<String>,
    #[label("{label}")]
    span: Option<SourceSpan>,
    label: String,
    #[help]
    help: Option<String>,
}

impl Located {
    fn headline(&self) -> String {
        let at = if self.line > 0 { format!("{}:{}:{}", self.file, self.line, self.column) } else { self.file.clone() };
        if self.key.is_empty() {
            format!("{at}: {}", self.message)
        } else {
            format!("{at}: `{}`: {}", self.key, self.message)
        }
    }
}

impl DesignError {
    /// The dotted key the error is about, if known.
    pub fn key(&self) -> Option<&str> {
        match self {
            DesignError::Invalid(l) if !l.key.is_empty() => Some(&l.key),
            _ => None,
        }
    }
}

/// The largest design, catalog or sweep file read, bytes.
pub const MAX_FILE_BYTES: u64 = 16 * 1024 * 1024;

/// The text of a design or catalog file, with a span index of its keys for error reports.
pub struct SourceFile {
    /// The name errors use for the file.
    pub name: String,
    /// The file's text.
    pub text: String,
    doc: Option<toml_edit::Document<String>>,
}

impl SourceFile {
    /// Wrap `text` under `name`.
    pub fn new(name: impl Into<String>, text: String) -> SourceFile {
        let doc = toml_edit::Document::parse(text.clone()).ok();
        SourceFile { name: name.into(), text, doc }
    }

    /// Read the file at `path`.
    ///
    /// Files over [`MAX_FILE_BYTES`] are refused before they are read; a file that is not
    /// UTF-8 is an error at the line and column of its first bad byte.
    pub fn read(path: &Path) -> Result<SourceFile, DesignError> {
        let io = |source| DesignError::Io { path: path.to_path_buf(), source };
        let size = std::fs::metadata(path).map_err(io)?.len();
        let name = path.display().to_string();
        if size > MAX_FILE_BYTES {
            let message = format!("is {size} bytes, over the limit of {MAX_FILE_BYTES} bytes for a design file");
            return Err(SourceFile::new(name, String::new()).error_at(None, "", message, "", None));
        }
        let bytes = std::fs::read(path).map_err(io)?;
        match String::from_utf8(bytes) {
            Ok(text) => Ok(SourceFile::new(name, text)),
            Err(e) => Err(Self::not_utf8(name, e)),
        }
    }

    /// The error of a file that is not UTF-8, at its first bad byte (shown in the valid text
    /// before it).
    fn not_utf8(name: String, e: std::string::FromUtf8Error) -> DesignError {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.into_bytes();
        let valid = String::from_utf8_lossy(&bytes[..at]).into_owned();
        let line_start = valid.rfind('\n').map_or(0, |i| i + 1);
        let key = valid[line_start..].split('=').next().unwrap_or("").trim().to_string();
        let message = format!("is not UTF-8 text: byte 0x{:02x} cannot start a character", bytes[at]);
        let file = SourceFile::new(name, valid);
        let span = at..at;
        file.error_at(Some(span), &key, message, "the text ends here", Some("save the file as UTF-8".into()))
    }

    /// An error at `span` (a byte range) about `key`.
    pub fn error_at(
        &self,
        span: Option<Range<usize>>,
        key: &str,
        message: String,
        label: &str,
        help: Option<String>,
    ) -> DesignError {
        let (line, column) = span.as_ref().map(|s| self.line_col(s.start)).unwrap_or((0, 0));
        let located = Located {
            file: self.name.clone(),
            line,
            column,
            key: key.to_string(),
            message,
            source_text: NamedSource::new(self.name.clone(), self.text.clone()),
            span: span.map(|s| SourceSpan::from(s.start..s.end.max(s.start))),
            label: label.to_string(),
            help,
        };
        DesignError::Invalid(Box::new(located))
    }

    /// An error about the value at `path` (keys, array indices as decimal strings).
    pub fn error(&self, path: &[&str], message: String, help: Option<String>) -> DesignError {
        let span = self.value_span(path).or_else(|| self.nearest_span(path));
        self.error_at(span, &dotted(path), message, "here", help)
    }

    /// Reject `value` at `path` unless `rule` accepts it.
    pub fn check(&self, path: &[&str], value: f64, rule: Rule) -> Result<(), DesignError> {
        if rule.accepts(value) {
            Ok(())
        } else {
            Err(self.error(path, rule.message(value), None))
        }
    }

    /// Turn a TOML parse or schema error into a located error, with a suggestion for a
    /// misspelt key or variant.
    pub fn toml_error(&self, e: &toml::de::Error) -> DesignError {
        let span = e.span();
        let message = e.message().trim().to_string();
        let mut key = span.as_ref().map(|s| self.key_path_at(s.start)).unwrap_or_default();
        if let Some(field) = message.strip_prefix("missing field `").and_then(|m| m.split('`').next()) {
            key = if key.is_empty() { field.to_string() } else { format!("{key}.{field}") };
        }
        let help = suggestion(&message, span.as_ref().map(|s| &self.text[s.clone()]));
        let message = match (&key.is_empty(), message.starts_with("unknown field")) {
            (false, true) => message.replacen("unknown field", "unknown key", 1),
            _ => user_words(message),
        };
        if message == "duplicate key" {
            if let Some(s) = &span {
                return self.duplicate_key(s.clone());
            }
        }
        if let (true, Some(s)) = (message.contains("number overflowed"), &span) {
            let (table, name) = self.key_on_line(s.start);
            let key = if table.is_empty() { name } else { format!("{table}.{name}") };
            let message = "the number overflows: its magnitude is beyond the largest float, 1.8e308".to_string();
            let help = Some("the key's unit is in its name (`_mm`, `_um`, `_s`): write the value in that unit".into());
            return self.error_at(span, &key, message, "here", help);
        }
        self.error_at(span, &key, message, "here", help)
    }

    /// The table and the key written on the line of byte `at`, read from the text (for the
    /// errors toml 1.x reports before the document parses, without the key's path).
    fn key_on_line(&self, at: usize) -> (String, String) {
        let line_start = self.text[..at].rfind('\n').map_or(0, |i| i + 1);
        let line = &self.text[line_start..];
        let name = line.split(['=', '\n']).next().unwrap_or("").trim().trim_matches('"').to_string();
        let table = self.text[..line_start]
            .lines()
            .rev()
            .find_map(|l| {
                l.trim().strip_prefix('[').map(|t| t.trim_start_matches('[').trim_end_matches(']').trim().to_string())
            })
            .unwrap_or_default();
        (table, name)
    }

    /// toml 1.x reports a duplicate key without naming it (the document does not parse, so
    /// the span index is empty): name the key and its table from the text.
    fn duplicate_key(&self, span: Range<usize>) -> DesignError {
        let (table, name) = self.key_on_line(span.start);
        let key = if table.is_empty() { name.clone() } else { format!("{table}.{name}") };
        let message = if table.is_empty() {
            format!("duplicate key `{name}`")
        } else {
            format!("duplicate key `{name}` in table `{table}`")
        };
        self.error_at(Some(span), &key, message, "written again here", Some("keep one of them".into()))
    }

    fn line_col(&self, offset: usize) -> (usize, usize) {
        let offset = offset.min(self.text.len());
        let before = &self.text[..offset];
        let line = before.matches('\n').count() + 1;
        let column = before.rsplit('\n').next().map(|l| l.chars().count()).unwrap_or(0) + 1;
        (line, column)
    }

    /// Spans of the value (or table) at `path` and of its key.
    fn lookup(&self, path: &[&str]) -> Option<(Span, Span)> {
        use toml_edit::{Item, Value};
        let doc = self.doc.as_ref()?;
        let mut table: &dyn toml_edit::TableLike = doc.as_table();
        let mut spans = (None, None);
        let mut i = 0;
        while i < path.len() {
            let key_span = table.key(path[i]).and_then(|k| k.span());
            let item = table.get(path[i])?;
            i += 1;
            let index = path.get(i).and_then(|s| s.parse::<usize>().ok());
            match (item, index) {
                (Item::ArrayOfTables(a), Some(n)) => {
                    let t = a.get(n)?;
                    i += 1;
                    spans = (t.span(), key_span);
                    table = t;
                }
                (Item::Value(Value::Array(a)), Some(n)) => return Some((a.get(n)?.span(), key_span)),
                (Item::Table(t), _) => {
                    spans = (t.span(), key_span);
                    table = t;
                }
                (Item::Value(Value::InlineTable(t)), _) => {
                    spans = (item.span(), key_span);
                    table = t;
                }
                _ if i == path.len() => return Some((item.span(), key_span)),
                _ => return None,
            }
        }
        Some(spans)
    }

    /// Span of the value at `path`, or of its key if the value has none.
    pub fn value_span(&self, path: &[&str]) -> Option<Range<usize>> {
        let (value, key) = self.lookup(path)?;
        value.or(key)
    }

    /// Span of the deepest existing ancestor of `path` (for a missing key: its table).
    fn nearest_span(&self, path: &[&str]) -> Option<Range<usize>> {
        (1..path.len()).rev().find_map(|n| self.value_span(&path[..n]))
    }

    /// The dotted key path whose key or value covers byte `offset`.
    pub fn key_path_at(&self, offset: usize) -> String {
        let Some(doc) = self.doc.as_ref() else { return String::new() };
        let mut path = Vec::new();
        walk(doc.as_table(), offset, &mut path);
        path.join(".")
    }
}

type Span = Option<Range<usize>>;

fn covers(span: Span, offset: usize) -> bool {
    span.is_some_and(|s| s.start <= offset && offset < s.end.max(s.start + 1))
}

fn walk(table: &dyn toml_edit::TableLike, offset: usize, path: &mut Vec<String>) -> bool {
    for (key, item) in table.iter() {
        let key_span = table.key(key).and_then(|k| k.span());
        path.push(key.to_string());
        match item {
            toml_edit::Item::Table(t) => {
                if walk(t, offset, path) || covers(t.span(), offset) || covers(key_span, offset) {
                    return true;
                }
            }
            toml_edit::Item::ArrayOfTables(a) => {
                for (i, t) in a.iter().enumerate() {
                    path.push(i.to_string());
                    if walk(t, offset, path) || covers(t.span(), offset) {
                        return true;
                    }
                    path.pop();
                }
            }
            toml_edit::Item::Value(toml_edit::Value::InlineTable(t)) => {
                if walk(t, offset, path) || covers(key_span.clone(), offset) || covers(item.span(), offset) {
                    return true;
                }
            }
            _ => {
                if covers(key_span, offset) || covers(item.span(), offset) {
                    return true;
                }
            }
        }
        path.pop();
    }
    false
}

/// `["feed", "channel", "0", "length_mm"]` → `feed.channel[0].length_mm`.
pub fn dotted(path: &[&str]) -> String {
    let mut out = String::new();
    for seg in path {
        if seg.parse::<usize>().is_ok() {
            out.push_str(&format!("[{seg}]"));
        } else {
            if !out.is_empty() {
                out.push('.');
            }
            out.push_str(seg);
        }
    }
    out
}

/// A number as an error shows it (`NaN`, `inf`, `-20`).
pub fn fmt_value(x: f64) -> String {
    if x.is_nan() {
        "NaN".into()
    } else if x != 0.0 && x.is_finite() && (x.abs() >= 1e6 || x.abs() < 1e-4) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// The candidate closest to `word`, if any is close enough to be a likely misspelling.
pub fn nearest<'a>(word: &str, candidates: impl IntoIterator<Item = &'a str>) -> Option<&'a str> {
    candidates
        .into_iter()
        .map(|c| (strsim::damerau_levenshtein(word, c), c.len().abs_diff(word.len()), c))
        .filter(|(d, _, c)| *d <= (c.len().max(word.len()) / 3).max(2))
        .min_by_key(|(d, len_diff, _)| (*d, *len_diff))
        .map(|(_, _, c)| c)
}

/// "did you mean" help for serde's unknown-field and unknown-variant messages, which list the
/// expected names in backticks after the word "expected".
fn suggestion(message: &str, found: Option<&str>) -> Option<String> {
    if !(message.starts_with("unknown field") || message.starts_with("unknown variant")) {
        return None;
    }
    let (head, expected) = message.split_once("expected")?;
    let word = head.split('`').nth(1).or(found)?.trim_matches('"');
    let names: Vec<&str> = expected.split('`').skip(1).step_by(2).collect();
    match nearest(word, names.iter().copied()) {
        Some(best) => Some(format!("did you mean `{best}`?")),
        None => Some(format!("expected one of: {}", names.join(", "))),
    }
}

/// serde names the Rust type it wanted (`expected struct StripSection`); a user wrote a TOML
/// file, so say "a table" instead.
fn user_words(message: String) -> String {
    match message.find("expected struct ") {
        Some(i) => format!("{}expected a table", &message[..i]),
        None => message,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn key_paths_and_spans() {
        let f = SourceFile::new("t.toml", "a = 1\n[strip]\nlength_mm = -2.0\n[[feed.channel]]\nlength_mm = 3\n".into());
        let span = f.value_span(&["strip", "length_mm"]).unwrap();
        assert_eq!(&f.text[span.clone()], "-2.0");
        assert_eq!(f.key_path_at(span.start), "strip.length_mm");
        let span = f.value_span(&["feed", "channel", "0", "length_mm"]).unwrap();
        assert_eq!(&f.text[span.clone()], "3");
        assert_eq!(f.line_col(span.start), (5, 13));
        assert_eq!(dotted(&["feed", "channel", "0", "length_mm"]), "feed.channel[0].length_mm");
    }

    #[test]
    fn suggests_nearest_name() {
        let m = "unknown field `lenght_mm`, expected `length_mm` or `width_mm`";
        assert_eq!(suggestion(m, None).as_deref(), Some("did you mean `length_mm`?"));
        assert_eq!(nearest("whatman-14", ["whatman-41", "chr-1"]), Some("whatman-41"));
        assert_eq!(nearest("zzzzzzzz", ["whatman-41", "chr-1"]), None);
    }
}

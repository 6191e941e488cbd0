use std::path::Path;

use proptest::prelude::*;

use super::*;
use crate::sweep::metrics::Metric;

fn cols() -> Columns {
    Columns::for_keys(["strip.length_mm", "paper.grade"])
}

#[test]
fn whole_numbers_are_their_decimal_digits() {
    for n in [0u64, 7, 10, 99, 100, 1234567, u64::MAX] {
        let mut out = b"x".to_vec();
        put_whole(&mut out, n);
        assert_eq!(out, format!("x{n}").into_bytes());
    }
}

/// The texts of a line's fields, and the line with field `swap` replaced by "7".
fn split(format: FileFormat, line: &str, swap: usize) -> (Vec<String>, String) {
    let mut s = Splitter::new(format);
    let record = s.fields(line).unwrap();
    let texts = (0..record.len()).map(|i| record.text(i).into_owned()).collect();
    let mut out = Vec::new();
    record.with_field(swap, "7", &mut out);
    (texts, String::from_utf8(out).unwrap())
}

#[test]
fn csv_fields_and_quotes() {
    let (texts, swapped) = split(FileFormat::Csv, "a,\"b,c\",,\"d\"\"e\",", 2);
    assert_eq!(texts, ["a", "b,c", "", "d\"e", ""]);
    assert_eq!(swapped, "a,\"b,c\",7,\"d\"\"e\",");
    assert_eq!(split(FileFormat::Csv, "x", 0).0, ["x"]);
    // A line break inside an unquoted field is not part of one row.
    assert!(Splitter::new(FileFormat::Csv).names("a\rb,c").is_err());
}

#[test]
fn json_fields() {
    let line = r#"{"a":1.5,"b":"x\"y","c":null, "d":true}"#;
    let names = Splitter::new(FileFormat::Jsonl).names(line).unwrap();
    assert_eq!(names, ["a", "b", "c", "d"]);
    let (texts, swapped) = split(FileFormat::Jsonl, line, 2);
    assert_eq!(texts, ["1.5", "x\"y", "", "true"]);
    assert_eq!(swapped, r#"{"a":1.5,"b":"x\"y","c":7, "d":true}"#);
    for bad in [r#"{"a":[1]}"#, r#"{"a":1"#, "[1]", r#"{"a":1} x"#] {
        assert!(Splitter::new(FileFormat::Jsonl).names(bad).is_err(), "{bad}");
    }
}

#[test]
fn locating_the_rank_field() {
    let line = "abc,17,\"x,\"\"y\",,5";
    let mut s = Splitter::new(FileFormat::Csv);
    assert_eq!(s.locate(line, 3), Ok((17, 15, 15)));
    assert_eq!(s.locate(line, 2).map(|(c, a, b)| (c, &line[a..b])), Ok((17, "x,\"\"y")));
    assert!(s.locate(line, 9).is_err());
    let json = r#"{"case_id":"x","case_index":4,"pareto_rank":null,"a":1}"#;
    let (c, a, b) = Splitter::new(FileFormat::Jsonl).locate(json, 2).unwrap();
    assert_eq!((c, &json[a..b]), (4, "null"));
}

/// A field's text, with the characters CSV and JSON quote or escape (a quoted line break
/// splits one string here; in a file, the writers keep each row on one line).
fn field_text() -> impl Strategy<Value = String> {
    proptest::string::string_regex("[a-z0-9 ,;\"\\\\é\t\r\n.-]{0,12}").unwrap()
}

proptest! {
    /// Reading a row back gives the texts it was written with, in both formats, and the rank
    /// field located in the written line is the one written there.
    #[test]
    fn rows_read_back_as_written(texts in proptest::collection::vec(field_text(), 3..12), at in 0usize..3) {
        let (mut csv, mut json) = (Vec::new(), b"{".to_vec());
        for (i, t) in texts.iter().enumerate() {
            if i > 0 {
                csv.push(b',');
                json.push(b',');
            }
            put_csv_text(&mut csv, t);
            put_json_text(&mut json, &format!("k{i}"));
            json.push(b':');
            put_json_text(&mut json, t);
        }
        json.push(b'}');
        let csv = String::from_utf8(csv).unwrap();
        let json = String::from_utf8(json).unwrap();
        prop_assert_eq!(&Splitter::new(FileFormat::Csv).names(&csv).unwrap(), &texts);
        let mut s = Splitter::new(FileFormat::Jsonl);
        let r = s.fields(&json).unwrap();
        let read: Vec<String> = (0..texts.len()).map(|i| r.text(i).into_owned()).collect();
        prop_assert_eq!(&read, &texts);
        let mut row = format!("id,{at}");
        for t in &texts {
            row.push(',');
            push_csv_text(&mut row, t);
        }
        let (case, a, b) = Splitter::new(FileFormat::Csv).locate(&row, 2 + at).unwrap();
        let mut expect = String::new();
        push_csv_text(&mut expect, &texts[at]);
        let inner = expect.strip_prefix('"').and_then(|e| e.strip_suffix('"')).unwrap_or(&expect);
        prop_assert_eq!((case, &row[a..b]), (at as u64, inner));
    }
}

#[test]
fn columns_round_trip() {
    let c = cols();
    assert_eq!(Columns::from_names(c.names.clone()).unwrap(), c);
    assert_eq!(c.keys(), ["strip.length_mm", "paper.grade"]);
    assert_eq!(c.names[c.metric(Metric::ActuationTimeS)], "actuation_time_s");
    assert_eq!(c.names[c.tail("wall_time_s")], "wall_time_s");
    let mut bad = c.names.clone();
    bad.swap(4, 5);
    assert!(Columns::from_names(bad).is_err());
    // A file written before `midplane_travel_max_mm` (its `tip_travel_max_mm` is the
    // mid-plane's) is refused with the reason, not misread by one column.
    let mut old = c.names.clone();
    old.retain(|n| n != "midplane_travel_max_mm");
    let e = Columns::from_names(old).unwrap_err().to_string();
    assert!(e.contains("older bmac") && e.contains("midplane_travel_max_mm"), "{e}");
    assert_eq!(c.names[c.metric(Metric::MidplaneTravelMaxMm) + 1], "closes");
}

#[test]
fn case_sets() {
    let mut s = CaseSet::new(130);
    assert!(s.insert(0) && s.insert(129) && !s.insert(129));
    assert!(s.contains(129) && !s.contains(64) && !s.contains(1000));
    assert_eq!(s.count(), 2);
}

#[test]
fn runs_split_where_the_order_falls() {
    let mut t = RunTracker::new(Path::new("x"));
    for (case, start) in [(0, 10), (2, 20), (2, 30), (1, 40), (5, 50)] {
        t.row(case, start, start + 10);
    }
    let runs = t.finish();
    assert_eq!(runs.iter().map(|r| (r.start, r.end)).collect::<Vec<_>>(), [(10, 40), (40, 60)]);
}

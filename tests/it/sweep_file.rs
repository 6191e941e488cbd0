//! Sweep files (issue 13): the good ones parse, and every bad one in the battery is an error
//! that names the file, line, column and key, with the rule and the value found.

use std::collections::BTreeSet;
use std::path::PathBuf;

use bmac::design::apply::KeyError;
use bmac::design::error::Located;
use bmac::design::{rules, Catalog, DesignError, SourceFile};
use bmac::sweep::{self, Domain, KeyCatalog, ParamValue, Sampler, SelectRule, Sweep};

const GOOD: &str = r#"schema_version = 1
base = "seed-bmac.toml"
sampler = "grid"
seed = 1

[[vary]]
key = "strip.length_mm"
values = [10.0, 15.0, 20.0]

[[vary]]
key = "feed.channel[0].length_mm"
linspace = [1.0, 40.0, 40]

[target]
actuation_time_s = 120.0
window_s = 10.0

[[objective]]
metric = "actuation_error_s"
sense = "min"
[[objective]]
metric = "uptake_ul"
sense = "min"

[[constraint]]
metric = "margin_mm"
min = 0.5

[select]
rule = "lexicographic"
"#;

fn parse(text: &str) -> Result<Sweep, DesignError> {
    sweep::parse(&SourceFile::new("sweep.toml", text.to_string()))
}

fn located(e: &DesignError) -> &Located {
    match e {
        DesignError::Invalid(l) => l,
        other => panic!("not a located error: {other}"),
    }
}

/// `GOOD` with `from` (which must occur once) replaced by `to`.
fn edit(from: &str, to: &str) -> String {
    assert_eq!(GOOD.matches(from).count(), 1, "`{from}` must occur once");
    GOOD.replacen(from, to, 1)
}

/// 1-based line and column of the single occurrence of `needle` in `text`.
fn pos(text: &str, needle: &str) -> (usize, usize) {
    assert_eq!(text.matches(needle).count(), 1, "`{needle}` must occur once in the text");
    let at = text.find(needle).unwrap();
    let before = &text[..at];
    (before.matches('\n').count() + 1, before.rsplit('\n').next().unwrap().chars().count() + 1)
}

/// Assert that `text` fails at `(line, column)` with a message containing every `words`,
/// and that the printed error names the place.
fn assert_bad(text: &str, at: (usize, usize), key: &str, words: &[&str]) -> String {
    let e = parse(text).expect_err("a bad sweep parsed");
    check_error(&e, at, key, words)
}

fn check_error(e: &DesignError, at: (usize, usize), key: &str, words: &[&str]) -> String {
    let l = located(e);
    let shown = format!("{e}\n{}", l.help_text());
    assert_eq!((l.line, l.column), at, "wrong place for: {shown}");
    assert_eq!(l.file, "sweep.toml");
    assert!(l.key.contains(key), "key `{}` is not `{key}`: {shown}", l.key);
    for w in words {
        assert!(shown.contains(w), "`{w}` missing from: {shown}");
    }
    assert!(e.to_string().starts_with(&format!("sweep.toml:{}:{}: ", at.0, at.1)), "{e}");
    shown
}

trait Help {
    fn help_text(&self) -> String;
}

impl Help for Located {
    fn help_text(&self) -> String {
        use miette::Diagnostic;
        self.help().map(|h| h.to_string()).unwrap_or_default()
    }
}

#[test]
fn the_issue_example_parses() {
    let s = parse(GOOD).unwrap();
    assert_eq!(s.schema_version, 1);
    assert_eq!(s.base, "seed-bmac.toml");
    assert_eq!(s.sampler, Sampler::Grid);
    assert_eq!(s.seed, 1);
    assert_eq!(s.keys().collect::<Vec<_>>(), ["strip.length_mm", "feed.channel[0].length_mm"]);
    assert_eq!(
        s.params[0].domain,
        Domain::Values(vec![ParamValue::Number(10.0), ParamValue::Number(15.0), ParamValue::Number(20.0)])
    );
    assert_eq!(s.params[1].domain, Domain::Linspace { start: 1.0, stop: 40.0, count: 40 });
    assert_eq!(s.params[1].key_path(), ["feed", "channel", "0", "length_mm"]);
    assert_eq!(s.target.unwrap().actuation_time_s, 120.0);
    assert_eq!(s.objectives.len(), 2);
    assert_eq!(s.constraints[0].min, Some(0.5));
    assert_eq!(s.select, SelectRule::Lexicographic);
    assert_eq!(s.plan().unwrap().len(), 120);
    assert_eq!(s.base_path(std::path::Path::new("designs/s.toml")), PathBuf::from("designs/seed-bmac.toml"));
}

#[test]
fn names_and_samplers_parse() {
    let text = r#"schema_version = 1
base = "b.toml"
sampler = "sobol"
samples = 64
seed = 7
[[vary]]
key = "paper.grade"
values = ["whatman-41", "whatman-1"]
[[vary]]
key = "feed.channel[00].length_mm"
range = [1.0, 100.0]
scale = "log"
[[objective]]
metric = "tip_travel_max_mm"
sense = "max"
[[objective]]
metric = "strip_area_mm2"
sense = "min"
[select]
rule = "weighted"
weights = [1, 0.5]
"#;
    let s = parse(text).unwrap();
    assert_eq!(s.sampler, Sampler::Sobol);
    assert_eq!(s.samples, Some(64));
    assert!(s.params[0].is_name());
    assert_eq!(s.params[1].key, "feed.channel[0].length_mm");
    assert_eq!(s.params[1].domain, Domain::Range { lo: 1.0, hi: 100.0, scale: sweep::Scale::Log });
    assert_eq!(s.select, SelectRule::Weighted(vec![1.0, 0.5]));
    assert!(s.target.is_none());
    assert_eq!(s.plan().unwrap().len(), 64);
}

// ---- the battery -------------------------------------------------------------------------

#[test]
fn unknown_key_suggests_the_nearest() {
    let text = edit("sampler = \"grid\"", "sampeler = \"grid\"");
    assert_bad(&text, (3, 1), "sampeler", &["unknown key `sampeler`", "did you mean `sampler`?"]);
    let text = edit("values = [10.0", "valeus = [10.0");
    assert_bad(&text, pos(&text, "valeus"), "valeus", &["unknown key `valeus`", "did you mean `values`?"]);
    let text = edit("window_s", "windows_s");
    assert_bad(&text, (16, 1), "windows_s", &["did you mean `window_s`?"]);
}

#[test]
fn empty_ranges() {
    let text = edit("values = [10.0, 15.0, 20.0]", "values = []");
    assert_bad(&text, (8, 10), "vary[0].values", &["empty range", "`strip.length_mm`"]);
    let text = edit("[1.0, 40.0, 40]", "[40.0, 40.0, 40]");
    assert_bad(&text, (12, 19), "vary[1].linspace[1]", &["empty range", "both 40"]);
    let text = edit("sampler = \"grid\"", "sampler = \"lhs\"\nsamples = 10")
        .replace("linspace = [1.0, 40.0, 40]", "range = [5.0, 5.0]");
    assert_bad(&text, pos(&text, "5.0]"), "vary[1].range[1]", &["empty range", "lo must be less than hi", "[5, 5]"]);
    let text = text.replace("[5.0, 5.0]", "[6.0, 5.0]");
    assert_bad(&text, pos(&text, "5.0]"), "vary[1].range[1]", &["lo must be less than hi", "[6, 5]"]);
}

#[test]
fn count_zero() {
    let text = edit("[1.0, 40.0, 40]", "[1.0, 40.0, 0]");
    let shown = assert_bad(&text, (12, 24), "vary[1].linspace[2]", &["count must be at least 1, but is 0"]);
    assert!(shown.contains("number of values"), "{shown}");
    let text = edit("seed = 1", "seed = 1\nsamples = 0").replace("\"grid\"", "\"lhs\"");
    assert_bad(&text, (5, 11), "samples", &["must be at least 1, but is 0"]);
    let text = edit("[1.0, 40.0, 40]", "[1.0, 40.0, -3]");
    assert_bad(&text, (12, 24), "vary[1].linspace[2]", &["at least 1, but is -3"]);
}

#[test]
fn log_range_through_or_at_zero() {
    let text = edit("linspace = [1.0, 40.0, 40]", "logspace = [0.0, 40.0, 5]");
    assert_bad(&text, (12, 13), "vary[1].logspace[0]", &["log range must not reach or cross zero", "from 0 to 40"]);
    let text = edit("linspace = [1.0, 40.0, 40]", "logspace = [-1.0, 40.0, 5]");
    assert_bad(&text, (12, 19), "vary[1].logspace[1]", &["must not reach or cross zero", "from -1 to 40"]);
    let lhs = edit("sampler = \"grid\"", "sampler = \"lhs\"\nsamples = 8");
    let text = lhs.replace("linspace = [1.0, 40.0, 40]", "range = [-1.0, 10.0]\nscale = \"log\"");
    assert_bad(&text, (13, 10), "vary[1].range[0]", &["must not reach or cross zero", "range = [-1, 10]"]);
    let text = lhs.replace("linspace = [1.0, 40.0, 40]", "range = [0.0, 10.0]\nscale = \"log\"");
    assert_bad(&text, (13, 10), "vary[1].range[0]", &["must not reach or cross zero", "[0, 10]"]);
    let text = lhs.replace("linspace = [1.0, 40.0, 40]", "range = [-10.0, 0.0]\nscale = \"log\"");
    assert_bad(&text, (13, 17), "vary[1].range[1]", &["must not reach or cross zero", "[-10, 0]"]);
    // Both ends negative is a log range that never meets zero.
    let text = lhs.replace("linspace = [1.0, 40.0, 40]", "range = [-10.0, -1.0]\nscale = \"log\"");
    parse(&text).unwrap();
}

#[test]
fn unknown_sampler_suggests_the_nearest() {
    let text = edit("\"grid\"", "\"sobel\"");
    assert_bad(&text, (3, 11), "sampler", &["unknown variant `sobel`", "did you mean `sobol`?"]);
    let text = edit("\"grid\"", "\"montecarlo\"");
    assert_bad(&text, (3, 11), "sampler", &["expected one of", "grid", "lhs", "sobol"]);
}

#[test]
fn wrong_types() {
    let text = edit("seed = 1", "seed = \"1\"");
    assert_bad(&text, (4, 8), "seed", &["invalid type"]);
    let text = edit("seed = 1", "seed = -1");
    assert_bad(&text, (4, 8), "seed", &["invalid value"]);
    let text = edit("values = [10.0, 15.0, 20.0]", "values = 10.0");
    assert_bad(&text, (8, 10), "values", &["invalid type", "expected a sequence"]);
    let text = edit("[1.0, 40.0, 40]", "[1.0, \"40\", 40]");
    assert_bad(&text, (12, 18), "vary[1].linspace[1]", &["stop must be a number, but is the name \"40\""]);
    let text = edit("[1.0, 40.0, 40]", "[1.0, 40.0, 40.5]");
    assert_bad(&text, (12, 24), "vary[1].linspace[2]", &["count must be a whole number, but is the number 40.5"]);
    let text = edit("key = \"strip.length_mm\"", "key = 5");
    assert_bad(&text, (7, 7), "key", &["invalid type"]);
    let text = edit("min = 0.5", "min = \"0.5\"");
    assert_bad(&text, (27, 7), "min", &["invalid type"]);
    let text = edit("15.0", "true");
    assert_bad(&text, (8, 17), "vary[0].values[1]", &["must be a number or a name", "the boolean true"]);
    let text = edit("15.0", "nan");
    assert_bad(&text, (8, 17), "vary[0].values[1]", &["must be a finite number, but is NaN"]);
    let text = edit("[1.0, 40.0, 40]", "[1.0, 40.0]");
    assert_bad(&text, (12, 12), "vary[1].linspace", &["takes [start, stop, count], but has 2 element(s)"]);
}

#[test]
fn stochastic_sampler_needs_samples() {
    let text = edit("\"grid\"", "\"lhs\"").replace("linspace = [1.0, 40.0, 40]", "range = [1.0, 40.0]");
    assert_bad(&text, (3, 11), "sampler", &["the lhs sampler needs `samples`"]);
    let text = edit("seed = 1", "seed = 1\nsamples = 5");
    assert_bad(&text, (5, 11), "samples", &["`samples` is for the lhs and sobol samplers"]);
    let text =
        edit("\"grid\"", "\"sobol\"\nsamples = 70000").replace("linspace = [1.0, 40.0, 40]", "range = [1.0, 4.0]");
    assert_bad(&text, (4, 11), "samples", &["at most 65536"]);
}

#[test]
fn domains_must_suit_the_sampler() {
    let text = edit("linspace = [1.0, 40.0, 40]", "range = [1.0, 40.0]");
    assert_bad(&text, (12, 9), "vary[1].range", &["`range` is for the lhs and sobol samplers"]);
    let text = edit("\"grid\"", "\"lhs\"\nsamples = 9");
    assert_bad(&text, (13, 12), "vary[1].linspace", &["`linspace` is a grid axis", "range = [lo, hi]"]);
    let text = edit("linspace = [1.0, 40.0, 40]", "linspace = [1.0, 40.0, 40]\nscale = \"log\"");
    assert_bad(&text, (13, 9), "vary[1].scale", &["`scale` applies to `range` only", "logspace"]);
}

#[test]
fn more_than_one_domain() {
    let text = edit("values = [10.0, 15.0, 20.0]", "values = [10.0, 15.0, 20.0]\nlinspace = [1.0, 2.0, 2]");
    assert_bad(&text, (9, 12), "vary[0].linspace", &["`values` and `linspace` are both given", "exactly one"]);
    let text = edit("values = [10.0, 15.0, 20.0]", "");
    assert_bad(&text, (6, 1), "vary[0]", &["`strip.length_mm` has no values"]);
}

#[test]
fn values_must_not_mix_numbers_and_names() {
    let text = edit("[10.0, 15.0, 20.0]", "[10.0, \"long\", 20.0]");
    assert_bad(&text, (8, 17), "vary[0].values[1]", &["values mix numbers and names", "the name \"long\""]);
    let text = edit("[10.0, 15.0, 20.0]", "[10.0, 15.0, 10]");
    assert_bad(&text, (8, 23), "vary[0].values[2]", &["duplicate value", "repeats values[0]"]);
}

#[test]
fn names_take_string_values_only() {
    let grade = "\n[[vary]]\nkey = \"paper.grade\"\nvalues = [1]\n";
    let text = edit("\n[target]", &format!("{grade}\n[target]"));
    assert_bad(&text, pos(&text, "1]"), "vary[2].values[0]", &["`paper.grade` takes names", "the number 1"]);
    let text = edit("\n[target]", "\n[[vary]]\nkey = \"feed.side\"\nlinspace = [0, 1, 2]\n\n[target]");
    assert_bad(&text, pos(&text, "[0, 1, 2]"), "vary[2].linspace", &["`feed.side` takes names"]);
    let text = edit("[10.0, 15.0, 20.0]", "[\"ten\"]");
    assert_bad(&text, (8, 11), "vary[0].values[0]", &["`strip.length_mm` takes numbers", "the name \"ten\""]);
}

#[test]
fn duplicate_and_malformed_keys() {
    let text = edit("\"feed.channel[0].length_mm\"", "\"strip.length_mm\"");
    assert_bad(&text, (11, 7), "vary[1].key", &["duplicate key `strip.length_mm`", "line 7"]);
    let text = edit("\"feed.channel[0].length_mm\"", "\"feed.channel[zero].length_mm\"");
    assert_bad(&text, (11, 7), "vary[1].key", &["is not a dotted design key"]);
}

#[test]
fn unknown_metric_suggests_the_nearest() {
    let text = edit("\"uptake_ul\"", "\"uptake_uL\"");
    assert_bad(&text, (22, 10), "objective", &["unknown variant `uptake_uL`", "did you mean `uptake_ul`?"]);
    let text = edit("\"margin_mm\"", "\"margin\"");
    assert_bad(&text, (26, 10), "constraint", &["did you mean `margin_mm`?"]);
    // Without a [target] in the sweep, the base design's would do; the template has none.
    let text = edit("[target]\nactuation_time_s = 120.0\nwindow_s = 10.0\n", "");
    let e = validate(&text).expect_err("no target anywhere");
    check_error(&e, (16, 10), "objective[0].metric", &["neither the sweep nor its base design has a [target]"]);
    let text = edit("metric = \"uptake_ul\"", "metric = \"actuation_error_s\"");
    assert_bad(&text, (22, 10), "objective[1].metric", &["duplicate objective `actuation_error_s`", "line 19"]);
}

#[test]
fn constraints_need_a_bound() {
    let text = edit("min = 0.5", "min = 0.5\nmax = 0.4");
    assert_bad(&text, (28, 7), "constraint[0].max", &["min must not exceed max", "min = 0.5, max = 0.4"]);
    let text = edit("min = 0.5\n", "");
    assert_bad(&text, (25, 1), "constraint[0]", &["neither `min` nor `max`"]);
}

#[test]
fn weights_must_match_objectives() {
    let text = edit("rule = \"lexicographic\"", "rule = \"weighted\"\nweights = [1.0]");
    assert_bad(&text, (31, 11), "select.weights", &["2 objective(s), but 1 weight(s)"]);
    let text = edit("rule = \"lexicographic\"", "rule = \"weighted\"");
    assert_bad(&text, (30, 8), "select.rule", &["needs `weights`", "weights = [1.0, 1.0]"]);
    let text = edit("rule = \"lexicographic\"", "rule = \"weighted\"\nweights = [1.0, -2.0]");
    assert_bad(&text, (31, 17), "select.weights[1]", &["weights[1] must be zero or positive", "-2"]);
    let text = edit("rule = \"lexicographic\"", "rule = \"knee\"\nweights = [1.0, 2.0]");
    assert_bad(&text, (31, 11), "select.weights", &["used by rule `weighted` only", "`knee`"]);
    let text = edit("\"lexicographic\"", "\"kne\"");
    assert_bad(&text, (30, 8), "select.rule", &["did you mean `knee`?"]);
}

#[test]
fn plan_size_limit() {
    let text = edit("[1.0, 40.0, 40]", "[1.0, 40.0, 40000000]");
    assert_bad(&text, (3, 11), "sampler", &["the grid has 3 × 40000000 = 120000000 cases", "limit of 100000000"]);
}

#[test]
fn schema_version() {
    let text = edit("schema_version = 1", "schema_version = 2");
    assert_bad(&text, (1, 18), "schema_version", &["unsupported schema version 2"]);
}

#[test]
fn toml_syntax_error() {
    let text = edit("[target]", "[target");
    assert_bad(&text, (14, 8), "", &["unclosed table"]);
}

// ---- validation against the base design ----------------------------------------------------

/// A tiny [`KeyCatalog`]: the keys written in a base design file, numbers checked by the
/// design's length rule (zero allowed for channel lengths), names against the built-in catalog.
struct BaseKeys {
    keys: BTreeSet<String>,
    catalog: Catalog,
}

impl BaseKeys {
    fn of(design: &str) -> BaseKeys {
        fn walk(t: &toml::Table, prefix: &str, out: &mut BTreeSet<String>) {
            for (k, v) in t {
                let key = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
                match v {
                    toml::Value::Table(t) => walk(t, &key, out),
                    toml::Value::Array(a) if a.iter().all(|x| x.is_table()) => {
                        for (i, x) in a.iter().enumerate() {
                            walk(x.as_table().unwrap(), &format!("{key}[{i}]"), out);
                        }
                    }
                    _ => {
                        out.insert(key);
                    }
                }
            }
        }
        let mut keys = BTreeSet::new();
        walk(&design.parse::<toml::Table>().unwrap(), "", &mut keys);
        BaseKeys { keys, catalog: Catalog::builtin() }
    }
}

impl KeyCatalog for BaseKeys {
    fn knows(&self, key: &str) -> bool {
        self.keys.contains(key)
    }

    fn check(&self, key: &str, value: &ParamValue) -> Result<(), KeyError> {
        match value {
            ParamValue::Number(x) => {
                let rule = if key.starts_with("feed.channel[") && key.ends_with(".length_mm") {
                    rules::NON_NEGATIVE
                } else if key.ends_with("_mm") {
                    rules::LENGTH_MM
                } else {
                    rules::FINITE
                };
                if rule.accepts(*x) {
                    Ok(())
                } else {
                    Err(KeyError::Rule(rule.message(*x)))
                }
            }
            ParamValue::Name(n) if key.ends_with("grade") && !self.catalog.paper.contains_key(n) => {
                Err(KeyError::NotInCatalog { section: "paper".into(), name: n.clone() })
            }
            ParamValue::Name(_) => Ok(()),
        }
    }

    fn keys(&self) -> Vec<String> {
        self.keys.iter().cloned().collect()
    }
}

fn root(path: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(path)
}

fn base_keys(path: &str) -> BaseKeys {
    BaseKeys::of(&std::fs::read_to_string(root(path)).unwrap())
}

/// `GOOD` validated against the delay-channel template (two channels).
fn validate(text: &str) -> Result<(), DesignError> {
    let file = SourceFile::new("sweep.toml", text.to_string());
    let s = sweep::parse(&file)?;
    sweep::validate(&s, &file, &base_keys("templates/delay-channel.toml"))
}

#[test]
fn good_sweep_validates() {
    validate(GOOD).unwrap();
    let e = validate(&edit("[1.0, 40.0, 40]", "[0.0, 40.0, 41]"));
    assert!(e.is_ok(), "a channel of zero length is valid: {e:?}");
}

#[test]
fn key_missing_in_the_base() {
    let text = edit("feed.channel[0]", "feed.channel[3]");
    let e = validate(&text).unwrap_err();
    check_error(&e, (11, 7), "vary[1].key", &["the base design has no key `feed.channel[3].length_mm`"]);
    let text = edit("strip.length_mm", "strip.lenght_mm");
    let e = validate(&text).unwrap_err();
    check_error(&e, (7, 7), "vary[0].key", &["no key `strip.lenght_mm`", "did you mean `strip.length_mm`?"]);
}

#[test]
fn value_out_of_its_physical_range() {
    let text = edit("[10.0, 15.0, 20.0]", "[10.0, -15.0, 20.0]");
    let e = validate(&text).unwrap_err();
    check_error(&e, (8, 17), "vary[0].values[1]", &["values[1] of `strip.length_mm`", "must be positive", "-15"]);
    let text = edit("[1.0, 40.0, 40]", "[-1.0, 40.0, 40]");
    let e = validate(&text).unwrap_err();
    check_error(&e, (12, 13), "vary[1].linspace[0]", &["start of `feed.channel[0].length_mm`", "-1"]);
    let text =
        edit("\n[target]", "\n[[vary]]\nkey = \"paper.grade\"\nvalues = [\"whatman-41\", \"whatman-14\"]\n\n[target]");
    let e = validate(&text).unwrap_err();
    check_error(&e, pos(&text, "\"whatman-14\""), "vary[2].values[1]", &["unknown paper entry `whatman-14`"]);
}

#[test]
fn shipped_sweeps_parse_and_validate() {
    for (sweep_path, base, cases) in [
        ("templates/sweep.toml", "templates/delay-channel.toml", 41 * 3),
        ("designs/sweep-delay-channel.toml", "designs/assay-valve-b-substrate.toml", 41 * 4),
    ] {
        let (s, file) = sweep::load(&root(sweep_path)).unwrap_or_else(|e| panic!("{sweep_path}: {e}"));
        sweep::validate(&s, &file, &base_keys(base)).unwrap_or_else(|e| panic!("{sweep_path}: {e}"));
        assert_eq!(s.plan().unwrap().len(), cases, "{sweep_path}");
        assert_eq!(s.objectives.len(), 2);
        assert_eq!(s.constraints.len(), 1);
    }
    // The example's base is beside it.
    let (s, _) = sweep::load(&root("designs/sweep-delay-channel.toml")).unwrap();
    assert!(s.base_path(&root("designs/sweep-delay-channel.toml")).exists());
    assert_eq!(s.select, SelectRule::Knee);
}

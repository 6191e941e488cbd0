//! Sweep plans (issue 13): grid order and size, Latin-hypercube stratification, Sobol points
//! equal to `sobol_burley`'s, log mapping, random access to cases, and stable case ids.

use bmac::design::SourceFile;
use bmac::sweep::sample::map_range;
use bmac::sweep::{self, case_id, ParamValue, Plan, Scale, Sweep};

fn sweep_of(head: &str, vary: &str) -> Sweep {
    let text = format!("schema_version = 1\nbase = \"b.toml\"\n{head}\n{vary}");
    sweep::parse(&SourceFile::new("s.toml", text)).unwrap_or_else(|e| panic!("{e}"))
}

fn num(v: &ParamValue) -> f64 {
    v.as_f64().expect("a number")
}

const GRID3: &str = r#"
[[vary]]
key = "strip.length_mm"
values = [10.0, 15.0]
[[vary]]
key = "paper.grade"
values = ["whatman-41", "whatman-1", "chr-1"]
[[vary]]
key = "feed.channel[0].length_mm"
linspace = [0.0, 30.0, 4]
"#;

#[test]
fn grid_is_the_full_factorial_last_key_fastest() {
    let plan = sweep_of("sampler = \"grid\"", GRID3).plan().unwrap();
    assert_eq!(plan.len(), 2 * 3 * 4);
    assert_eq!(plan.keys().collect::<Vec<_>>(), ["strip.length_mm", "paper.grade", "feed.channel[0].length_mm"]);
    let cases: Vec<(f64, String, f64)> = plan
        .cases()
        .map(|c| (num(&c.values[0]), c.values[1].as_name().unwrap().to_string(), num(&c.values[2])))
        .collect();
    let mut expected = Vec::new();
    for l in [10.0, 15.0] {
        for g in ["whatman-41", "whatman-1", "chr-1"] {
            for ch in [0.0, 10.0, 20.0, 30.0] {
                expected.push((l, g.to_string(), ch));
            }
        }
    }
    assert_eq!(cases, expected);
    assert_eq!(plan.case(5).index, 5);
    assert_eq!(plan.case(5), plan.cases().nth(5).unwrap());
}

#[test]
fn grid_limit_is_stated() {
    let s = sweep_of("", GRID3);
    let e = Plan::with_limit(&s, 23).unwrap_err();
    assert_eq!(e.to_string(), "the grid has 2 × 3 × 4 = 24 cases, more than the limit of 23");
    assert_eq!(Plan::with_limit(&s, 24).unwrap().len(), 24);
}

#[test]
#[should_panic(expected = "case 24 of a plan of 24 cases")]
fn cases_past_the_end_panic() {
    sweep_of("", GRID3).plan().unwrap().case(24);
}

#[test]
fn logspace_grid() {
    let plan = sweep_of("", "[[vary]]\nkey = \"solver.damping_ratio\"\nlogspace = [0.001, 0.1, 3]\n").plan().unwrap();
    let v: Vec<f64> = plan.cases().map(|c| num(&c.values[0])).collect();
    assert_eq!(v[0], 0.001);
    assert!((v[1] - 0.01).abs() < 1e-15, "{v:?}");
    assert_eq!(v[2], 0.1);
}

fn lhs(n: u64, seed: u32) -> Plan {
    let vary = r#"
[[vary]]
key = "strip.length_mm"
range = [2.0, 7.0]
[[vary]]
key = "paper.washburn_mm2_per_s"
range = [1.0, 100.0]
scale = "log"
[[vary]]
key = "valve.gap_mm"
range = [-1.0, 1.0]
"#;
    sweep_of(&format!("sampler = \"lhs\"\nsamples = {n}\nseed = {seed}"), vary).plan().unwrap()
}

#[test]
fn lhs_hits_every_stratum_once_per_dimension() {
    for n in [1u64, 2, 3, 10, 97, 1000, 4099] {
        let plan = lhs(n, 42);
        assert_eq!(plan.len(), n);
        for d in 0..3 {
            let mut hit = vec![0u32; n as usize];
            for k in 0..n {
                let u = plan.unit(k, d).unwrap();
                assert!((0.0..1.0).contains(&u));
                hit[(u * n as f64).floor() as usize] += 1;
            }
            assert!(hit.iter().all(|&h| h == 1), "n {n} dimension {d}: strata hit {hit:?}");
        }
    }
}

#[test]
fn lhs_maps_ranges_and_is_seeded() {
    let n = 1000;
    let plan = lhs(n, 42);
    let cases: Vec<Vec<f64>> = plan.cases().map(|c| c.values.iter().map(num).collect()).collect();
    for c in &cases {
        assert!((2.0..7.0).contains(&c[0]) && (1.0..100.0).contains(&c[1]) && (-1.0..1.0).contains(&c[2]));
    }
    // Linear: one case per stratum of width 5/n; log: half the cases below the geometric mean.
    let mut strata: Vec<u64> = cases.iter().map(|c| ((c[0] - 2.0) / 5.0 * n as f64) as u64).collect();
    strata.sort_unstable();
    assert_eq!(strata, (0..n).collect::<Vec<_>>());
    assert_eq!(cases.iter().filter(|c| c[1] < 10.0).count(), 500);
    // Random access: case k alone, in any order, equals case k of the whole list.
    for k in (0..n).rev().step_by(37) {
        assert_eq!(plan.case(k).values.iter().map(num).collect::<Vec<_>>(), cases[k as usize]);
    }
    // The same seed gives the same plan; another seed another one.
    assert_eq!(lhs(n, 42).case(17), plan.case(17));
    assert_ne!(lhs(n, 43).case(17), plan.case(17));
    // Dimensions are not copies of each other.
    assert_ne!(plan.unit(3, 0), plan.unit(3, 2));
}

#[test]
fn lhs_shards_cover_the_plan() {
    let plan = lhs(103, 1);
    let mut all: Vec<u64> = (0..3).flat_map(|i| plan.shard(i, 3).collect::<Vec<_>>()).collect();
    all.sort_unstable();
    assert_eq!(all, (0..103).collect::<Vec<_>>());
    assert_eq!(plan.shard(1, 3).take(3).collect::<Vec<_>>(), [1, 4, 7]);
}

#[test]
fn sobol_points_are_sobol_burleys() {
    let vary = r#"
[[vary]]
key = "strip.length_mm"
range = [10.0, 20.0]
[[vary]]
key = "paper.washburn_mm2_per_s"
range = [1.0, 100.0]
scale = "log"
[[vary]]
key = "paper.grade"
values = ["a", "b", "c"]
"#;
    let seed = 12345u32;
    let plan = sweep_of(&format!("sampler = \"sobol\"\nsamples = 256\nseed = {seed}"), vary).plan().unwrap();
    assert_eq!(plan.len(), 256);
    for k in 0..256u32 {
        let case = plan.case(u64::from(k));
        let u: Vec<f64> = (0..3).map(|d| f64::from(sobol_burley::sample(k, d, seed))).collect();
        for (d, &ud) in u.iter().enumerate() {
            assert_eq!(plan.unit(u64::from(k), d), Some(ud));
        }
        assert_eq!(num(&case.values[0]), 10.0 + 10.0 * u[0]);
        assert_eq!(num(&case.values[1]), 1.0 * 100f64.powf(u[1]));
        assert_eq!(case.values[2].as_name().unwrap(), ["a", "b", "c"][(u[2] * 3.0) as usize]);
    }
    // Sobol points of a power-of-two count are stratified too: 256 points, 16 strata of 16.
    let mut hit = [0; 16];
    for k in 0..256 {
        hit[(plan.unit(k, 0).unwrap() * 16.0) as usize] += 1;
    }
    assert_eq!(hit, [16; 16]);
    let other = sweep_of("sampler = \"sobol\"\nsamples = 256\nseed = 1", vary).plan().unwrap();
    assert_ne!(other.unit(0, 0), plan.unit(0, 0));
}

#[test]
fn log_mapping_endpoints() {
    for (lo, hi) in [(1.0, 100.0), (1e-6, 1e3), (-100.0, -1.0), (0.3, 0.7)] {
        assert_eq!(map_range(lo, hi, Scale::Log, 0.0), lo);
        assert_eq!(map_range(lo, hi, Scale::Log, 1.0), hi);
        assert_eq!(map_range(lo, hi, Scale::Linear, 0.0), lo);
        assert_eq!(map_range(lo, hi, Scale::Linear, 1.0), hi);
        let mid = map_range(lo, hi, Scale::Log, 0.5);
        let geometric = lo.signum() * (lo * hi).sqrt();
        assert!((mid - geometric).abs() < 1e-12 * geometric.abs(), "{lo} {hi}: {mid}");
        // Just below 1 stays below hi.
        assert!(map_range(lo, hi, Scale::Log, 1.0 - f64::EPSILON) <= hi);
    }
    assert_eq!(map_range(1.0, 100.0, Scale::Log, 0.25), 100f64.powf(0.25));
}

#[test]
fn case_ids_are_stable_and_sensitive() {
    let n = |x: f64| ParamValue::Number(x);
    let grade = ParamValue::Name("whatman-41".into());
    let (a, b, c) = (n(20.0), n(12.5), grade.clone());
    let params = [("strip.length_mm", &a), ("feed.channel[0].length_mm", &b), ("paper.grade", &c)];
    let id = case_id(1, "abc123", &params);
    // Pinned: SHA-256 of the canonical text, computed independently (Python's hashlib, with
    // numbers as Python's repr, which is the same shortest round-trip form as ryu's).
    assert_eq!(id, "8b60f02c2b2e496f");
    assert_eq!(id.len(), 16);
    assert!(id.chars().all(|ch| ch.is_ascii_hexdigit() && !ch.is_ascii_uppercase()));
    assert_eq!(case_id(1, "abc123", &params), id, "stable across calls");
    let reordered = [params[2], params[0], params[1]];
    assert_eq!(case_id(1, "abc123", &reordered), id, "independent of the order of the keys");
    let (a2, b2, c2) = (n(20.000000000000004), n(12.5 + 0.0), ParamValue::Name("whatman-1".into()));
    assert_ne!(case_id(1, "abc123", &[("strip.length_mm", &a2), params[1], params[2]]), id);
    assert_eq!(case_id(1, "abc123", &[params[0], ("feed.channel[0].length_mm", &b2), params[2]]), id);
    assert_ne!(case_id(1, "abc123", &[params[0], params[1], ("paper.grade", &c2)]), id);
    assert_ne!(case_id(1, "abc124", &params), id, "changes with the base");
    assert_ne!(case_id(2, "abc123", &params), id, "changes with the schema version");
    assert_ne!(case_id(1, "abc123", &params[..2]), id, "changes with the set of keys");
    let (z, mz) = (n(0.0), n(-0.0));
    assert_eq!(case_id(1, "", &[("valve.gap_mm", &z)]), case_id(1, "", &[("valve.gap_mm", &mz)]));
}

#[test]
fn case_ids_of_a_plan() {
    let plan = sweep_of("", GRID3).plan().unwrap();
    let ids: Vec<String> = plan.cases().map(|c| plan.case_id(&c, "base")).collect();
    let mut unique = ids.clone();
    unique.sort();
    unique.dedup();
    assert_eq!(unique.len(), ids.len(), "every case has its own id");
    // The same case in another plan (other axis order and values around it) has the same id.
    let vary = r#"
[[vary]]
key = "feed.channel[0].length_mm"
values = [10.0, 99.0]
[[vary]]
key = "paper.grade"
values = ["chr-1", "whatman-41"]
[[vary]]
key = "strip.length_mm"
values = [15.0]
"#;
    let other = sweep_of("", vary).plan().unwrap();
    // Case 0 of `other`: channel 10, chr-1, strip 15 = GRID3 case (15, chr-1, 10) = 1·12 + 2·4 + 1.
    assert_eq!(other.case_id(&other.case(0), "base"), ids[12 + 8 + 1]);
}

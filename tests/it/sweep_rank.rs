//! Pareto ranks and selection rules (issue 13): the non-dominated sort against a brute-force
//! dominance check on random sets with ties and duplicates, the knee of hand-built fronts,
//! and the weighted and lexicographic rules on hand-built sets.

use bmac::sweep::metrics::{CaseMetrics, Metric};
use bmac::sweep::objectives::{Constraint, Objective};
use bmac::sweep::pareto::{dominates, dominates_costs};
use bmac::sweep::select::knee_distances;
use bmac::sweep::{rank, ranks, ObjectiveTable, SelectRule, Sense};
use proptest::prelude::*;
use proptest::test_runner::FileFailurePersistence;

/// Ranks by definition: peel off the non-dominated set, O(N²) dominance checks per front.
fn brute_force(rows: &[Option<Vec<f64>>], senses: &[Sense]) -> Vec<Option<u32>> {
    let mut rank = vec![None; rows.len()];
    let mut left: Vec<usize> = (0..rows.len()).filter(|&i| rows[i].is_some()).collect();
    let mut r = 0;
    while !left.is_empty() {
        r += 1;
        let front: Vec<usize> = left
            .iter()
            .copied()
            .filter(|&p| !left.iter().any(|&q| dominates(rows[q].as_ref().unwrap(), rows[p].as_ref().unwrap(), senses)))
            .collect();
        assert!(!front.is_empty());
        for &p in &front {
            rank[p] = Some(r);
        }
        left.retain(|p| !front.contains(p));
    }
    rank
}

fn table(rows: &[Option<Vec<f64>>], senses: &[Sense]) -> ObjectiveTable {
    let mut t = ObjectiveTable::new(senses);
    for (i, r) in rows.iter().enumerate() {
        t.push(i as u64, r.as_deref());
    }
    t
}

/// Random sets: `m` objectives, values on a coarse lattice (many ties and duplicates), some
/// rows infeasible, random senses.
fn sets(max_m: usize, max_n: usize, levels: i32) -> impl Strategy<Value = (Vec<Sense>, Vec<Option<Vec<f64>>>)> {
    (1..=max_m).prop_flat_map(move |m| {
        let senses = prop::collection::vec(prop_oneof![Just(Sense::Min), Just(Sense::Max)], m);
        let row = prop::option::weighted(0.85, prop::collection::vec((0..levels).prop_map(|x| x as f64 * 0.5), m));
        (senses, prop::collection::vec(row, 0..max_n))
    })
}

proptest! {
    // The seeds proptest found, next to this file: in a module of tests/it/ proptest's default
    // source-parallel lookup goes to tests/proptest-regressions/sweep_rank.txt instead.
    #![proptest_config(ProptestConfig {
        cases: 400,
        failure_persistence: Some(Box::new(FileFailurePersistence::Direct("tests/it/sweep_rank.proptest-regressions"))),
        ..ProptestConfig::default()
    })]

    #[test]
    fn ranks_match_brute_force((senses, rows) in sets(4, 60, 5)) {
        prop_assert_eq!(ranks(&table(&rows, &senses)), brute_force(&rows, &senses));
    }

    #[test]
    fn two_objective_ranks_match_brute_force((senses, rows) in sets(2, 200, 12)) {
        prop_assert_eq!(ranks(&table(&rows, &senses)), brute_force(&rows, &senses));
    }

    #[test]
    fn ranked_order_is_by_rank_then_rule((senses, rows) in sets(3, 50, 6), knee in any::<bool>()) {
        let t = table(&rows, &senses);
        let rule = if knee && senses.len() >= 2 { SelectRule::Knee } else { SelectRule::Lexicographic };
        let r = rank(&t, &rule);
        let mut seen = r.order.clone();
        seen.sort_unstable();
        prop_assert_eq!(seen, (0..rows.len()).collect::<Vec<_>>());
        let keys: Vec<(u32, bool)> = r.order.iter().map(|&i| (r.ranks[i].unwrap_or(u32::MAX), r.ranks[i].is_none())).collect();
        prop_assert!(keys.windows(2).all(|w| w[0].0 <= w[1].0));
        if let Some(s) = r.selected() {
            prop_assert_eq!(r.ranks[s], Some(1));
        } else {
            prop_assert!(rows.iter().all(Option::is_none));
        }
    }
}

#[test]
fn large_two_objective_sets() {
    // A deterministic set of 20 000 points on a 60 × 60 lattice: many duplicates and ties.
    let mut x: u64 = 7;
    let mut next = || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x % 60) as f64
    };
    let rows: Vec<Option<Vec<f64>>> = (0..20_000).map(|_| Some(vec![next(), next()])).collect();
    let senses = [Sense::Min, Sense::Max];
    let fast = ranks(&table(&rows, &senses));
    // Brute force by the recurrence rank(p) = 1 + max rank of its dominators over a
    // lexicographic order, which is O(N²) with no peeling.
    let mut order: Vec<usize> = (0..rows.len()).collect();
    let cost: Vec<[f64; 2]> = rows.iter().map(|r| [r.as_ref().unwrap()[0], -r.as_ref().unwrap()[1]]).collect();
    order.sort_by(|&a, &b| cost[a].partial_cmp(&cost[b]).unwrap());
    let mut slow = vec![0u32; rows.len()];
    for (n, &p) in order.iter().enumerate() {
        let best =
            order[..n].iter().filter(|&&q| dominates_costs(&cost[q], &cost[p])).map(|&q| slow[q]).max().unwrap_or(0);
        slow[p] = best + 1;
    }
    assert_eq!(fast, slow.into_iter().map(Some).collect::<Vec<_>>());
}

fn rows(points: &[&[f64]]) -> Vec<Option<Vec<f64>>> {
    points.iter().map(|p| Some(p.to_vec())).collect()
}

#[test]
fn knee_of_a_two_objective_front() {
    // Front (0,10) (1,4) (2,2) (4,1) (10,0); normalised by 10, D = (1 − n1 − n2)/√2.
    let mut pts = rows(&[&[10.0, 0.0], &[1.0, 4.0], &[2.0, 2.0], &[4.0, 1.0], &[0.0, 10.0], &[5.0, 5.0]]);
    pts.push(None);
    let t = table(&pts, &[Sense::Min, Sense::Min]);
    let r = rank(&t, &SelectRule::Knee);
    assert_eq!(r.ranks, vec![Some(1), Some(1), Some(1), Some(1), Some(1), Some(2), None]);
    let s = 2f64.sqrt();
    let expected = [0.0, 0.5 / s, 0.6 / s, 0.5 / s, 0.0];
    for (i, e) in expected.iter().enumerate() {
        assert!((r.scores[i].unwrap() - e).abs() < 1e-15, "case {i}: {:?} vs {e}", r.scores[i]);
    }
    assert_eq!(r.selected(), Some(2));
    // Ties (cases 1 and 3, then 0 and 4) by case index; the dominated case, then the infeasible.
    assert_eq!(r.order, vec![2, 1, 3, 0, 4, 5, 6]);
    // A front of one point (rank 2 here) has the fallback plane: D = (1 − 0 − 0)/√2.
    assert!((r.scores[5].unwrap() - 1.0 / s).abs() < 1e-15);
}

#[test]
fn knee_with_a_max_objective() {
    // Minimise time, maximise travel: the same front mirrored in the second objective.
    let pts = rows(&[&[10.0, 10.0], &[1.0, 6.0], &[2.0, 8.0], &[4.0, 9.0], &[0.0, 0.0]]);
    let t = table(&pts, &[Sense::Min, Sense::Max]);
    let r = rank(&t, &SelectRule::Knee);
    assert_eq!(r.selected(), Some(2));
}

#[test]
fn knee_of_a_three_objective_front() {
    // Extremes A, B, C normalise (by 4) to (0,1,1), (1,0,1), (1,1,0): the plane x + y + z = 2,
    // so w = (½, ½, ½) and D = (2 − Σn)/√3.
    let pts = rows(&[&[0.0, 4.0, 4.0], &[4.0, 0.0, 4.0], &[4.0, 4.0, 0.0], &[1.0, 1.0, 1.0], &[0.5, 3.0, 3.0]]);
    let t = table(&pts, &[Sense::Min; 3]);
    assert_eq!(ranks(&t), vec![Some(1); 5]);
    let d = knee_distances(&t, &[0, 1, 2, 3, 4]);
    let s3 = 3f64.sqrt();
    for (got, want) in d.iter().zip([0.0, 0.0, 0.0, 1.25 / s3, 0.375 / s3]) {
        assert!((got - want).abs() < 1e-14, "{d:?}");
    }
    assert_eq!(rank(&t, &SelectRule::Knee).selected(), Some(3));
}

#[test]
fn weighted_rule_on_a_hand_built_set() {
    // Objectives: error (min), travel (max); weights 1 and 3. Over the feasible cases error
    // spans 0..10 and travel 2..6, so n = (e/10, (6 − t)/4) and S = n1 + 3 n2:
    // a (0,2): 3; b (10,6): 1; c (5,4): 2; d (2,3): 2.45; f (6,3) is dominated by c: 2.85.
    let mut pts = rows(&[&[0.0, 2.0], &[10.0, 6.0], &[5.0, 4.0], &[2.0, 3.0], &[6.0, 3.0]]);
    pts.insert(2, None);
    let t = table(&pts, &[Sense::Min, Sense::Max]);
    let r = rank(&t, &SelectRule::Weighted(vec![1.0, 3.0]));
    assert_eq!(r.ranks, vec![Some(1), Some(1), None, Some(1), Some(1), Some(2)]);
    let want = [Some(3.0), Some(1.0), None, Some(2.0), Some(2.45), Some(2.85)];
    for (got, want) in r.scores.iter().zip(want) {
        match (got, want) {
            (Some(g), Some(w)) => assert!((g - w).abs() < 1e-12, "{:?}", r.scores),
            (g, w) => assert_eq!(*g, w),
        }
    }
    // Rank first: f (2.85) comes after every front-1 case, even a (3.0).
    assert_eq!(r.order, vec![1, 3, 4, 0, 5, 2]);
    assert_eq!(r.selected(), Some(1));
    assert_eq!(r.top(10), &[1, 3, 4, 0, 5]);
}

#[test]
fn lexicographic_rule_and_ties_by_case_index() {
    // Rows pushed out of case order: ties are broken by the case index, not the row.
    let mut t = ObjectiveTable::new(&[Sense::Min, Sense::Min]);
    t.push(9, Some(&[1.0, 5.0]));
    t.push(3, Some(&[1.0, 5.0]));
    t.push(4, Some(&[0.0, 9.0]));
    t.push(1, None);
    t.push(0, Some(&[3.0, 1.0]));
    t.push(2, None);
    let r = rank(&t, &SelectRule::Lexicographic);
    assert_eq!(r.ranks, vec![Some(1), Some(1), Some(1), None, Some(1), None]);
    assert_eq!(r.order.iter().map(|&i| t.case(i)).collect::<Vec<_>>(), [4, 3, 9, 0, 1, 2]);
    assert_eq!(r.scores, vec![None; 6]);
    let nothing = table(&[None, None], &[Sense::Min]);
    assert_eq!(rank(&nothing, &SelectRule::Lexicographic).selected(), None);
}

#[test]
fn table_from_metrics() {
    let objectives = [
        Objective { metric: Metric::ActuationErrorS, sense: Sense::Min },
        Objective { metric: Metric::UptakeUl, sense: Sense::Min },
    ];
    let constraints = [Constraint { metric: Metric::MarginMm, min: Some(0.5), max: None }];
    let ok =
        CaseMetrics { actuation_error_s: Some(2.0), uptake_ul: Some(3.0), margin_mm: Some(1.0), ..Default::default() };
    let never_closes = CaseMetrics { actuation_error_s: None, uptake_ul: None, margin_mm: Some(-1.0), ..ok };
    let short = CaseMetrics { margin_mm: Some(0.1), ..ok };
    let mut t = ObjectiveTable::for_objectives(&objectives);
    for (k, m) in [ok, never_closes, short].iter().enumerate() {
        t.push_metrics(k as u64, &constraints, &objectives, m);
    }
    assert_eq!(ranks(&t), vec![Some(1), None, None]);
    assert_eq!(t.row(0), Some(vec![2.0, 3.0]));
    assert_eq!(t.row(1), None);
}

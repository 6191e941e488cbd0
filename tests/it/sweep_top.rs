//! The head of a ranking (issue 13): `select::top`, which a sweep of a million cases uses to
//! print its ranked table without ordering every row, equals the head of the full ranked
//! order of `select::rank` on random sets with ties, duplicates and infeasible rows, for
//! every rule.

use bmac::sweep::{rank, top, ObjectiveTable, SelectRule, Sense};
use proptest::prelude::*;

fn table(senses: &[Sense], rows: &[Option<Vec<f64>>], cases: &[u64]) -> ObjectiveTable {
    let mut t = ObjectiveTable::new(senses);
    for (r, &c) in rows.iter().zip(cases) {
        t.push(c, r.as_deref());
    }
    t
}

fn sets() -> impl Strategy<Value = (Vec<Sense>, Vec<Option<Vec<f64>>>, Vec<u64>)> {
    (1usize..=3).prop_flat_map(|m| {
        let senses = prop::collection::vec(prop_oneof![Just(Sense::Min), Just(Sense::Max)], m);
        let row = prop::option::weighted(0.8, prop::collection::vec((0..6).prop_map(|x| x as f64 * 0.5), m));
        prop::collection::vec(row, 0..60).prop_flat_map(move |rows| {
            let n = rows.len();
            // Case indices in any order, with repeats (a merge keeps one, a rank file may not).
            (senses.clone(), Just(rows), prop::collection::vec(0u64..40, n))
        })
    })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 500, ..ProptestConfig::default() })]

    #[test]
    fn top_is_the_head_of_the_ranked_order((senses, rows, cases) in sets(), k in 0usize..70, which in 0u8..3, w in prop::collection::vec(0.0f64..2.0, 3)) {
        let t = table(&senses, &rows, &cases);
        let rule = match which {
            0 => SelectRule::Lexicographic,
            1 if senses.len() >= 2 => SelectRule::Knee,
            _ => SelectRule::Weighted(w[..senses.len()].to_vec()),
        };
        let full = rank(&t, &rule);
        let head = top(&t, &rule, k);
        let n = k.min(rows.len());
        prop_assert_eq!(&head.rows[..], &full.order[..n]);
        let ranks: Vec<Option<u32>> = head.ranks.iter().map(|&r| (r > 0).then_some(r)).collect();
        prop_assert_eq!(&ranks, &full.ranks);
        let scores: Vec<Option<f64>> = full.order[..n].iter().map(|&i| full.scores[i]).collect();
        prop_assert_eq!(&head.scores, &scores);
        prop_assert_eq!(head.selected(), full.selected().filter(|_| k > 0));
    }
}

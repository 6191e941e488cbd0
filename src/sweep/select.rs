//! The ranked order of a sweep's cases and the selected design.
//!
//! **Ranked order**: feasible cases first, by Pareto rank (see [`pareto`](super::pareto)),
//! then by the selection rule inside each front, then by case index; the infeasible cases
//! (no rank) follow by case index. The **selected design** is the first case of that order
//! (always in the first front); there is none when no case is feasible.
//!
//! Write `c_j` for objective `j`'s cost: its value for `sense = "min"`, the negated value for
//! `sense = "max"`, so lower is always better.
//!
//! - **lexicographic**: compare `c_1`, then `c_2`, …, the objectives in file order.
//! - **weighted** (weights `w_j ≥ 0`): normalise each objective over all feasible cases,
//!   `n_j = (c_j − min c_j)/(max c_j − min c_j)` (`n_j = 0` when every feasible case has the
//!   same value), which is `(f_j − min f_j)/(max f_j − min f_j)` for a `min` objective and
//!   `(max f_j − f_j)/(max f_j − min f_j)` for a `max` one; the score is `S = Σ_j w_j n_j`,
//!   lower is better.
//! - **knee**: inside each front `F`, normalise over the front, `n_j = (c_j − min_F c_j)/
//!   (max_F c_j − min_F c_j)`, take the front's extreme points `e_j` (the member with the
//!   smallest `n_j`; ties to the smallest `Σ_i n_i`, then the smallest case index), and the
//!   hyperplane `w·n = 1` through them (`E w = 1`, `E`'s rows the `e_j`). A case's knee
//!   distance is its signed distance from that hyperplane, positive toward the ideal point
//!   `n = 0`: `D = (1 − w·n)/‖w‖`; larger is better. For two objectives the extremes are
//!   `(0, 1)` and `(1, 0)`, so `D = (1 − n_1 − n_2)/√2`, the distance from the line between
//!   the front's two ends. When the extremes do not span a hyperplane (a front of one point,
//!   or degenerate extremes) `w = (1, …, 1)`, i.e. `D = (1 − Σ_j n_j)/√M`.
//!
//! **Ties** ([`break_ties`]): where the first objective is a robust statistic with a 95 %
//! interval (`p_in_window`, `p_closes`, the percentiles), every feasible case whose interval
//! overlaps the best case's is `tied_with_best`: the samples cannot tell them apart. The
//! selected design is then the tied case best by the next objectives (lexicographically, then
//! by the first objective's estimate, then by case index), and the tied cases lead the ranked
//! head in that order.

use std::cmp::Ordering;

use super::pareto::{lex, ranks, ranks_compact, ObjectiveTable};
use super::spec::SelectRule;

/// The ranking of an [`ObjectiveTable`]'s rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Ranking {
    /// Pareto rank per row (`None`: infeasible).
    pub ranks: Vec<Option<u32>>,
    /// Per ranked row, the rule's score: the weighted sum `S` (lower is better) or the knee
    /// distance `D` (higher is better); `None` for lexicographic and for unranked rows.
    pub scores: Vec<Option<f64>>,
    /// Every row, in ranked order.
    pub order: Vec<usize>,
}

impl Ranking {
    /// The row of the selected design, if any case is feasible.
    pub fn selected(&self) -> Option<usize> {
        self.order.first().copied().filter(|&i| self.ranks[i].is_some())
    }

    /// The first `k` rows of the ranked order that are feasible.
    pub fn top(&self, k: usize) -> &[usize] {
        let feasible = self.order.iter().take_while(|&&i| self.ranks[i].is_some()).count();
        &self.order[..feasible.min(k)]
    }
}

/// Rank the rows of `table` under `rule`. Panics if a weighted rule has not one weight per
/// objective.
pub fn rank(table: &ObjectiveTable, rule: &SelectRule) -> Ranking {
    let ranks = ranks(table);
    let mut scores = vec![None; table.len()];
    match rule {
        SelectRule::Lexicographic => {}
        SelectRule::Weighted(w) => {
            assert_eq!(w.len(), table.objectives(), "one weight per objective");
            let rows: Vec<usize> = table.present_rows().collect();
            let n = Normaliser::over(table, &rows);
            for &i in &rows {
                scores[i] = Some(n.normalise(table.cost(i)).iter().zip(w).map(|(x, w)| x * w).sum());
            }
        }
        SelectRule::Knee => {
            let max_rank = ranks.iter().flatten().copied().max().unwrap_or(0);
            let mut fronts: Vec<Vec<usize>> = vec![Vec::new(); max_rank as usize];
            for (i, r) in ranks.iter().enumerate() {
                if let Some(r) = r {
                    fronts[*r as usize - 1].push(i);
                }
            }
            for front in &fronts {
                for (i, d) in front.iter().zip(knee_distances(table, front)) {
                    scores[*i] = Some(d);
                }
            }
        }
    }
    let within = |a: usize, b: usize| -> Ordering {
        match rule {
            SelectRule::Lexicographic => lex(table.cost(a), table.cost(b)),
            SelectRule::Weighted(_) => cmp_f64(scores[a], scores[b]),
            SelectRule::Knee => cmp_f64(scores[b], scores[a]),
        }
    };
    let mut order: Vec<usize> = (0..table.len()).collect();
    order.sort_by(|&a, &b| {
        match (ranks[a], ranks[b]) {
            (Some(ra), Some(rb)) => ra.cmp(&rb).then_with(|| within(a, b)).then(table.case(a).cmp(&table.case(b))),
            (Some(_), None) => Ordering::Less,
            (None, Some(_)) => Ordering::Greater,
            (None, None) => table.case(a).cmp(&table.case(b)),
        }
        .then(a.cmp(&b))
    });
    Ranking { ranks, scores, order }
}

/// The head of a ranking: what [`top`] gives without ordering every row.
#[derive(Debug, Clone, PartialEq)]
pub struct Top {
    /// Pareto rank per row, 0 for an infeasible row (see
    /// [`ranks_compact`]).
    pub ranks: Vec<u32>,
    /// The first rows of the ranked order, exactly `Ranking::order[..k]` of [`rank`].
    pub rows: Vec<usize>,
    /// The rule's score of each of `rows` (as [`Ranking::scores`]).
    pub scores: Vec<Option<f64>>,
}

impl Top {
    /// The row of the selected design, if any case is feasible.
    pub fn selected(&self) -> Option<usize> {
        self.rows.first().copied().filter(|&i| self.ranks[i] > 0)
    }

    /// The number of feasible rows (with a rank) in the whole table.
    pub fn feasible(&self) -> usize {
        self.ranks.iter().filter(|&&r| r > 0).count()
    }
}

/// The first `k` rows of [`rank`]'s order (all rows when `k` is at least the table's length),
/// with the ranks of every row. It orders only the fronts the first `k` rows come from, so a
/// sweep of a million cases needs four bytes a row beyond its table.
pub fn top(table: &ObjectiveTable, rule: &SelectRule, k: usize) -> Top {
    let ranks = ranks_compact(table);
    let max_rank = ranks.iter().copied().max().unwrap_or(0) as usize;
    let mut counts = vec![0u32; max_rank + 1];
    for &r in &ranks {
        counts[r as usize] += 1;
    }
    // The fronts 1..=last hold the first k feasible rows.
    let (mut last, mut taken) = (0usize, 0usize);
    while last < max_rank && taken < k {
        last += 1;
        taken += counts[last] as usize;
    }
    drop(counts);
    let mut rows: Vec<usize> = (0..table.len()).filter(|&i| ranks[i] > 0 && ranks[i] as usize <= last).collect();
    let mut score = vec![None; rows.len()];
    match rule {
        SelectRule::Lexicographic => {}
        SelectRule::Weighted(w) => {
            assert_eq!(w.len(), table.objectives(), "one weight per objective");
            let all: Vec<usize> = table.present_rows().collect();
            let n = Normaliser::over(table, &all);
            for (s, &i) in score.iter_mut().zip(&rows) {
                *s = Some(n.normalise(table.cost(i)).iter().zip(w).map(|(x, w)| x * w).sum());
            }
        }
        SelectRule::Knee => {
            for r in 1..=last as u32 {
                let at: Vec<usize> = (0..rows.len()).filter(|&j| ranks[rows[j]] == r).collect();
                let front: Vec<usize> = at.iter().map(|&j| rows[j]).collect();
                for (&j, d) in at.iter().zip(knee_distances(table, &front)) {
                    score[j] = Some(d);
                }
            }
        }
    }
    let mut idx: Vec<usize> = (0..rows.len()).collect();
    idx.sort_by(|&x, &y| {
        let (a, b) = (rows[x], rows[y]);
        let within = match rule {
            SelectRule::Lexicographic => lex(table.cost(a), table.cost(b)),
            SelectRule::Weighted(_) => cmp_f64(score[x], score[y]),
            SelectRule::Knee => cmp_f64(score[y], score[x]),
        };
        ranks[a].cmp(&ranks[b]).then(within).then(table.case(a).cmp(&table.case(b))).then(a.cmp(&b))
    });
    idx.truncate(k);
    let mut scores: Vec<Option<f64>> = idx.iter().map(|&j| score[j]).collect();
    rows = idx.iter().map(|&j| rows[j]).collect();
    if rows.len() < k {
        let mut rest: Vec<usize> = (0..table.len()).filter(|&i| ranks[i] == 0).collect();
        rest.sort_by(|&a, &b| table.case(a).cmp(&table.case(b)).then(a.cmp(&b)));
        rest.truncate(k - rows.len());
        scores.extend(std::iter::repeat_n(None, rest.len()));
        rows.extend(rest);
    }
    Top { ranks, rows, scores }
}

fn cmp_f64(a: Option<f64>, b: Option<f64>) -> Ordering {
    a.unwrap_or(f64::INFINITY).partial_cmp(&b.unwrap_or(f64::INFINITY)).unwrap_or(Ordering::Equal)
}

/// Per-objective min–max normalisation of costs over a set of rows.
struct Normaliser {
    lo: Vec<f64>,
    span: Vec<f64>,
}

impl Normaliser {
    fn over(table: &ObjectiveTable, rows: &[usize]) -> Normaliser {
        let m = table.objectives();
        let mut lo = vec![f64::INFINITY; m];
        let mut hi = vec![f64::NEG_INFINITY; m];
        for &i in rows {
            for (j, &c) in table.cost(i).iter().enumerate() {
                lo[j] = lo[j].min(c);
                hi[j] = hi[j].max(c);
            }
        }
        let span = lo.iter().zip(&hi).map(|(l, h)| h - l).collect();
        Normaliser { lo, span }
    }

    fn normalise(&self, cost: &[f64]) -> Vec<f64> {
        cost.iter()
            .zip(self.lo.iter().zip(&self.span))
            .map(|(c, (lo, span))| if *span > 0.0 && span.is_finite() { (c - lo) / span } else { 0.0 })
            .collect()
    }
}

/// The knee distance `D` of every member of `front` (rows of `table`), in `front`'s order.
pub fn knee_distances(table: &ObjectiveTable, front: &[usize]) -> Vec<f64> {
    let m = table.objectives();
    if front.is_empty() {
        return Vec::new();
    }
    let norm = Normaliser::over(table, front);
    let points: Vec<Vec<f64>> = front.iter().map(|&i| norm.normalise(table.cost(i))).collect();
    let extremes: Vec<&Vec<f64>> = (0..m)
        .map(|j| {
            let best = (0..front.len())
                .min_by(|&a, &b| {
                    let (pa, pb) = (&points[a], &points[b]);
                    cmp_f64(Some(pa[j]), Some(pb[j]))
                        .then_with(|| cmp_f64(Some(pa.iter().sum()), Some(pb.iter().sum())))
                        .then(table.case(front[a]).cmp(&table.case(front[b])))
                })
                .expect("non-empty front");
            &points[best]
        })
        .collect();
    let w = hyperplane(&extremes).unwrap_or_else(|| vec![1.0; m]);
    let norm_w = w.iter().map(|x| x * x).sum::<f64>().sqrt();
    points.iter().map(|n| (1.0 - n.iter().zip(&w).map(|(a, b)| a * b).sum::<f64>()) / norm_w).collect()
}

/// The normal `w` of the hyperplane `w·x = 1` through the points (one per dimension), by
/// Gaussian elimination with partial pivoting; `None` when they do not span one.
fn hyperplane(points: &[&Vec<f64>]) -> Option<Vec<f64>> {
    let m = points.len();
    if m == 0 {
        return None;
    }
    let mut a: Vec<Vec<f64>> = points.iter().map(|p| p.iter().copied().chain([1.0]).collect()).collect();
    for col in 0..m {
        let pivot = (col..m).max_by(|&x, &y| cmp_f64(Some(a[x][col].abs()), Some(a[y][col].abs())))?;
        if a[pivot][col].abs() < 1e-12 {
            return None;
        }
        a.swap(col, pivot);
        let pivot_row = a[col].clone();
        for (_, row) in a.iter_mut().enumerate().filter(|(r, _)| *r != col) {
            let f = row[col] / pivot_row[col];
            for (x, p) in row[col..].iter_mut().zip(&pivot_row[col..]) {
                *x -= f * p;
            }
        }
    }
    let w: Vec<f64> = (0..m).map(|i| a[i][m] / a[i][i]).collect();
    w.iter().all(|x| x.is_finite()).then_some(w).filter(|w| w.iter().any(|x| *x != 0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sweep::metrics::Sense;

    #[test]
    fn hyperplane_through_unit_points() {
        let (a, b, c) = (vec![1.0, 0.0, 0.0], vec![0.0, 2.0, 0.0], vec![0.0, 0.0, 4.0]);
        let w = hyperplane(&[&a, &b, &c]).unwrap();
        assert_eq!(w, vec![1.0, 0.5, 0.25]);
        let (d, e) = (vec![0.0, 0.0], vec![0.0, 0.0]);
        assert_eq!(hyperplane(&[&d, &e]), None);
    }

    #[test]
    fn single_point_front() {
        let mut t = ObjectiveTable::new(&[Sense::Min, Sense::Min]);
        t.push(0, Some(&[1.0, 1.0]));
        let r = rank(&t, &SelectRule::Knee);
        assert_eq!(r.selected(), Some(0));
        assert_eq!(r.scores[0], Some(1.0 / 2f64.sqrt()));
    }
}

/// What [`break_ties`] found.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Ties {
    /// Per row of the (reordered) head: whether it is tied with the best.
    pub tied: Vec<bool>,
    /// Feasible cases tied with the best, the best included (0 without intervals).
    pub count: usize,
    /// How many times the samples would separate the first two cases by their first
    /// objective: intervals shrink as `1/√n`, so `((h₁ + h₂)/|Δ|)²`, `h` the half-widths and
    /// `Δ` the estimates' difference (`None` when they are equal or have no intervals).
    pub separating_factor: Option<f64>,
}

/// The tied cases of `head` (a [`top`] of `table`, `k` rows): the head reordered with the
/// tied cases first, best by the next objectives, and the ties.
pub fn break_ties(table: &ObjectiveTable, mut head: Top, k: usize) -> (Top, Ties) {
    let none = Ties { tied: vec![false; head.rows.len()], ..Ties::default() };
    let Some([blo, bhi]) = head.selected().and_then(|best| table.bounds(best)) else { return (head, none) };
    let mut tied: Vec<usize> = (0..table.len())
        .filter(|&i| head.ranks[i] > 0 && table.bounds(i).is_some_and(|[lo, hi]| lo <= bhi && hi >= blo))
        .collect();
    tied.sort_by(|&a, &b| {
        let (ca, cb) = (table.cost(a), table.cost(b));
        lex(&ca[1..], &cb[1..]).then(lex(&ca[..1], &cb[..1])).then(table.case(a).cmp(&table.case(b))).then(a.cmp(&b))
    });
    let count = tied.len();
    let old: Vec<(usize, Option<f64>)> = head.rows.iter().copied().zip(head.scores.iter().copied()).collect();
    let score_of = |i: usize| old.iter().find(|(r, _)| *r == i).and_then(|(_, s)| *s);
    let mut rows: Vec<usize> = tied.iter().copied().take(k).collect();
    rows.extend(old.iter().map(|(r, _)| *r).filter(|r| !tied.contains(r)));
    rows.truncate(old.len());
    head.scores = rows.iter().map(|&i| score_of(i)).collect();
    let flags = rows.iter().map(|i| tied.contains(i)).collect();
    let separating_factor = match (rows.first(), rows.get(1)) {
        (Some(&a), Some(&b)) => separation(table, a, b),
        _ => None,
    };
    head.rows = rows;
    (head, Ties { tied: flags, count, separating_factor })
}

/// `((h_a + h_b)/|Δ|)²` for rows `a` and `b`'s first objective (see [`Ties`]).
fn separation(table: &ObjectiveTable, a: usize, b: usize) -> Option<f64> {
    let ([alo, ahi], [blo, bhi]) = (table.bounds(a)?, table.bounds(b)?);
    let delta = (table.cost(a)[0] - table.cost(b)[0]).abs();
    let halves = 0.5 * (ahi - alo) + 0.5 * (bhi - blo);
    (delta > 0.0).then(|| (halves / delta).powi(2))
}

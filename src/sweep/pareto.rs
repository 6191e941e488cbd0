//! Non-dominated sorting of the feasible cases into Pareto fronts.
//!
//! With every objective turned into a cost to minimise (a `max` objective negated), case `a`
//! *dominates* case `b` when `a` is no worse in every objective and better in at least one.
//! Equal points do not dominate each other, so duplicates share a front. Rank 1 is the set
//! of non-dominated feasible cases, rank 2 the non-dominated cases once rank 1 is removed,
//! and so on. Infeasible cases, and cases missing an objective's metric, get no rank.
//!
//! The sort is the efficient non-dominated sort with binary search (ENS-BS, Zhang et al.,
//! IEEE TEVC 19(2), 2015): the points are sorted lexicographically by their costs, so that
//! every point comes after all points that dominate it, and each is put in the first front
//! none of whose members dominates it. The fronts that dominate a point form a prefix of the
//! front list (a member of front `k` is dominated by a member of front `k − 1` that came
//! earlier), so the first front is found by binary search.
//!
//! - For one or two objectives a front's last point, which has its smallest second cost,
//!   dominates the point exactly when some member does, so each test is O(1): O(N log N) in
//!   all (the sort, then a binary search per point).
//! - For more objectives each test scans the front: O(M N²) at worst, O(N) memory.

use std::cmp::Ordering;

use super::metrics::{CaseMetrics, Sense};
use super::objectives::{first_interval, objective_row, Constraint, Objective};

/// The objective values of a set of cases, flat (N × M), as the sort and the selection rules
/// take them: only the metric columns, not whole rows.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct ObjectiveTable {
    senses: Vec<Sense>,
    /// Costs (values turned to minimisation), row-major; rows of absent cases are NaN.
    costs: Vec<f64>,
    present: Vec<bool>,
    /// Case indices (a plan has at most [`MAX_CASES`](super::MAX_CASES) < 2³² cases, so
    /// four bytes each keep a million-case table small).
    cases: Vec<u32>,
    /// The 95 % interval of the first objective in cost terms, where it is a robust
    /// statistic with one (`[NaN, NaN]` elsewhere).
    bounds: Vec<[f32; 2]>,
}

impl ObjectiveTable {
    /// An empty table for objectives with these senses.
    pub fn new(senses: &[Sense]) -> ObjectiveTable {
        ObjectiveTable { senses: senses.to_vec(), ..Default::default() }
    }

    /// An empty table for a sweep's objectives.
    pub fn for_objectives(objectives: &[Objective]) -> ObjectiveTable {
        ObjectiveTable::new(&objectives.iter().map(|o| o.sense).collect::<Vec<_>>())
    }

    /// Add the case with index `case` and objective values `row` (in objective order), or
    /// `None` if it is infeasible. A row with a non-finite value counts as `None`. Panics if
    /// the row's length is not the number of objectives.
    pub fn push(&mut self, case: u64, row: Option<&[f64]>) {
        let m = self.senses.len();
        let row = row.filter(|r| {
            assert_eq!(r.len(), m, "a row of {} values for {m} objectives", r.len());
            r.iter().all(|x| x.is_finite())
        });
        match row {
            Some(r) => self.costs.extend(r.iter().zip(&self.senses).map(|(&x, s)| s.to_min(x))),
            None => self.costs.extend(std::iter::repeat_n(f64::NAN, m)),
        }
        self.present.push(row.is_some());
        self.cases.push(u32::try_from(case).expect("a case index below 2^32"));
        self.bounds.push([f32::NAN; 2]);
    }

    /// Reserve room for `additional` more rows.
    pub fn reserve(&mut self, additional: usize) {
        self.costs.reserve(additional * self.senses.len());
        self.present.reserve(additional);
        self.cases.reserve(additional);
        self.bounds.reserve(additional);
    }

    /// Add a case from its metrics: feasible when every constraint holds and every
    /// objective's metric is present (see [`objective_row`]).
    pub fn push_metrics(
        &mut self,
        case: u64,
        constraints: &[Constraint],
        objectives: &[Objective],
        metrics: &CaseMetrics,
    ) {
        let row = objective_row(constraints, objectives, metrics);
        self.push_bounded(case, row.as_deref(), first_interval(objectives, metrics));
    }

    /// [`push`](Self::push), with the 95 % interval `bounds` of the first objective's value
    /// (kept for a feasible row).
    pub fn push_bounded(&mut self, case: u64, row: Option<&[f64]>, bounds: Option<[f64; 2]>) {
        self.push(case, row);
        let sense = self.senses.first().copied();
        if let (true, Some(sense), Some([lo, hi])) = (self.present[self.len() - 1], sense, bounds) {
            let (a, b) = (sense.to_min(lo), sense.to_min(hi));
            // Rounded outward to f32 (four bytes a bound keep a million-row table small).
            *self.bounds.last_mut().expect("just pushed") =
                [(a.min(b) as f32).next_down(), (a.max(b) as f32).next_up()];
        }
    }

    /// The 95 % interval of row `i`'s first objective in cost terms, if it has one.
    pub fn bounds(&self, i: usize) -> Option<[f64; 2]> {
        let [lo, hi] = self.bounds[i];
        (lo.is_finite() && hi.is_finite()).then_some([f64::from(lo), f64::from(hi)])
    }

    /// The number of cases (rows).
    pub fn len(&self) -> usize {
        self.present.len()
    }

    /// Whether the table has no rows.
    pub fn is_empty(&self) -> bool {
        self.present.is_empty()
    }

    /// The number of objectives.
    pub fn objectives(&self) -> usize {
        self.senses.len()
    }

    /// The objectives' senses.
    pub fn senses(&self) -> &[Sense] {
        &self.senses
    }

    /// The case index of row `i`.
    pub fn case(&self, i: usize) -> u64 {
        u64::from(self.cases[i])
    }

    /// The objective values of row `i` as given, or `None` if absent.
    pub fn row(&self, i: usize) -> Option<Vec<f64>> {
        self.present[i].then(|| self.cost(i).iter().zip(&self.senses).map(|(&c, s)| s.to_min(c)).collect())
    }

    /// The costs of row `i` (values to minimise: `max` objectives negated).
    pub fn cost(&self, i: usize) -> &[f64] {
        let m = self.senses.len();
        &self.costs[i * m..(i + 1) * m]
    }

    /// The rows with a rank, in row order.
    pub fn present_rows(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.len()).filter(|&i| self.present[i])
    }
}

/// Whether costs `a` dominate costs `b`: no worse anywhere, better somewhere.
pub fn dominates_costs(a: &[f64], b: &[f64]) -> bool {
    let mut better = false;
    for (x, y) in a.iter().zip(b) {
        if x > y {
            return false;
        }
        better |= x < y;
    }
    better
}

/// Whether objective values `a` dominate `b` under `senses`.
pub fn dominates(a: &[f64], b: &[f64], senses: &[Sense]) -> bool {
    let ca: Vec<f64> = a.iter().zip(senses).map(|(&x, s)| s.to_min(x)).collect();
    let cb: Vec<f64> = b.iter().zip(senses).map(|(&x, s)| s.to_min(x)).collect();
    dominates_costs(&ca, &cb)
}

/// Lexicographic order of two cost vectors (finite values).
pub(crate) fn lex(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.partial_cmp(y).unwrap_or(Ordering::Equal))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// The Pareto rank of every row: `Some(1)` for the first front, …, `None` for absent rows.
pub fn ranks(table: &ObjectiveTable) -> Vec<Option<u32>> {
    ranks_compact(table).into_iter().map(|r| (r > 0).then_some(r)).collect()
}

/// [`ranks`] in four bytes a row: the rank, or 0 for an absent row (what a sweep of a million
/// cases keeps in memory).
pub fn ranks_compact(table: &ObjectiveTable) -> Vec<u32> {
    let mut rank = vec![0u32; table.len()];
    let mut order: Vec<u32> = table.present_rows().map(|i| i as u32).collect();
    if table.objectives() == 0 {
        for i in order {
            rank[i as usize] = 1;
        }
        return rank;
    }
    // In the current rayon pool (one thread for `--threads 1`); the order is total, so the
    // result does not depend on the threads.
    use rayon::slice::ParallelSliceMut;
    order.par_sort_unstable_by(|&a, &b| lex(table.cost(a as usize), table.cost(b as usize)).then(a.cmp(&b)));
    if table.objectives() <= 2 {
        // A front's last point (its smallest second cost) dominates a point exactly when some
        // member does: keep only the last point of each front.
        let mut lasts: Vec<u32> = Vec::new();
        for &p in &order {
            let cp = table.cost(p as usize);
            let front = lasts.partition_point(|&q| dominates_costs(table.cost(q as usize), cp));
            if front == lasts.len() {
                lasts.push(p);
            } else {
                lasts[front] = p;
            }
            rank[p as usize] = front as u32 + 1;
        }
        return rank;
    }
    // Front members, in insertion order.
    let mut fronts: Vec<Vec<u32>> = Vec::new();
    for &p in &order {
        let cp = table.cost(p as usize);
        let dominated_by = |front: &Vec<u32>| front.iter().rev().any(|&q| dominates_costs(table.cost(q as usize), cp));
        let (mut lo, mut hi) = (0, fronts.len());
        while lo < hi {
            let mid = (lo + hi) / 2;
            if dominated_by(&fronts[mid]) {
                lo = mid + 1;
            } else {
                hi = mid;
            }
        }
        if lo == fronts.len() {
            fronts.push(Vec::new());
        }
        fronts[lo].push(p);
        rank[p as usize] = lo as u32 + 1;
    }
    rank
}

#[cfg(test)]
mod tests {
    use super::*;

    fn table(senses: &[Sense], rows: &[Option<&[f64]>]) -> ObjectiveTable {
        let mut t = ObjectiveTable::new(senses);
        for (i, r) in rows.iter().enumerate() {
            t.push(i as u64, *r);
        }
        t
    }

    #[test]
    fn hand_built_fronts_with_ties() {
        use Sense::Min;
        // (1,5) (2,3) (4,1) front 1; (2,5) dominated by (1,5) and (2,3); (3,3) by (2,3);
        // duplicates (2,3) share rank 1; (5,5) rank 3; (4,1) and (4,2): (4,1) dominates.
        let rows: [Option<&[f64]>; 9] = [
            Some(&[1.0, 5.0]),
            Some(&[2.0, 3.0]),
            Some(&[4.0, 1.0]),
            Some(&[2.0, 5.0]),
            Some(&[3.0, 3.0]),
            Some(&[2.0, 3.0]),
            None,
            Some(&[5.0, 5.0]),
            Some(&[4.0, 2.0]),
        ];
        let r = ranks(&table(&[Min, Min], &rows));
        assert_eq!(r, vec![Some(1), Some(1), Some(1), Some(2), Some(2), Some(1), None, Some(3), Some(2)]);
        // With the second objective maximised the picture changes.
        let r = ranks(&table(&[Min, Sense::Max], &rows));
        assert_eq!(r, vec![Some(1), Some(3), Some(6), Some(2), Some(4), Some(3), None, Some(3), Some(5)]);
    }

    #[test]
    fn one_and_three_objectives() {
        let rows: [Option<&[f64]>; 4] = [Some(&[3.0]), Some(&[1.0]), Some(&[3.0]), Some(&[2.0])];
        assert_eq!(ranks(&table(&[Sense::Min], &rows)), vec![Some(3), Some(1), Some(3), Some(2)]);
        let rows: [Option<&[f64]>; 4] =
            [Some(&[1.0, 2.0, 3.0]), Some(&[2.0, 2.0, 3.0]), Some(&[3.0, 1.0, 0.0]), Some(&[1.0, 2.0, 3.0])];
        let m = Sense::Min;
        assert_eq!(ranks(&table(&[m, m, m], &rows)), vec![Some(1), Some(2), Some(1), Some(1)]);
        assert_eq!(ranks(&table(&[], &[Some(&[]), None])), vec![Some(1), None]);
    }

    #[test]
    fn negative_zero_equals_zero() {
        let rows: [Option<&[f64]>; 2] = [Some(&[-0.0, 5.0]), Some(&[0.0, 3.0])];
        assert_eq!(ranks(&table(&[Sense::Min, Sense::Min], &rows)), vec![Some(2), Some(1)]);
    }
}

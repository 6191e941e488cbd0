//! Inverse sizing (`bmac size`), beside [`crate::sweep`] and built on its case statuses: the
//! value of one numeric design key that makes the valve close at a target
//! time (or reach a target maximum travel).
//!
//! **Bracketing.** The search starts at the design's value of the key (the *nominal*) and
//! steps outward in ×2 steps on both sides, alternately: `x₀·2, x₀/2, x₀·4, x₀/4, …` (see
//! [`ladder`]), within `--within` or else within the key's hard range (the design layer's
//! rule: a nanometre to a kilometre for lengths, …), and at most [`MAX_DOUBLINGS`] doublings
//! either way (a factor of about a million). Toward zero the last point is zero itself where
//! the range holds it; a value is never stepped across zero. A nominal of zero (or a key the
//! design does not give) starts at 0 and steps to ±1, ±2, ±4, … of the key's unit. A side
//! stops at the first point the design rejects. Where the valve closes at one point and not
//! at its neighbour, the edge is found by bisection and its closing side added as a point (the
//! actuation time jumps to "never" there, so no root is sought across it). The search stops at
//! the first pair of neighbours whose quantities straddle the target, which is then solved by
//! the Illinois variant of regula falsi ([`bracketed_root`]) until the quantity is within
//! [`RELATIVE_TOLERANCE`] of the target (relative), and the value is run once more for its
//! report. With the reduced model each evaluation is exact, so the value is exact to that
//! tolerance.
//!
//! **Cost.** Before the search runs, a *pilot* makes the same search with the reduced model
//! (microseconds a run) and plans, at every value it visits, the run the real search will make
//! there ([`sim::plan`]: the model choice and the work in node-steps). The sum is the search's
//! estimate; over the work limit (`--max-work`, by default the design's `[solver] max_work`)
//! the search is refused before it runs ([`SizeError::SearchBudget`]). The real search plans
//! each run again before making it, and stops the same way should its work pass the limit.
//!
//! When no pair straddles the target, the error gives the range of times (or travels) the
//! points reach, and where the valve never closes.

pub mod budget;
pub mod ladder;

use crate::design::apply::{KeyValue, KeyedDesign};
use crate::design::keys::is_name_key;
use crate::design::DesignInputs;
use crate::numerics::root::{bracketed_root, RootSettings};
use crate::sim::budget::estimated_seconds;
use crate::sim::{self, BeamMode, BudgetExceeded, Fidelity, RunOptions};
use crate::sweep::CaseStatus;
use budget::over_limit;
pub use budget::{ModelCount, SearchCost};
pub use ladder::{ladder, MAX_DOUBLINGS};

/// The root is accepted when `|q − target| ≤ RELATIVE_TOLERANCE · |target|`.
pub const RELATIVE_TOLERANCE: f64 = 1e-9;

/// What to size for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SizeTarget {
    /// Close the gap at this time, s.
    Time(f64),
    /// Reach this maximum tip travel, mm.
    Travel(f64),
}

impl SizeTarget {
    /// The target's value in its unit.
    pub fn value(self) -> f64 {
        match self {
            SizeTarget::Time(t) | SizeTarget::Travel(t) => t,
        }
    }

    /// The quantity's name and unit.
    pub fn quantity(self) -> (&'static str, &'static str) {
        match self {
            SizeTarget::Time(_) => ("actuation time", "s"),
            SizeTarget::Travel(_) => ("maximum tip travel", "mm"),
        }
    }

    fn of(self, e: &Evaluation) -> Option<f64> {
        if !e.status.is_ok() {
            return None;
        }
        match self {
            SizeTarget::Time(_) => e.actuation_time_s,
            SizeTarget::Travel(_) => e.tip_travel_max_mm,
        }
    }
}

/// One run of the design with the key set to `value`.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The key's value, in its unit.
    pub value: f64,
    /// Whether the valve closes.
    pub closes: bool,
    /// Actuation time, s.
    pub actuation_time_s: Option<f64>,
    /// Maximum tip travel, mm.
    pub tip_travel_max_mm: Option<f64>,
    /// Travel beyond the gap, mm.
    pub margin_mm: Option<f64>,
    /// How the run ended.
    pub status: CaseStatus,
    /// What went wrong, if the status is not ok.
    pub detail: Option<String>,
    /// `reduced` (the closed-form front) or `full` (HSMAC).
    pub fidelity: &'static str,
    /// The beam model that ran.
    pub beam_model: &'static str,
}

/// A sized design.
#[derive(Debug, Clone, PartialEq)]
pub struct Sized {
    /// The run at the value found.
    pub evaluation: Evaluation,
    /// Regula falsi iterations.
    pub iterations: usize,
    /// Runs made in all (ladder, edges, root, the final run).
    pub evaluations: usize,
    /// Other pairs of points that straddle the target (approximate values there, by linear
    /// interpolation), in increasing order.
    pub other_roots: Vec<f64>,
    /// Where the ladder started (the nominal value, kept within the range).
    pub nominal: f64,
    /// The range the ladder may cover.
    pub range: (f64, f64),
    /// The pair of points the root was solved in.
    pub bracket: (f64, f64),
    /// What the search ran.
    pub cost: SearchCost,
    /// What the pilot estimated before it ran.
    pub estimate: SearchCost,
    /// The work limit, node-steps.
    pub max_work: f64,
}

/// Why sizing failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SizeError {
    /// The key cannot be sized (unknown, a name, or `within` outside its rule).
    #[error("{0}")]
    Key(String),
    /// A run is over its own work budget.
    #[error(transparent)]
    Budget(#[from] BudgetExceeded),
    /// The search's estimated work is over the limit: refused before it ran (or stopped
    /// before the run that would have passed the limit).
    #[error("{message}")]
    SearchBudget {
        /// The explanation, with the estimate and the limit.
        message: String,
        /// The estimate.
        estimate: SearchCost,
        /// The limit, node-steps.
        max_work: f64,
    },
    /// No value in the range reaches the target.
    #[error("{message}")]
    Unreachable {
        /// The explanation, with the achievable range.
        message: String,
        /// The smallest and largest quantity reached, with the key values: `((q, x), (q, x))`.
        range: Option<((f64, f64), (f64, f64))>,
        /// Runs made.
        evaluations: usize,
        /// What the search ran.
        cost: SearchCost,
    },
    /// The root finder did not meet the tolerance.
    #[error("{0}")]
    NotConverged(String),
}

/// How to search.
pub struct SizeSettings<'a> {
    /// The values to search (`--within`); `None`: the key's hard range.
    pub within: Option<(f64, f64)>,
    /// Run options of every evaluation.
    pub options: &'a RunOptions,
    /// The work limit of the whole search, node-steps; `None`: the design's `[solver] max_work`.
    pub max_work: Option<f64>,
    /// Called once with the estimated number of runs, before the search runs.
    pub start: &'a dyn Fn(u64),
    /// Called after each run of the search.
    pub step: &'a dyn Fn(),
}

/// Size `key` of `keyed`'s design for `target`.
pub fn size(keyed: KeyedDesign, key: &str, target: SizeTarget, settings: &SizeSettings) -> Result<Sized, SizeError> {
    let (nominal, range) = check_request(keyed, key, settings.within)?;
    let max_work = settings.max_work.unwrap_or(keyed.design.inputs.solver.max_work);
    let mut pilot = Search::new(keyed, key, target, settings, true);
    if let Err(e @ (SizeError::Key(_) | SizeError::Budget(_))) = pilot.run(nominal, range) {
        return Err(e);
    }
    let estimate = pilot.cost;
    if estimate.work > max_work {
        return Err(over_limit(key, &estimate, max_work, None));
    }
    (settings.start)(estimate.runs as u64);
    let mut search = Search::new(keyed, key, target, settings, false);
    search.limit = max_work;
    search.estimate = estimate.clone();
    let found = search.run(nominal, range)?;
    Ok(Sized {
        evaluation: found.evaluation,
        iterations: found.iterations,
        evaluations: search.cost.runs,
        other_roots: found.other_roots,
        nominal,
        range,
        bracket: found.bracket,
        cost: search.cost,
        estimate,
        max_work,
    })
}

/// The key must exist and take a continuous number, and `within` must be an interval that
/// the key accepts at both ends. The nominal value (kept within the range) and the range:
/// `within`, or the key's hard range.
fn check_request(keyed: KeyedDesign, key: &str, within: Option<(f64, f64)>) -> Result<(f64, (f64, f64)), SizeError> {
    if !keyed.knows(key) {
        let keys = keyed.keys();
        let hint = crate::design::error::nearest(key, keys.iter().map(String::as_str))
            .map(|k| format!("; did you mean `{k}`?"))
            .unwrap_or_default();
        return Err(SizeError::Key(format!("the design has no key `{key}`{hint}")));
    }
    if is_name_key(key) || matches!(key, "solver.cells" | "solver.beam_nodes") {
        return Err(SizeError::Key(format!("`{key}` does not take a continuous number; size a numeric key")));
    }
    let (value, rule) = match keyed.number(&keyed.design.inputs, key) {
        Ok((v, rule)) => (v, rule),
        // An optional key the design does not give: its rule, and a nominal of zero.
        Err(_) => (0.0, keyed_rule(keyed, key)?),
    };
    let range = match within {
        Some((lo, hi)) => {
            if !(lo.is_finite() && hi.is_finite() && lo < hi) {
                return Err(SizeError::Key(format!("--within must be lo,hi with lo < hi, but is {lo},{hi}")));
            }
            for (end, x) in [("lo", lo), ("hi", hi)] {
                keyed
                    .check(key, KeyValue::Number(x))
                    .map_err(|m| SizeError::Key(format!("--within {end} of `{key}`: {m}")))?;
            }
            (lo, hi)
        }
        None => (rule.min, rule.max),
    };
    let nominal = if within.is_some() || rule.accepts(value) { value.clamp(range.0, range.1) } else { 0.0 };
    Ok((nominal, range))
}

/// The rule of a numeric key the design gives no value for.
fn keyed_rule(keyed: KeyedDesign, key: &str) -> Result<crate::design::rules::Rule, SizeError> {
    let mut inputs = keyed.design.inputs.clone();
    keyed
        .apply(&mut inputs, key, KeyValue::Number(0.0))
        .and_then(|_| keyed.number(&inputs, key))
        .map(|(_, rule)| rule)
        .map_err(|m| SizeError::Key(format!("`{key}` cannot be sized: {m}")))
}

/// A point: the key's value and the target quantity there (`None`: not reached).
type Point = (f64, Option<f64>);
/// A pair of points with quantities that straddle the target, in increasing key value.
type Bracket = ((f64, f64), (f64, f64));

/// Pairs of neighbouring points (sorted by value) that straddle `level`.
fn brackets(points: &[Point], level: f64) -> Vec<Bracket> {
    points.windows(2).filter_map(|w| straddle(w[0], w[1], level)).collect()
}

/// The pair `a`, `b` in increasing key value if both reach quantities that straddle `level`.
fn straddle(a: Point, b: Point, level: f64) -> Option<Bracket> {
    let ((xa, Some(qa)), (xb, Some(qb))) = (a, b) else { return None };
    ((qa - level) * (qb - level) <= 0.0 && qa != qb).then_some(if xa < xb {
        ((xa, qa), (xb, qb))
    } else {
        ((xb, qb), (xa, qa))
    })
}

/// What a search found.
struct Found {
    evaluation: Evaluation,
    iterations: usize,
    other_roots: Vec<f64>,
    bracket: (f64, f64),
}

/// One sizing search: the pilot (quantities of the reduced model; the real runs planned, not
/// made) or the real search (each run planned, checked against the limit, then made).
struct Search<'a> {
    keyed: KeyedDesign<'a>,
    key: &'a str,
    target: SizeTarget,
    options: &'a RunOptions,
    pilot: bool,
    /// The runs so far.
    cost: SearchCost,
    /// The pilot's estimate (for the message of a stop).
    estimate: SearchCost,
    /// The work limit, node-steps (the real search only).
    limit: f64,
    step: &'a dyn Fn(),
    /// The ladder's points, and the closing side of each edge.
    points: Vec<Point>,
}

impl<'a> Search<'a> {
    fn new(
        keyed: KeyedDesign<'a>,
        key: &'a str,
        target: SizeTarget,
        settings: &'a SizeSettings<'a>,
        pilot: bool,
    ) -> Search<'a> {
        Search {
            keyed,
            key,
            target,
            options: settings.options,
            pilot,
            cost: SearchCost::default(),
            estimate: SearchCost::default(),
            limit: f64::INFINITY,
            step: settings.step,
            points: Vec::new(),
        }
    }

    /// Bracket from `nominal` over `range`, solve, and run the value found.
    fn run(&mut self, nominal: f64, range: (f64, f64)) -> Result<Found, SizeError> {
        let level = self.target.value();
        let Some(first) = self.bracket(nominal, range)? else {
            return Err(self.unreachable(range));
        };
        let mut sorted = self.points.clone();
        sorted.sort_by(|p, q| p.0.total_cmp(&q.0));
        sorted.dedup_by(|a, b| a.0 == b.0);
        let other_roots = brackets(&sorted, level)
            .into_iter()
            .filter(|b| *b != first)
            .map(|((xa, qa), (xb, qb))| xa + (level - qa) * (xb - xa) / (qb - qa))
            .collect();
        let (x, iterations) = self.refine(first)?;
        let evaluation = self.eval(x)?;
        let tolerance = RELATIVE_TOLERANCE * level.abs();
        match self.target.of(&evaluation) {
            Some(q) if (q - level).abs() <= tolerance => {}
            q => {
                let (name, unit) = self.target.quantity();
                return Err(SizeError::NotConverged(format!(
                    "the root finder stopped at `{}` = {} with {name} {} {unit}, not within {RELATIVE_TOLERANCE:e} of the target {} {unit} (a jump in the {name} there?)",
                    self.key,
                    g(x),
                    q.map(g).unwrap_or_else(|| "none".into()),
                    g(level)
                )));
            }
        }
        Ok(Found { evaluation, iterations, other_roots, bracket: (first.0 .0, first.1 .0) })
    }

    /// Walk the ladder from `nominal` outward, one point on each side in turn, to the first
    /// pair of neighbours that straddles the target; `None` when both sides end without one.
    fn bracket(&mut self, nominal: f64, range: (f64, f64)) -> Result<Option<Bracket>, SizeError> {
        let level = self.target.value();
        let start = self.point(nominal)?;
        let mut sides = [true, false].map(|up| (ladder(nominal, range, up).into_iter(), start));
        loop {
            let mut moved = false;
            for (xs, previous) in sides.iter_mut() {
                let Some(x) = xs.next() else { continue };
                moved = true;
                let p = match self.keyed.check(self.key, KeyValue::Number(x)).map(|_| self.point(x)) {
                    Ok(Ok(p)) => p,
                    // A value the design rejects ends this side of the ladder.
                    Err(_) | Ok(Err(SizeError::Key(_))) => {
                        xs.by_ref().for_each(drop);
                        continue;
                    }
                    Ok(Err(e)) => return Err(e),
                };
                if let Some(b) = self.pair(*previous, p, level)? {
                    return Ok(Some(b));
                }
                *previous = p;
            }
            if !moved {
                return Ok(None);
            }
        }
    }

    /// The bracket between neighbours `a` and `b`, if they straddle the target; where one
    /// reaches the quantity and the other does not, the edge between them is found first and
    /// the reaching one is paired with it.
    fn pair(&mut self, a: Point, b: Point, level: f64) -> Result<Option<Bracket>, SizeError> {
        if a.1.is_some() == b.1.is_some() {
            return Ok(straddle(a, b, level));
        }
        let edge = self.edge(a, b)?;
        self.points.push(edge);
        Ok(straddle(if a.1.is_some() { a } else { b }, edge, level))
    }

    /// Run `x` and keep it as a point of the ladder.
    fn point(&mut self, x: f64) -> Result<Point, SizeError> {
        let p = (x, self.quantity(x)?);
        self.points.push(p);
        Ok(p)
    }

    fn quantity(&mut self, x: f64) -> Result<Option<f64>, SizeError> {
        Ok(self.target.of(&self.eval(x)?))
    }

    /// Plan the run of the design with the key at `x` and count it; the pilot then runs the
    /// reduced model there, the real search the run planned (unless it would pass the limit).
    fn eval(&mut self, x: f64) -> Result<Evaluation, SizeError> {
        let mut inputs = self.inputs(x)?;
        let spec = inputs.spec();
        let plan = sim::plan(&spec, self.options)?;
        let (flow, beam, work) = (plan.choice.flow, plan.choice.beam, plan.work);
        let seconds = estimated_seconds(work, flow, beam);
        if self.pilot {
            self.cost.add(flow.fidelity(), beam.name(), work, seconds);
            inputs.solver.fidelity = Fidelity::Reduced;
            inputs.solver.beam_mode = BeamMode::QuasiStatic;
            let reduced = inputs.spec();
            let (r, _) = sim::plan(&reduced, self.options)?.run(self.options);
            return Ok(evaluation(x, &reduced, &r));
        }
        if self.cost.work + work > self.limit {
            return Err(over_limit(self.key, &self.estimate, self.limit, Some((&self.cost, work))));
        }
        let (r, _) = plan.run(self.options);
        self.cost.add(r.flow_model.fidelity(), r.beam_model.name(), work, seconds);
        (self.step)();
        Ok(evaluation(x, &spec, &r))
    }

    fn inputs(&self, x: f64) -> Result<DesignInputs, SizeError> {
        let mut inputs = self.keyed.design.inputs.clone();
        self.keyed
            .apply(&mut inputs, self.key, KeyValue::Number(x))
            .map_err(|m| SizeError::Key(format!("`{}` = {}: {m}", self.key, g(x))))?;
        Ok(inputs)
    }

    /// Bisect between a point that reaches the quantity and one that does not, to the edge;
    /// the last point on the reaching side.
    fn edge(&mut self, p: Point, q: Point) -> Result<Point, SizeError> {
        let (reached, not) = if p.1.is_some() { (p, q) } else { (q, p) };
        let (mut a, mut qa, mut b) = (reached.0, reached.1, not.0);
        for _ in 0..60 {
            let m = 0.5 * (a + b);
            if m == a || m == b {
                break;
            }
            match self.quantity(m)? {
                Some(qm) => (a, qa) = (m, Some(qm)),
                None => b = m,
            }
        }
        Ok((a, qa))
    }

    /// The root in `bracket` by the Illinois method, and its iterations.
    fn refine(&mut self, ((xa, qa), (xb, qb)): Bracket) -> Result<(f64, usize), SizeError> {
        let level = self.target.value();
        let tolerance = RELATIVE_TOLERANCE * level.abs();
        if (qa - level).abs() <= tolerance {
            return Ok((xa, 0));
        }
        if (qb - level).abs() <= tolerance {
            return Ok((xb, 0));
        }
        // Illinois wants f(lo) < level <= f(hi): negate a decreasing quantity.
        let sign = if qb > qa { 1.0 } else { -1.0 };
        let settings = RootSettings {
            x_tolerance: 4.0 * f64::EPSILON * xa.abs().max(xb.abs()),
            f_tolerance: tolerance,
            max_iterations: 200,
        };
        let key = self.key;
        let f = |x: f64| -> Result<f64, SizeError> {
            let e = self.eval(x)?;
            match self.target.of(&e) {
                Some(q) => Ok(sign * q),
                None => Err(SizeError::NotConverged(format!(
                    "the valve stops closing at `{key}` = {} inside the bracket [{}, {}]{}",
                    g(x),
                    g(xa),
                    g(xb),
                    e.detail.map(|d| format!(" ({d})")).unwrap_or_default()
                ))),
            }
        };
        let out = bracketed_root(f, (xa, sign * qa), (xb, sign * qb), sign * level, settings)?;
        Ok((out.x, out.iterations))
    }

    /// No pair straddles the target: say what the ladder reached, and where it never closes.
    fn unreachable(&self, (lo, hi): (f64, f64)) -> SizeError {
        let (target, key, level) = (self.target, self.key, self.target.value());
        let (name, unit) = target.quantity();
        let reached = self.points.iter().filter_map(|&(x, q)| q.map(|q| (q, x)));
        let range = reached.fold(None, |acc: Option<((f64, f64), (f64, f64))>, p| match acc {
            None => Some((p, p)),
            Some((a, b)) => Some((if p.0 < a.0 { p } else { a }, if p.0 > b.0 { p } else { b })),
        });
        let xs = self.points.iter().map(|p| p.0);
        let (xmin, xmax) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
        let span = format!("`{key}` in [{}, {}]", g(xmin.max(lo)), g(xmax.min(hi)));
        let mut message = match range {
            Some(((qmin, xmin), (qmax, xmax))) => format!(
                "the target {name} {} {unit} is outside what {span} reaches: {} {unit} (at {}) to {} {unit} (at {})",
                g(level),
                g(qmin),
                g(xmin),
                g(qmax),
                g(xmax)
            ),
            None => {
                format!("the valve never closes for {span}, so no value reaches the target {name} {} {unit}", g(level))
            }
        };
        let never: Vec<f64> = self.points.iter().filter(|p| p.1.is_none()).map(|p| p.0).collect();
        if range.is_some() && !never.is_empty() {
            message.push_str(&self.never_note(&never));
        }
        message.push_str("; widen --within or change the target");
        SizeError::Unreachable { message, range, evaluations: self.cost.runs, cost: self.cost.clone() }
    }

    fn never_note(&self, never: &[f64]) -> String {
        let (what, when) = match self.target {
            SizeTarget::Time(_) => (
                "never closes",
                format!(" by the end of the run, t_end_s = {} s", g(self.keyed.design.inputs.solver.t_end)),
            ),
            SizeTarget::Travel(_) => ("has no trusted travel (the run failed)", String::new()),
        };
        let (lo, hi) = never.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
        format!(
            "; it {what} at {} of the {} values tried ({} to {}){when}",
            never.len(),
            self.points.len(),
            g(lo),
            g(hi)
        )
    }
}

/// The evaluation at `x` of the run `r` of `spec`.
fn evaluation(x: f64, spec: &sim::ValveSpec, r: &sim::RunResult) -> Evaluation {
    let travel = Some(r.tip_travel_max * 1e3).filter(|t| t.is_finite());
    let ok = r.status.is_ok();
    Evaluation {
        value: x,
        closes: r.closes,
        actuation_time_s: r.actuation_time.filter(|_| ok),
        tip_travel_max_mm: travel.filter(|_| ok),
        margin_mm: travel.filter(|_| ok).map(|t| t - spec.gap * 1e3),
        status: CaseStatus::of(&r.status),
        detail: r.status.detail(),
        fidelity: r.flow_model.fidelity(),
        beam_model: r.beam_model.name(),
    }
}

/// A number for messages: up to 10 significant digits, no trailing zeros.
pub fn g(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{}", x + 0.0);
    }
    let digits = (9 - x.abs().log10().floor() as i32).clamp(0, 17) as usize;
    let s = format!("{x:.digits$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

//! Inverse sizing: the value of one numeric design key that makes the valve close at a target
//! time (or reach a target maximum travel).
//!
//! The key is sampled at [`SAMPLES`] + 1 evenly spaced values over `within`. Where the valve
//! closes on one side of a sample interval and not on the other, the edge is found by
//! bisection and its closing side added as a sample (the actuation time jumps to "never"
//! there, so no root is sought across it). The first interval, in increasing key value, whose
//! ends straddle the target is then solved by the Illinois variant of regula falsi
//! ([`bracketed_root`]) until the actuation time is within [`RELATIVE_TOLERANCE`] of the
//! target (relative), and the value is run once more for its report. With the reduced model
//! each evaluation is exact, so the value is exact to that tolerance.
//!
//! When no interval straddles the target, the error gives the range of times (or travels)
//! the samples reach, and where the valve never closes.

use super::parse::is_name_key;
use crate::design::apply::{KeyValue, KeyedDesign};
use crate::numerics::root::{bracketed_root, RootSettings};
use crate::sim::{self, BudgetExceeded, RunOptions};

/// Intervals sampled over `within` before the root is bracketed.
pub const SAMPLES: usize = 64;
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
        if e.status != "ok" {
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
    /// The run's status name.
    pub status: &'static str,
    /// What went wrong, if the status is not ok.
    pub detail: Option<String>,
    /// `reduced` or `full`.
    pub fidelity: &'static str,
}

/// A sized design.
#[derive(Debug, Clone, PartialEq)]
pub struct Sized {
    /// The run at the value found.
    pub evaluation: Evaluation,
    /// Regula falsi iterations.
    pub iterations: usize,
    /// Runs made in all (samples, edges, root, the final run).
    pub evaluations: usize,
    /// Other sample intervals that straddle the target (approximate values there, by linear
    /// interpolation), in increasing order.
    pub other_roots: Vec<f64>,
}

/// Why sizing failed.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SizeError {
    /// The key cannot be sized (unknown, a name, or `within` outside its rule).
    #[error("{0}")]
    Key(String),
    /// A run is over its work budget.
    #[error(transparent)]
    Budget(#[from] BudgetExceeded),
    /// No value in `within` reaches the target.
    #[error("{message}")]
    Unreachable {
        /// The explanation, with the achievable range.
        message: String,
        /// The smallest and largest quantity reached, with the key values: `((q, x), (q, x))`.
        range: Option<((f64, f64), (f64, f64))>,
        /// Runs made.
        evaluations: usize,
    },
    /// The root finder did not meet the tolerance.
    #[error("{0}")]
    NotConverged(String),
}

/// Size `key` of `keyed`'s design for `target`, searching `within` (in the key's unit).
pub fn size(
    keyed: KeyedDesign,
    key: &str,
    target: SizeTarget,
    within: (f64, f64),
    options: &RunOptions,
) -> Result<Sized, SizeError> {
    check_request(keyed, key, within)?;
    let mut search = Search { keyed, key, target, options, evaluations: 0 };
    let (points, never) = search.sample(within)?;
    let level = target.value();
    let brackets = brackets(&points, level);
    let Some(&first) = brackets.first() else {
        return Err(search.unreachable(&points, &never, within));
    };
    let other_roots: Vec<f64> =
        brackets[1..].iter().map(|&((xa, qa), (xb, qb))| xa + (level - qa) * (xb - xa) / (qb - qa)).collect();
    let (x, iterations) = search.refine(first)?;
    let evaluation = search.eval(x)?;
    let tolerance = RELATIVE_TOLERANCE * level.abs();
    match target.of(&evaluation) {
        Some(q) if (q - level).abs() <= tolerance => {}
        q => {
            let (name, unit) = target.quantity();
            return Err(SizeError::NotConverged(format!(
                "the root finder stopped at `{key}` = {} with {name} {} {unit}, not within {RELATIVE_TOLERANCE:e} of the target {} {unit} (a jump in the {name} there?)",
                g(x),
                q.map(g).unwrap_or_else(|| "none".into()),
                g(level)
            )));
        }
    }
    Ok(Sized { evaluation, iterations, evaluations: search.evaluations, other_roots })
}

/// The key must exist, take a continuous number, and accept both ends of `within`.
fn check_request(keyed: KeyedDesign, key: &str, (lo, hi): (f64, f64)) -> Result<(), SizeError> {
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
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(SizeError::Key(format!("--within must be lo,hi with lo < hi, but is {lo},{hi}")));
    }
    for (end, x) in [("lo", lo), ("hi", hi)] {
        keyed.check(key, KeyValue::Number(x)).map_err(|m| SizeError::Key(format!("--within {end} of `{key}`: {m}")))?;
    }
    Ok(())
}

/// A sample: the key's value and the target quantity there (`None`: not reached).
type Point = (f64, Option<f64>);

/// Intervals between neighbouring samples that straddle `level`.
fn brackets(points: &[Point], level: f64) -> Vec<((f64, f64), (f64, f64))> {
    let mut out = Vec::new();
    for w in points.windows(2) {
        if let ((xa, Some(qa)), (xb, Some(qb))) = (w[0], w[1]) {
            if (qa - level) * (qb - level) <= 0.0 && qa != qb {
                out.push(((xa, qa), (xb, qb)));
            }
        }
    }
    out
}

/// One sizing search: the runs it makes, counted.
struct Search<'a> {
    keyed: KeyedDesign<'a>,
    key: &'a str,
    target: SizeTarget,
    options: &'a RunOptions,
    evaluations: usize,
}

impl Search<'_> {
    fn eval(&mut self, x: f64) -> Result<Evaluation, SizeError> {
        self.evaluations += 1;
        evaluate(self.keyed, self.key, x, self.options)
    }

    fn quantity(&mut self, x: f64) -> Result<Option<f64>, SizeError> {
        Ok(self.target.of(&self.eval(x)?))
    }

    /// `SAMPLES + 1` evenly spaced samples, with the closing side of every edge where the valve
    /// stops closing; sorted, and the values at which the target quantity is not reached.
    fn sample(&mut self, (lo, hi): (f64, f64)) -> Result<(Vec<Point>, Vec<f64>), SizeError> {
        let mut points: Vec<Point> = Vec::with_capacity(SAMPLES + 8);
        let mut previous: Option<Point> = None;
        let mut never: Vec<f64> = Vec::new();
        for j in 0..=SAMPLES {
            let x = if j == SAMPLES { hi } else { lo + (hi - lo) * j as f64 / SAMPLES as f64 };
            let q = self.quantity(x)?;
            if q.is_none() {
                never.push(x);
            }
            if let Some(p) = previous.filter(|p| p.1.is_some() != q.is_some()) {
                points.push(self.edge(p, (x, q))?);
            }
            points.push((x, q));
            previous = Some((x, q));
        }
        points.sort_by(|p, q| p.0.total_cmp(&q.0));
        points.dedup_by(|a, b| a.0 == b.0);
        Ok((points, never))
    }

    /// Bisect between a sample that reaches the quantity and one that does not, to the edge;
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
    fn refine(&mut self, ((xa, qa), (xb, qb)): ((f64, f64), (f64, f64))) -> Result<(f64, usize), SizeError> {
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

    /// No sample pair straddles the target: say what the range reaches, and where it never closes.
    fn unreachable(&self, points: &[Point], never: &[f64], (lo, hi): (f64, f64)) -> SizeError {
        let (target, key, level) = (self.target, self.key, self.target.value());
        let (name, unit) = target.quantity();
        let range = points.iter().filter_map(|&(x, q)| q.map(|q| (q, x))).fold(
            None,
            |acc: Option<((f64, f64), (f64, f64))>, p| match acc {
                None => Some((p, p)),
                Some((a, b)) => Some((if p.0 < a.0 { p } else { a }, if p.0 > b.0 { p } else { b })),
            },
        );
        let span = format!("`{key}` in [{}, {}]", g(lo), g(hi));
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
        if range.is_some() && !never.is_empty() {
            message.push_str(&self.never_note(never));
        }
        message.push_str("; widen --within or change the target");
        SizeError::Unreachable { message, range, evaluations: self.evaluations }
    }

    fn never_note(&self, never: &[f64]) -> String {
        let (what, when) = match self.target {
            SizeTarget::Time(_) => (
                "never closes",
                format!(" by the end of the run, t_end_s = {} s", g(self.keyed.design.inputs.solver.t_end)),
            ),
            SizeTarget::Travel(_) => ("has no trusted travel (the run failed)", String::new()),
        };
        format!(
            "; it {what} at {} of the {} sampled values ({} to {}){when}",
            never.len(),
            SAMPLES + 1,
            g(never[0]),
            g(*never.last().expect("not empty")),
        )
    }
}

/// Run `keyed`'s design with `key` set to `x`.
pub fn evaluate(keyed: KeyedDesign, key: &str, x: f64, options: &RunOptions) -> Result<Evaluation, SizeError> {
    let mut inputs = keyed.design.inputs.clone();
    keyed
        .apply(&mut inputs, key, KeyValue::Number(x))
        .map_err(|m| SizeError::Key(format!("`{key}` = {}: {m}", g(x))))?;
    let spec = inputs.spec();
    let (r, _) = sim::plan(&spec, options)?.run(options);
    let travel = Some(r.tip_travel_max * 1e3).filter(|t| t.is_finite());
    let ok = r.status.is_ok();
    Ok(Evaluation {
        value: x,
        closes: r.closes,
        actuation_time_s: r.actuation_time.filter(|_| ok),
        tip_travel_max_mm: travel.filter(|_| ok),
        margin_mm: travel.filter(|_| ok).map(|t| t - spec.gap * 1e3),
        status: r.status.name(),
        detail: r.status.detail(),
        fidelity: r.flow_model.fidelity(),
    })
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

//! Events on a travel curve known at samples and computable anywhere: the first crossing of
//! the gap and the largest travel, refined from the samples by the scalar numerics. Every
//! refinement reports a typed termination; one that stops short of its tolerance makes the run
//! a failed status.

use crate::numerics::maximum::golden_maximum;
use crate::numerics::root::{bracketed_root, RootSettings};
use crate::numerics::Outcome;

use super::result::{Event, Status};

/// Relative tolerance of the event abscissae (time or wetted length).
pub const EVENT_TOLERANCE: f64 = 1e-12;
/// Relative tolerance of the abscissa of a maximum (the value is flat there: its error is the
/// square of this).
pub const MAXIMUM_TOLERANCE: f64 = 1e-8;
/// Local maxima of the samples that are refined (the best by sampled value).
pub const MAXIMA_REFINED: usize = 4;
/// Iteration limit of each refinement.
pub const EVENT_ITERATIONS: usize = 200;

/// A refined event: where, what value, and the refinement's counters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Found {
    /// Abscissa, in the samples' unit.
    pub x: f64,
    /// Value there.
    pub value: f64,
    /// Iterations spent refining.
    pub iterations: usize,
}

fn checked(outcome: Outcome, event: Event, time: impl Fn(f64) -> f64) -> Result<Found, Status> {
    if outcome.termination.is_converged() {
        Ok(Found { x: outcome.x, value: outcome.value, iterations: outcome.iterations })
    } else {
        Err(Status::Event {
            event,
            termination: outcome.termination,
            iterations: outcome.iterations,
            time: time(outcome.x),
        })
    }
}

/// The first crossing of `level` by `f`, bracketed by the first of `samples` (abscissa,
/// value, in increasing abscissa) that reaches it; `None` if none does. `time` maps an
/// abscissa to simulated time for error reports.
pub fn first_crossing(
    f: impl FnMut(f64) -> Result<f64, Status>,
    samples: &[(f64, f64)],
    level: f64,
    time: impl Fn(f64) -> f64,
) -> Result<Option<Found>, Status> {
    let Some(k) = samples.iter().position(|s| s.1 >= level) else { return Ok(None) };
    if k == 0 {
        return Ok(Some(Found { x: samples[0].0, value: samples[0].1, iterations: 0 }));
    }
    let (lo, hi) = (samples[k - 1], samples[k]);
    let scale = hi.0.abs().max(hi.0 - lo.0);
    let settings = RootSettings {
        x_tolerance: EVENT_TOLERANCE * scale,
        f_tolerance: 1e-15 * level.abs(),
        max_iterations: EVENT_ITERATIONS,
    };
    let outcome = bracketed_root(f, lo, hi, level, settings)?;
    checked(outcome, Event::Actuation, time).map(Some)
}

/// The largest value of `f`: every local maximum of `samples` (ends included) refined by
/// golden section between its neighbours; the best of them.
pub fn maximum(
    mut f: impl FnMut(f64) -> Result<f64, Status>,
    samples: &[(f64, f64)],
    time: impl Fn(f64) -> f64,
) -> Result<Found, Status> {
    let n = samples.len();
    let mut best = samples.iter().fold(Found { x: 0.0, value: f64::NEG_INFINITY, iterations: 0 }, |b, s| {
        if s.1 > b.value {
            Found { x: s.0, value: s.1, iterations: 0 }
        } else {
            b
        }
    });
    // Local maxima: no lower than either neighbour and higher than one (the ends count).
    let value = |k: usize| samples.get(k).map_or(f64::NEG_INFINITY, |s| s.1);
    let mut peaks: Vec<usize> = (0..n)
        .filter(|&k| {
            let (left, right) = (if k > 0 { value(k - 1) } else { f64::NEG_INFINITY }, value(k + 1));
            samples[k].1 >= left && samples[k].1 >= right && (samples[k].1 > left || samples[k].1 > right)
        })
        .collect();
    peaks.sort_by(|a, b| samples[*b].1.total_cmp(&samples[*a].1));
    let mut iterations = 0;
    for &k in peaks.iter().take(MAXIMA_REFINED) {
        let (a, b) = (samples[k.saturating_sub(1)].0, samples[(k + 1).min(n - 1)].0);
        if b <= a {
            continue;
        }
        let tolerance = MAXIMUM_TOLERANCE * b.abs().max(b - a);
        let found = checked(golden_maximum(&mut f, (a, b), tolerance, EVENT_ITERATIONS)?, Event::MaximumTravel, &time)?;
        iterations += found.iterations;
        if found.value > best.value {
            best = found;
        }
    }
    Ok(Found { iterations, ..best })
}

/// The first crossing of `level` and the largest value of `f`, from `samples`. A crossing
/// the samples miss because it lies inside a refined maximum (the samples all below `level`,
/// the maximum between two of them above it) is found too, bracketed by that maximum.
pub fn crossing_and_maximum(
    mut f: impl FnMut(f64) -> Result<f64, Status>,
    samples: &[(f64, f64)],
    level: f64,
    time: impl Fn(f64) -> f64,
) -> Result<(Option<Found>, Found), Status> {
    let crossing = first_crossing(&mut f, samples, level, &time)?;
    let best = maximum(&mut f, samples, &time)?;
    if crossing.is_some() || best.value < level {
        return Ok((crossing, best));
    }
    let mut before: Vec<(f64, f64)> = samples.iter().copied().filter(|s| s.0 < best.x).collect();
    before.push((best.x, best.value));
    Ok((first_crossing(f, &before, level, time)?, best))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn crossing_and_maximum_of_a_sine() {
        let f = |x: f64| Ok::<_, Status>(x.sin());
        let samples: Vec<(f64, f64)> =
            (0..=16).map(|k| (3.0 * k as f64 / 16.0, (3.0 * k as f64 / 16.0).sin())).collect();
        let x = first_crossing(f, &samples, 0.5, |x| x).unwrap().unwrap();
        assert!((x.x - std::f64::consts::FRAC_PI_6).abs() < 1e-12);
        let m = maximum(f, &samples, |x| x).unwrap();
        assert!((m.value - 1.0).abs() < 1e-15 && (m.x - std::f64::consts::FRAC_PI_2).abs() < 1e-6);
        assert_eq!(first_crossing(f, &samples, 1.5, |x| x).unwrap(), None);
        // A peak between two samples that both stay below the level still crosses it.
        let coarse = [(0.0, 0.0), (3.0, 3f64.sin())];
        let (crossing, best) = crossing_and_maximum(f, &coarse, 0.99, |x| x).unwrap();
        assert!((crossing.unwrap().x - 0.99f64.asin()).abs() < 1e-12 && best.value > 0.99);
        // A maximum at the end of the samples is found there.
        let rising: Vec<(f64, f64)> = (0..=4).map(|k| (k as f64, k as f64)).collect();
        assert_eq!(maximum(Ok, &rising, |x| x).unwrap().value, 4.0);
    }
}

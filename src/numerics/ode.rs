//! An adaptive Dormand–Prince 5(4) integrator (Dormand and Prince 1980; the coefficients of
//! Hairer, Nørsett and Wanner, *Solving ODEs I*, table 5.2), with local extrapolation.
//!
//! [`step`] takes one step of the embedded pair and returns the fifth-order solution and an
//! error estimate. Two drivers use it:
//! - [`Integrator::advance`] steps with error control to a time, or to the first time a
//!   caller's event function changes sign, located by bisection of the step to a tolerance
//!   (the assay network's fronts);
//! - [`integrate`] steps a two-component state with a relative tolerance and a guard that
//!   stops where the state leaves its valid region (the Richards similarity profile).

/// The right-hand side `f(t, y, dy/dt)`.
pub type Rhs<'a> = dyn FnMut(f64, &[f64], &mut [f64]) + 'a;

/// Butcher tableau of Dormand–Prince 5(4).
const C: [f64; 7] = [0.0, 0.2, 0.3, 0.8, 8.0 / 9.0, 1.0, 1.0];
const A: [[f64; 6]; 7] = [
    [0.0; 6],
    [0.2, 0.0, 0.0, 0.0, 0.0, 0.0],
    [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
    [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
    [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
    [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
    [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
];
const B5: [f64; 7] = [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0, 0.0];
const B4: [f64; 7] =
    [5179.0 / 57600.0, 0.0, 7571.0 / 16695.0, 393.0 / 640.0, -92097.0 / 339200.0, 187.0 / 2100.0, 1.0 / 40.0];

/// One step of size `h` from `(t, y)`: the fifth-order solution and the error estimate.
pub fn step(f: &mut Rhs, t: f64, y: &[f64], h: f64) -> (Vec<f64>, Vec<f64>) {
    let n = y.len();
    let mut k = vec![vec![0.0; n]; 7];
    let mut stage = vec![0.0; n];
    for s in 0..7 {
        for i in 0..n {
            stage[i] = y[i] + h * (0..s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
        }
        f(t + C[s] * h, &stage, &mut k[s]);
    }
    let mut y5 = vec![0.0; n];
    let mut err = vec![0.0; n];
    for i in 0..n {
        let (mut a5, mut a4) = (0.0, 0.0);
        for s in 0..7 {
            a5 += B5[s] * k[s][i];
            a4 += B4[s] * k[s][i];
        }
        y5[i] = y[i] + h * a5;
        err[i] = h * (a5 - a4);
    }
    (y5, err)
}

/// Error-controlled stepping of one ODE system.
#[derive(Debug, Clone)]
pub struct Integrator {
    /// Absolute tolerance per component (the state's scale times the relative tolerance).
    pub atol: Vec<f64>,
    /// The step to try next, s.
    pub h: f64,
    /// Accepted and rejected steps.
    pub steps: (u64, u64),
}

/// Where [`Integrator::advance`] stopped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Stop {
    /// At the requested time.
    Time,
    /// At an event (the event function's sign changed), located to the tolerance.
    Event,
}

impl Integrator {
    /// Advance `(t, y)` to `t_end` or to the first sign change of `event(y)` (from negative to
    /// non-negative), whichever comes first; the event is located to `event_tolerance` in time.
    pub fn advance(
        &mut self,
        f: &mut Rhs,
        event: &dyn Fn(&[f64]) -> f64,
        (t, y): (&mut f64, &mut Vec<f64>),
        t_end: f64,
        event_tolerance: f64,
    ) -> Stop {
        while *t < t_end {
            let h = self.h.min(t_end - *t);
            let (y1, err) = step(f, *t, y, h);
            let norm = err.iter().zip(&self.atol).map(|(e, a)| (e / a).powi(2)).sum::<f64>() / err.len() as f64;
            let norm = norm.sqrt();
            if !norm.is_finite() || norm > 1.0 {
                self.steps.1 += 1;
                let shrink = if norm.is_finite() { (0.9 * norm.powf(-0.2)).max(0.1) } else { 0.1 };
                self.h = h * shrink;
                continue;
            }
            self.steps.0 += 1;
            let grow = if norm > 0.0 { (0.9 * norm.powf(-0.2)).clamp(0.2, 5.0) } else { 5.0 };
            if event(&y1) >= 0.0 {
                let (t_event, y_event) = self.locate(f, event, (*t, y), h, event_tolerance);
                (*t, *y) = (t_event, y_event);
                return Stop::Event;
            }
            *t += h;
            *y = y1;
            self.h = h * grow;
        }
        Stop::Time
    }

    /// The first time in `(t, t + h]` at which `event` reaches zero: bisection of the step.
    fn locate(
        &self,
        f: &mut Rhs,
        event: &dyn Fn(&[f64]) -> f64,
        (t, y): (f64, &[f64]),
        h: f64,
        tolerance: f64,
    ) -> (f64, Vec<f64>) {
        let (mut lo, mut hi) = (0.0, h);
        let mut best = step(f, t, y, h).0;
        for _ in 0..200 {
            if hi - lo <= tolerance {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let y_mid = step(f, t, y, mid).0;
            if event(&y_mid) >= 0.0 {
                hi = mid;
                best = y_mid;
            } else {
                lo = mid;
            }
        }
        (t + hi, best)
    }
}

/// Step control of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Relative tolerance of the local error, on the magnitude of the state.
    pub tolerance: f64,
    /// Largest step.
    pub max_step: f64,
}

/// One step of [`integrate`]: the new state and the error estimate's largest component
/// relative to `tol` times the state's mean magnitude over the step.
fn relative_step(f: &impl Fn(f64, [f64; 2]) -> [f64; 2], t: f64, y: [f64; 2], h: f64, tol: f64) -> ([f64; 2], f64) {
    let mut rhs = |t: f64, y: &[f64], d: &mut [f64]| d.copy_from_slice(&f(t, [y[0], y[1]]));
    let (y5, err) = step(&mut rhs, t, &y, h);
    let y_new = [y5[0], y5[1]];
    let scale = tol * 0.5 * (y[0].abs() + y[1].abs() + y_new[0].abs() + y_new[1].abs()) + 1e-300;
    (y_new, (err[0] / scale).abs().max((err[1] / scale).abs()))
}

/// Integrate `y' = f(t, y)` from `(t0, y0)` to `t1 > t0`, calling `observe` at the start and
/// after every accepted step. `valid(y)` must hold along the way: `Err(t)` where it first
/// failed (or where the step fell below `1e-14`, which only a singularity causes), `Ok(y(t1))`
/// otherwise.
pub fn integrate(
    f: impl Fn(f64, [f64; 2]) -> [f64; 2],
    (t0, y0): (f64, [f64; 2]),
    t1: f64,
    control: Step,
    valid: impl Fn([f64; 2]) -> bool,
    mut observe: impl FnMut(f64, [f64; 2]),
) -> Result<[f64; 2], f64> {
    let (mut t, mut y) = (t0, y0);
    let mut h = control.max_step.min(t1 - t0) * 0.1;
    observe(t, y);
    while t < t1 {
        h = h.min(t1 - t).min(control.max_step);
        let (y_new, err) = relative_step(&f, t, y, h, control.tolerance);
        if err.is_finite() && err <= 1.0 && valid(y_new) {
            t = if t1 - t <= h { t1 } else { t + h };
            y = y_new;
            observe(t, y);
            h *= (0.9 * err.max(1e-10).powf(-0.2)).min(5.0);
        } else {
            h *= if err.is_finite() { (0.9 * err.powf(-0.2)).clamp(0.1, 0.5) } else { 0.1 };
            if h < 1e-14 * (1.0 + t.abs()) {
                return Err(t);
            }
        }
    }
    Ok(y)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exponential_decay_and_its_event() {
        // y' = −y, y(0) = 1: y = e^{−t}; the event y = 0.5 at ln 2.
        let mut f = |_: f64, y: &[f64], d: &mut [f64]| d[0] = -y[0];
        let mut it = Integrator { atol: vec![1e-13], h: 1e-3, steps: (0, 0) };
        let (mut t, mut y) = (0.0, vec![1.0]);
        let stop = it.advance(&mut f, &|y| 0.5 - y[0], (&mut t, &mut y), 10.0, 1e-14);
        assert_eq!(stop, Stop::Event);
        assert!((t - 2f64.ln()).abs() < 1e-11, "{t}");
        let stop = it.advance(&mut f, &|_| -1.0, (&mut t, &mut y), 3.0, 1e-14);
        assert_eq!(stop, Stop::Time);
        assert!((y[0] / (-3.0f64).exp() - 1.0).abs() < 1e-10, "{}", y[0]);
    }

    #[test]
    fn rotation_is_integrated_to_the_tolerance() {
        // y'' = −y as a system: (cos t, −sin t); at t = 10 measured error ~1e-10 with tol 1e-10.
        let y = integrate(
            |_, y| [y[1], -y[0]],
            (0.0, [1.0, 0.0]),
            10.0,
            Step { tolerance: 1e-10, max_step: 1.0 },
            |_| true,
            |_, _| {},
        )
        .unwrap();
        assert!((y[0] - 10f64.cos()).abs() < 1e-8 && (y[1] + 10f64.sin()).abs() < 1e-8, "{y:?}");
    }
}

//! An adaptive Dormand–Prince 5(4) integrator for a two-component ODE (Dormand and Prince
//! 1980; the coefficients of Hairer, Nørsett and Wanner, *Solving ODEs I*, table 5.2), with
//! local extrapolation and a guard that stops where the state leaves its valid region.

/// Step control of [`integrate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Step {
    /// Relative tolerance of the local error, on the magnitude of the state.
    pub tolerance: f64,
    /// Largest step.
    pub max_step: f64,
}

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
/// Fifth-order weights minus the embedded fourth-order ones.
const E: [f64; 7] =
    [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];

/// One Dormand–Prince step of size `h`: the new state and the error estimate's norm relative
/// to the tolerance.
fn step(f: &impl Fn(f64, [f64; 2]) -> [f64; 2], t: f64, y: [f64; 2], h: f64, tol: f64) -> ([f64; 2], f64) {
    let mut k = [[0.0; 2]; 7];
    for i in 0..7 {
        let mut yi = y;
        for (j, kj) in k.iter().enumerate().take(i) {
            for c in 0..2 {
                yi[c] += h * A[i][j] * kj[c];
            }
        }
        k[i] = f(t + C[i] * h, yi);
    }
    let y_new = [0, 1].map(|c| y[c] + h * (0..6).map(|j| A[6][j] * k[j][c]).sum::<f64>());
    let scale = tol * 0.5 * (y[0].abs() + y[1].abs() + y_new[0].abs() + y_new[1].abs()) + 1e-300;
    let err = [0, 1].map(|c| h * (0..7).map(|j| E[j] * k[j][c]).sum::<f64>() / scale);
    (y_new, err[0].abs().max(err[1].abs()))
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
        let (y_new, err) = step(&f, t, y, h, control.tolerance);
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

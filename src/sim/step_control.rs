//! Step-size control of the dynamic finite-difference beam ([`super::dynamic`]): each HHT-α
//! step's local error estimate ([`crate::beam::dynamics::Newmark::local_error`]) is held under a
//! tolerance, so the steps resolve the strip's vibration while it rings and grow once it
//! follows its forcing quasi-statically (docs/model.md, "Step-size control of the dynamic
//! beam").
//!
//! The error of a step is third order in its length, so a step of `Δt` with an estimated
//! error of `r` times the tolerance allows `Δt r^{-1/3}`. The estimate of a vibrating strip
//! swings with the phase of its vibration (it is the change of the acceleration over the
//! step), so the next step is taken from the *largest* error per `Δt³` of the last
//! [`HOLD`] steps, not from the last one alone: the steps follow the envelope of the
//! vibration and are seldom rejected.

/// Fraction of the step the estimate allows that the next step takes.
pub const SAFETY: f64 = 0.9;
/// Largest growth of the step from one accepted step to the next.
pub const MAX_GROWTH: f64 = 2.0;
/// Largest cut of a rejected step.
pub const MAX_CUT: f64 = 0.2;
/// Accepted steps over which the error per `Δt³` is held at its largest.
pub const HOLD: usize = 12;

/// What the controller decided about a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Verdict {
    /// Keep the step; take the next one of this length, s.
    Accept {
        /// The next step, s.
        next: f64,
    },
    /// Discard the step; retry it with this length, s.
    Reject {
        /// The retried step, s.
        retry: f64,
    },
}

/// The controller and its counts.
#[derive(Debug, Clone, PartialEq)]
pub struct StepControl {
    /// Smallest step, s: a step this short is kept whatever its error.
    pub smallest: f64,
    /// Steps accepted.
    pub accepted: u64,
    /// Steps rejected.
    pub rejected: u64,
    /// Error ratio per `Δt³` of the last accepted steps (oldest first), 1/s³.
    recent: std::collections::VecDeque<f64>,
}

impl StepControl {
    /// A controller with no steps taken and the smallest step `smallest`, s.
    pub fn new(smallest: f64) -> StepControl {
        StepControl { smallest, accepted: 0, rejected: 0, recent: std::collections::VecDeque::with_capacity(HOLD) }
    }

    /// Forget the held errors (the forcing has turned a corner: the past says nothing of the
    /// next steps).
    pub fn forget(&mut self) {
        self.recent.clear();
    }

    /// Count a step taken without judging it (the quasi-static mode's).
    pub fn keep(&mut self) {
        self.accepted += 1;
    }

    /// Judge a step of `dt` whose estimated error is `ratio` times the tolerance.
    pub fn judge(&mut self, dt: f64, ratio: f64) -> Verdict {
        if ratio > 1.0 && dt > self.smallest * (1.0 + 1e-9) {
            self.rejected += 1;
            let factor = (SAFETY * ratio.powf(-1.0 / 3.0)).max(MAX_CUT);
            return Verdict::Reject { retry: (dt * factor).max(self.smallest) };
        }
        // A step of the smallest length is kept (its end time rounded, it may be a little over).
        self.accepted += 1;
        if self.recent.len() == HOLD {
            self.recent.pop_front();
        }
        self.recent.push_back(ratio / (dt * dt * dt));
        let held = self.recent.iter().copied().fold(0.0, f64::max);
        let allowed = if held > 0.0 { SAFETY * held.powf(-1.0 / 3.0) } else { f64::INFINITY };
        Verdict::Accept { next: allowed.min(MAX_GROWTH * dt).max(self.smallest) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hands_over_after_a_quiet_period_and_back_at_once() {
        let mut h = Handover::new(0.0);
        assert!(!h.observe(0.5, 0.5, 1.0));
        assert!(!h.observe(0.9, 2.0, 1.0));
        // Quiet for a whole period, but the loud step is still inside it.
        assert!(!h.observe(1.5, 0.5, 1.0));
        assert!(h.observe(1.95, 0.5, 1.0));
        assert_eq!(h.mode, Mode::QuasiStatic);
        assert!(!h.observe(5.0, 0.9, 1.0));
        assert!(h.observe(6.0, 1.5, 1.0));
        assert_eq!(h.mode, Mode::Dynamic);
        // The new dynamic stretch lasts a period at least.
        assert!(!h.observe(6.5, 0.0, 1.0));
        assert!(h.observe(7.0, 0.0, 1.0));
    }

    #[test]
    fn accepts_within_tolerance_and_grows_by_the_cube_root() {
        let mut c = StepControl::new(1e-9);
        // An error of 1/8 of the tolerance allows twice the step, less the safety factor.
        let Verdict::Accept { next } = c.judge(1e-3, 0.125) else { panic!("accepted") };
        assert!((next - 1e-3 * SAFETY * 2.0).abs() < 1e-15);
        // No error now, but the last one is held: the same step again, not the largest growth.
        let Verdict::Accept { next: held } = c.judge(next, 0.0) else { panic!("accepted") };
        assert!((held - next).abs() < 1e-15);
        assert_eq!((c.accepted, c.rejected), (2, 0));
    }

    #[test]
    fn holds_the_largest_error_of_the_recent_steps() {
        let mut c = StepControl::new(1e-9);
        c.judge(1e-3, 1.0);
        for _ in 1..HOLD {
            let Verdict::Accept { next } = c.judge(1e-3, 1e-6) else { panic!("accepted") };
            assert!((next - 1e-3 * SAFETY).abs() < 1e-15);
        }
        // The large error has left the window: the step grows, by at most MAX_GROWTH.
        let Verdict::Accept { next } = c.judge(1e-3, 1e-6) else { panic!("accepted") };
        assert_eq!(next, 2e-3);
        c.forget();
        assert_eq!(c.judge(1e-3, 0.0), Verdict::Accept { next: 2e-3 });
    }

    #[test]
    fn rejects_over_tolerance_and_keeps_the_smallest_step() {
        let mut c = StepControl::new(1e-6);
        let Verdict::Reject { retry } = c.judge(1e-3, 8.0) else { panic!("rejected") };
        assert!((retry - 1e-3 * SAFETY / 2.0).abs() < 1e-15);
        // A huge error cuts by at most 5, never below the smallest step.
        assert_eq!(c.judge(1e-3, 1e12), Verdict::Reject { retry: 2e-4 });
        assert_eq!(c.judge(2e-6, 1e12), Verdict::Reject { retry: 1e-6 });
        assert!(matches!(c.judge(1e-6, 1e12), Verdict::Accept { .. }));
        assert_eq!((c.accepted, c.rejected), (1, 3));
    }
}

/// Which error the dynamic beam's steps are held to.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// The strip's vibration is resolved: the local error of each step ([`StepControl`]).
    Dynamic,
    /// The vibration left is below the threshold: the strip follows its forcing
    /// quasi-statically, and the steps are set by the forcing alone.
    QuasiStatic,
}

/// The hand-over between the two modes, from the estimated amplitude of the strip's
/// vibration after each step: to [`Mode::QuasiStatic`] once it has stayed under the threshold
/// for a whole first bending period, back to [`Mode::Dynamic`] as soon as it is over it or the
/// forcing turns a corner.
#[derive(Debug, Clone, PartialEq)]
pub struct Handover {
    /// The current mode.
    pub mode: Mode,
    /// When the current dynamic stretch began, s.
    since: f64,
    /// The largest amplitude over threshold of the current dynamic stretch, per step, with the
    /// step's time (oldest first).
    window: std::collections::VecDeque<(f64, f64)>,
}

impl Handover {
    /// Start in the dynamic mode at time `t`.
    pub fn new(t: f64) -> Handover {
        Handover { mode: Mode::Dynamic, since: t, window: std::collections::VecDeque::new() }
    }

    /// Back to the dynamic mode at time `t` (a corner of the forcing).
    pub fn restart(&mut self, t: f64) {
        *self = Handover::new(t);
    }

    /// After a step to time `t` whose vibration amplitude is `ratio` times the threshold, with a
    /// first bending period `period`: the mode for the next step, and whether it changed.
    pub fn observe(&mut self, t: f64, ratio: f64, period: f64) -> bool {
        match self.mode {
            Mode::QuasiStatic if ratio > 1.0 => {
                self.restart(t);
                true
            }
            Mode::QuasiStatic => false,
            Mode::Dynamic => {
                self.window.push_back((t, ratio));
                while self.window.front().is_some_and(|&(s, _)| s < t - period) {
                    self.window.pop_front();
                }
                let quiet = self.window.iter().all(|&(_, r)| r <= 1.0);
                if t - self.since >= period && quiet {
                    self.mode = Mode::QuasiStatic;
                    return true;
                }
                false
            }
        }
    }
}

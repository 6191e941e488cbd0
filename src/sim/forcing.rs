//! The flow states the dynamic beam ([`super::dynamic`]) has not stepped past yet: its steps
//! are chosen by their error, not by the flow's steps, so a beam step may end between two flow
//! states (the front and its flux are interpolated linearly there, as between the fixed
//! sub-steps of a flow step before) or span many of them.

use super::coupled;
use super::spec::ValveSpec;

/// A flow state: time, s; front position along the path, m; front flux, m/s.
pub type FlowState = (f64, f64, f64);

/// The flow states from the last one at or before the beam's time on.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Forcing {
    states: Vec<FlowState>,
}

impl Forcing {
    /// Add the flow's newest state (a state no later than the newest is ignored).
    pub fn push(&mut self, state: FlowState) {
        if self.states.last().is_none_or(|last| state.0 > last.0) {
            self.states.push(state);
        }
    }

    /// Forget every state and start again from `states`.
    pub fn reset(&mut self, states: &[FlowState]) {
        self.states = states.to_vec();
    }

    /// Time of the newest state, s (−∞ with none).
    pub fn latest(&self) -> f64 {
        self.states.last().map_or(f64::NEG_INFINITY, |s| s.0)
    }

    /// The newest state.
    pub fn last(&self) -> Option<FlowState> {
        self.states.last().copied()
    }

    /// Front position and flux at time `t`, interpolated linearly between the states around it
    /// (the first or last state outside them).
    pub fn at(&self, t: f64) -> (f64, f64) {
        let k = self.states.partition_point(|s| s.0 < t);
        if k == 0 || k == self.states.len() {
            let s = self.states[k.min(self.states.len() - 1)];
            return (s.1, s.2);
        }
        let ((t0, f0, q0), (t1, f1, q1)) = (self.states[k - 1], self.states[k]);
        let r = (t - t0) / (t1 - t0);
        (f0 + r * (f1 - f0), q0 + r * (q1 - q0))
    }

    /// The first flow state in `(after, before]` next to a change of the strip's wetting
    /// regime (dry, wetting, fully wet): the corners of the interpolated forcing where the
    /// front reaches the strip or its end, which a step must not straddle.
    pub fn regime_change(&self, spec: &ValveSpec, after: f64, before: f64) -> Option<f64> {
        let regime = |f: f64| {
            let l = coupled::wetted(spec, f);
            (l > 0.0) as u8 + (l >= spec.strip_length) as u8
        };
        self.states
            .windows(2)
            .filter(|w| regime(w[0].1) != regime(w[1].1))
            .find_map(|w| [w[0].0, w[1].0].into_iter().find(|&t| t > after && t <= before))
    }

    /// The times of the two states around `t` (`t` at or after the first), or the newest state
    /// twice if `t` is not before it.
    pub fn interval(&self, t: f64) -> (f64, f64) {
        let k = self.states.partition_point(|s| s.0 <= t);
        match (self.states.get(k.saturating_sub(1)), self.states.get(k)) {
            (Some(a), Some(b)) => (a.0, b.0),
            _ => (self.latest(), self.latest()),
        }
    }

    /// Forget the states no longer needed once the beam has reached time `t`.
    pub fn trim(&mut self, t: f64) {
        let keep = self.states.partition_point(|s| s.0 <= t).saturating_sub(1);
        self.states.drain(..keep);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolates_between_states_and_trims_behind_the_beam() {
        let mut f = Forcing::default();
        for s in [(0.0, 0.0, 1.0), (1.0, 2.0, 3.0), (3.0, 4.0, 3.0)] {
            f.push(s);
        }
        f.push((2.0, 9.0, 9.0));
        assert_eq!(f.at(0.5), (1.0, 2.0));
        assert_eq!(f.at(2.0), (3.0, 3.0));
        assert_eq!(f.at(-1.0), (0.0, 1.0));
        assert_eq!(f.at(5.0), (4.0, 3.0));
        f.trim(1.5);
        assert_eq!(f.states.len(), 2);
        assert_eq!(f.at(1.5), (2.5, 3.0));
        assert_eq!(f.latest(), 3.0);
    }
}

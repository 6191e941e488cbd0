//! Timing helpers shared by the benches (each bench includes this file as a module).

use std::time::Instant;

/// The shortest of `reps` timed calls of `f`, s: the least disturbed by other jobs on a shared
/// machine.
pub fn best(reps: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

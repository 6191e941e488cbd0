//! Timing helpers shared by the benches (each bench includes this file as a module).

use std::time::Instant;

/// The shortest of `reps` timed calls of `f`, s: the least disturbed by other jobs on a shared
/// machine.
#[allow(dead_code)] // each bench includes this file and uses what it needs
pub fn best(reps: usize, mut f: impl FnMut()) -> f64 {
    (0..reps)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64()
        })
        .fold(f64::INFINITY, f64::min)
}

/// The median of timed calls of `f`, s: at least 5 calls, then more until `budget_s` has
/// passed (at most 200).
#[allow(dead_code)] // each bench includes this file and uses what it needs
pub fn median_time(mut f: impl FnMut(), budget_s: f64) -> f64 {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < 5 || (start.elapsed().as_secs_f64() < budget_s && times.len() < 200) {
        let t = Instant::now();
        f();
        times.push(t.elapsed().as_secs_f64());
    }
    times.sort_by(f64::total_cmp);
    times[times.len() / 2]
}

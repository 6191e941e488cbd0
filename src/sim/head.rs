//! The liquid's head on the curled strip (docs/model.md, "The head on the curled strip").
//!
//! Darcy's law integrated from the strip's feed point to its front weighs the capillary
//! pressure against `ρ g H`, `H` the height of the front above the feed point. The closed form
//! of [`crate::flow::washburn`] takes `H` on the straight, undeformed strip (`l sin α`). The
//! strip curls, so its wetted points rise or fall: with the weight `g` in the strip's frame
//! (along, across), the height of a point is `−g·r/|g|`, and the head gains
//!
//! `δ(l) = −ρ g·(d(front) − d(feed))`, `d(s) = r(s) − (s, 0)`,
//!
//! the displacement of the quasi-static shape at wetted length `l` (the clamp feeds `s = 0`
//! and the front is at `s = l`; the tip feeds `s = L` and the front is at `L − l`; the feed
//! point moves with the strip, and the channels before it keep their own inclines). The shape
//! at wetted length `l` does not depend on when the front got there, so the two-way coupling
//! is an ODE in the front position whose right side needs the shape at each front: the front's
//! time is a quadrature of `φA (R + r l)/(c − g l − δ(l))`, with `δ` interpolated at
//! Chebyshev points of the wetted length.

use crate::beam::statics::{StaticFailure, StaticSolver};
use crate::flow::strip_head::HeadProfile;
use crate::flow::WashburnPath;
use crate::numerics::chebyshev::{lobatto_points, Chebyshev};

use crate::flow::FeedPath;

use super::spec::{FeedSide, ValveSpec};
use super::strip::StripModel;

/// Degree of the interpolant of the extra head over the wetted length.
pub const DEGREE: usize = 10;
/// Shorter intervals tried when the shape fails at a point (the strip buckles, say).
const RETRIES: usize = 4;

/// The front of `spec`'s path with the head of the strip's quasi-static deformation, when
/// the weight acts on the strip (otherwise the closed form as it is), fed by the design's sample.
pub fn front(spec: &ValveSpec, strip: &StripModel, statics: &StaticSolver) -> WashburnPath {
    front_on(&spec.path, spec.inlet_pressure, strip, statics).with_sample(spec.sample_volume)
}

/// [`front`] of the path `path` with the inlet head `inlet_pressure`, Pa.
pub fn front_on(path: &FeedPath, inlet_pressure: f64, strip: &StripModel, statics: &StaticSolver) -> WashburnPath {
    let front = WashburnPath::new(path, inlet_pressure);
    match profile_on(path, strip, statics) {
        Some(extra) => front.with_strip_head(extra),
        None => front,
    }
}

/// The extra loss of drive `δ(l)`, Pa, over the wetted length; `None` without weight. Where
/// the shape fails at some wetted length, the interpolant covers the wetted lengths below the
/// last point that did not, and holds its last value past it (the run reports the failure there).
pub fn profile(spec: &ValveSpec, strip: &StripModel, statics: &StaticSolver) -> Option<HeadProfile> {
    profile_on(&spec.path, strip, statics)
}

fn profile_on(path: &FeedPath, strip: &StripModel, statics: &StaticSolver) -> Option<HeadProfile> {
    let g = strip.gravity();
    if g == [0.0, 0.0] {
        return None;
    }
    let density = path.strip().medium.density;
    let mut end = strip.length;
    for _ in 0..=RETRIES {
        match Chebyshev::try_from_fn(0.0, end, DEGREE, |l| extra_head(strip, statics, g, density, l)) {
            Ok(p) => return Some(p),
            Err(failed_at) => {
                let points = lobatto_points(0.0, end, DEGREE);
                end = points.iter().copied().take_while(|&l| l < failed_at).last().filter(|&l| l > 0.0)?;
            }
        }
    }
    None
}

/// `δ(l) = −ρ g·(d(front) − d(feed))` of the shape at wetted length `l`, Pa; the wetted length
/// itself when the shape fails.
fn extra_head(strip: &StripModel, statics: &StaticSolver, g: [f64; 2], density: f64, l: f64) -> Result<f64, f64> {
    if l <= 0.0 {
        return Ok(0.0);
    }
    let shape = statics.solve(&strip.profile(l, 0.0)).map_err(|_: StaticFailure| l)?;
    let displacement = |s: f64| {
        let p = shape.pose_at(s);
        [p.x - s, p.z]
    };
    let (front, feed) = match strip.feed_side {
        FeedSide::Clamp => (displacement(l), [0.0, 0.0]),
        FeedSide::Tip => (displacement(strip.length - l), displacement(strip.length)),
    };
    Ok(-density * (g[0] * (front[0] - feed[0]) + g[1] * (front[1] - feed[1])))
}

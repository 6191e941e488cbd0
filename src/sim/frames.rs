//! The strip's state at one time, for exporters (VTK animations, shape plots): stations on the
//! centreline and, between them, the paper's saturation, modulus and hygro strain, the
//! curvature and the bending stress at the faces of each layer. Only a run that is asked for
//! frames builds them.
//!
//! The stations lie at the beam's nodes (the reduced model: `[solver] beam_nodes` uniform
//! nodes) and at every piece boundary of the shape, so the wetting front is a station. The
//! reference line is the strip's geometric centreline, halfway through the laminate.

use crate::beam::kinematics::{ArcPiece, Pose};
use crate::beam::profile::StripProfile;
use crate::materials::Laminate;

/// A point of the centreline.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Station {
    /// Arc length from the clamp, m.
    pub s: f64,
    /// Along the undeformed strip, m.
    pub x: f64,
    /// Across it, toward the tape, m.
    pub z: f64,
    /// Rotation toward the tape, rad.
    pub theta: f64,
}

/// The state of the strip between two stations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct IntervalState {
    /// Paper saturation.
    pub saturation: f64,
    /// Paper Young's modulus, Pa.
    pub paper_modulus: f64,
    /// Paper hygro strain.
    pub hygro_strain: f64,
    /// Curvature, 1/m.
    pub curvature: f64,
    /// Bending stress `[[tape free face, tape at the interface], [paper at the interface,
    /// paper free face]]`, Pa.
    pub stresses: [[f64; 2]; 2],
}

/// The strip at one time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct StripFrame {
    /// Time, s.
    pub time: f64,
    /// Wetted strip length, m.
    pub wetted_length: f64,
    /// Stations, clamp first.
    pub stations: Vec<Station>,
    /// Between consecutive stations.
    pub intervals: Vec<IntervalState>,
}

impl StripFrame {
    /// The tip of the reference line.
    pub fn tip(&self) -> Station {
        self.stations.last().copied().unwrap_or_default()
    }
}

/// The frame at `time` of a strip of `laminate` with `profile`, whose centreline is `pieces`,
/// sampled at `nodes` uniform nodes plus the pieces' boundaries; `saturation(s)` gives the
/// paper's saturation at arc length `s`.
pub fn frame(
    laminate: &Laminate,
    profile: &StripProfile,
    pieces: &[ArcPiece],
    nodes: usize,
    (time, wetted_length): (f64, f64),
    saturation: impl Fn(f64) -> f64,
) -> StripFrame {
    let length: f64 = pieces.iter().map(|p| p.length).sum();
    let h = length / nodes.max(2).saturating_sub(1) as f64;
    let mut cuts: Vec<f64> = (0..nodes.max(2)).map(|i| (i as f64 * h).min(length)).collect();
    let mut s = 0.0;
    for p in pieces {
        s += p.length;
        cuts.push(s.min(length));
    }
    cuts.sort_by(f64::total_cmp);
    cuts.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * length);
    let mut stations = Vec::with_capacity(cuts.len());
    let mut intervals = Vec::with_capacity(cuts.len());
    let (mut pose, mut k, mut start, mut at) = (Pose::default(), 0, 0.0, 0.0);
    stations.push(Station::default());
    for &cut in &cuts[1..] {
        while k + 1 < pieces.len() && at >= start + pieces[k].length - 1e-15 * length {
            start += pieces[k].length;
            k += 1;
        }
        let curvature = pieces[k].curvature;
        pose = pose.advance(cut - at, curvature);
        let mid = 0.5 * (at + cut);
        intervals.push(interval(laminate, profile, mid, curvature, pose.theta, saturation(mid)));
        stations.push(Station { s: cut, x: pose.x, z: pose.z, theta: pose.theta });
        at = cut;
    }
    StripFrame { time, wetted_length, stations, intervals }
}

/// `frame` moved by a dynamic deviation: `delta(s)` the change of `(x, z, θ)` at arc length
/// `s`, `curvature(s)` the change of the curvature; the layers' stresses follow it.
pub fn deviated(
    mut frame: StripFrame,
    laminate: &Laminate,
    profile: &StripProfile,
    delta: impl Fn(f64) -> [f64; 3],
    curvature: impl Fn(f64) -> f64,
) -> StripFrame {
    for st in &mut frame.stations {
        let [dx, dz, dt] = delta(st.s);
        (st.x, st.z, st.theta) = (st.x + dx, st.z + dz, st.theta + dt);
    }
    for (k, iv) in frame.intervals.iter_mut().enumerate() {
        let (a, b) = (frame.stations[k], frame.stations[k + 1]);
        let mid = 0.5 * (a.s + b.s);
        let theta = 0.5 * (a.theta + b.theta);
        *iv = interval(laminate, profile, mid, iv.curvature + curvature(mid), theta, iv.saturation);
    }
    frame
}

/// The state of the interval around arc length `s`, at rotation `theta`.
fn interval(laminate: &Laminate, profile: &StripProfile, s: f64, curvature: f64, theta: f64, a: f64) -> IntervalState {
    let section = laminate.section_at(a);
    let [vx, vz] = profile.resultant_beyond(s);
    let compression = profile.piece_at(s).compression;
    let axial = (vx - compression) * theta.cos() + vz * theta.sin();
    IntervalState {
        saturation: a,
        paper_modulus: laminate.paper.modulus_at(a),
        hygro_strain: laminate.paper.hygro_strain_at(a, &laminate.fluid),
        curvature,
        stresses: section.layer_stresses(curvature, axial),
    }
}

//! Synthetic strip frames for the VTK tests and benchmark: the reduced model's shape, an exact
//! circular arc of curvature `kappa` behind the wetting front and a straight tangent ahead of
//! it, with a station exactly at the front.

#![allow(dead_code)]

use bmac::output::vtk::{Frame, Interval, LayerStress, Pad, Section, Station};

/// The seed-like section: 5 mm wide, 180 µm paper, 60 µm tape, reference line 90 µm above
/// the tape's free face; 2 + 2 cells through, 4 across.
pub fn section() -> Section {
    Section {
        width: 5e-3,
        paper_thickness: 180e-6,
        tape_thickness: 60e-6,
        ref_height: 90e-6,
        paper_cells: 2,
        tape_cells: 2,
        width_cells: 4,
    }
}

/// Strip length, m.
pub const LENGTH: f64 = 30e-3;

/// The pad: 3 mm gap, under the last 10 mm of the strip.
pub fn pad() -> Pad {
    Pad { near_face: 3e-3, x_min: 20e-3, x_max: 32e-3, thickness: 0.5e-3 }
}

/// Reference-line station at arc length `s` for curvature `kappa` behind the front `s_front`.
pub fn station(s: f64, kappa: f64, s_front: f64) -> Station {
    let arc = |s: f64| {
        if kappa.abs() < 1e-12 {
            (s, 0.0)
        } else {
            ((kappa * s).sin() / kappa, (1.0 - (kappa * s).cos()) / kappa)
        }
    };
    if s <= s_front {
        let (x, z) = arc(s);
        Station { s, x, z, theta: kappa * s }
    } else {
        let (xf, zf) = arc(s_front);
        let th = kappa * s_front;
        Station { s, x: xf + (s - s_front) * th.cos(), z: zf + (s - s_front) * th.sin(), theta: th }
    }
}

/// Known per-interval values: saturation 1 behind the front and 0 ahead, modulus and hygro
/// strain from the saturation, curvature `kappa` behind the front, stresses linear in the
/// interval index (tape free face `1 MPa·(i+1)`, tape bond `3 MPa·(i+1)`, paper bond
/// `−2 MPa·(i+1)`, paper free face `−6 MPa·(i+1)`).
pub fn interval(i: usize, wet: bool, kappa: f64) -> Interval {
    let sat = if wet { 1.0 } else { 0.0 };
    let f = (i + 1) as f64;
    Interval {
        saturation: sat,
        paper_modulus_pa: 2.0e9 - 1.5e9 * sat,
        hygro_strain: 0.004 * sat,
        curvature_per_m: if wet { kappa } else { 0.0 },
        stress: LayerStress {
            tape_free_face: 1e6 * f,
            tape_interface: 3e6 * f,
            paper_interface: -2e6 * f,
            paper_free_face: -6e6 * f,
        },
    }
}

/// Fill `frame` with `n` equal intervals over [`LENGTH`], plus a station at the front
/// `s_front` (unless it falls on one), curvature `kappa` behind the front.
pub fn fill_frame(frame: &mut Frame, time: f64, n: usize, kappa: f64, s_front: f64) {
    frame.clear();
    frame.time = time;
    for i in 0..=n {
        let s = LENGTH * i as f64 / n as f64;
        let prev = frame.stations.last().map_or(f64::NEG_INFINITY, |st| st.s);
        if prev < s_front - 1e-12 && s_front < s - 1e-12 {
            frame.stations.push(station(s_front, kappa, s_front));
        }
        frame.stations.push(station(s, kappa, s_front));
    }
    for i in 0..frame.stations.len() - 1 {
        let mid = 0.5 * (frame.stations[i].s + frame.stations[i + 1].s);
        frame.intervals.push(interval(i, mid < s_front, kappa));
    }
}

/// A frame of `n` intervals.
pub fn frame(time: f64, n: usize, kappa: f64, s_front: f64) -> Frame {
    let mut f = Frame::default();
    fill_frame(&mut f, time, n, kappa, s_front);
    f
}

/// The animation used by the tests: the front runs over the strip in `frames` steps of 0.5 s
/// while the wet curvature grows to `kappa_end`.
pub fn animation(frames: usize, n: usize, kappa_end: f64) -> impl Iterator<Item = Frame> {
    (0..frames).map(move |k| {
        let u = if frames > 1 { k as f64 / (frames - 1) as f64 } else { 1.0 };
        frame(0.5 * k as f64, n, kappa_end * u, LENGTH * u)
    })
}

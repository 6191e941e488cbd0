//! How many bytes an animation folder will take, estimated before solving from what the
//! encoder really writes: [`animation_bytes`] encodes a representative frame and the pad with
//! [`crate::output::vtk`]'s own encoder, with the same meshing and the same compression as
//! `bmac run --vtk`, and scales it by the number of frames. [`check_animation_budget`] refuses
//! an output over [`MAX_ANIMATION_BYTES`] with the estimate, the limit and the flags to change.
//!
//! The uncompressed size is exact up to the few digits of each frame's time and tip (the
//! arrays' sizes depend only on the station count). The zlib size depends on the values: the
//! representative frame is half wet and curled, like most frames of a run (a dry, flat frame
//! compresses about a third smaller), so the estimate is within about 10 % of the bytes written
//! by the reduced, quasi-static and dynamic models (`tests/run_animation.rs`,
//! `vtk_budget_estimate_matches_the_bytes_written`).

use crate::output::animation::AnimationOptions;
use crate::output::vtk::{self, Compression, Frame, Interval, LayerStress, Pad, Section, Station};

/// Largest total size of the VTK files one command may write, bytes (1 GiB).
pub const MAX_ANIMATION_BYTES: f64 = 1024.0 * 1024.0 * 1024.0;

/// The zlib level of `--vtk-zlib`: level 1 encodes a 200-node frame in about 2.6 ms against
/// 13 ms at level 6, for files 10 % larger (`cargo bench --bench run_outputs`).
pub const ZLIB_LEVEL: u32 = 1;

/// Stations above which the representative frame is encoded at two smaller sizes and the
/// size extrapolated linearly (the encoded size is linear in the station count).
const LARGEST_ENCODED: usize = 1025;

/// Estimated bytes of an animation folder of `frames` frames of `stations` stations each
/// (`[solver] beam_nodes + 1`: the beam nodes and the wetting front), written with the
/// default meshing of [`AnimationOptions`], zlib-compressed at [`ZLIB_LEVEL`] when `zlib`:
/// the frames, the pad and the `.pvd`. A pure function, for `bmac run --vtk` and for the
/// animations of ranked sweep designs (multiply by their number).
pub fn animation_bytes(stations: usize, frames: usize, zlib: bool) -> f64 {
    let compression = if zlib { Compression::Zlib { level: ZLIB_LEVEL } } else { Compression::None };
    let section = representative_section();
    let stations = stations.max(2);
    let frame = if stations <= LARGEST_ENCODED {
        frame_bytes(&section, stations, compression)
    } else {
        let (a, b) = (LARGEST_ENCODED / 2 + 1, LARGEST_ENCODED);
        let (fa, fb) = (frame_bytes(&section, a, compression), frame_bytes(&section, b, compression));
        fb + (fb - fa) * (stations - b) as f64 / (b - a) as f64
    };
    let pad = Pad { near_face: 3e-3, x_min: 18e-3, x_max: 22e-3, thickness: 0.5e-3 };
    let pad_bytes = vtk::pad_vtu(&section, &pad, compression).map_or(0, |b| b.len()) as f64;
    frames as f64 * (frame + pvd_bytes_per_frame()) + pad_bytes + pvd_bytes(0)
}

/// A section like the seed strip's, meshed as `bmac run --vtk` meshes it.
fn representative_section() -> Section {
    let mesh = AnimationOptions::default();
    Section {
        width: 4e-3,
        paper_thickness: 220e-6,
        tape_thickness: 58e-6,
        ref_height: 139e-6,
        paper_cells: mesh.paper_cells,
        tape_cells: mesh.tape_cells,
        width_cells: mesh.width_cells,
    }
}

/// Bytes of one encoded representative frame of `n` stations.
fn frame_bytes(section: &Section, n: usize, compression: Compression) -> f64 {
    vtk::frame_vtu(section, &representative_frame(n), compression).map_or(0, |b| b.len()) as f64
}

/// A 20 mm strip, wet and curled over its first half (curvature 150 /m) and dry and straight
/// beyond, with a full-precision time and tip, stresses that vary along the strip, and the
/// wetting front on a station.
fn representative_frame(n: usize) -> Frame {
    let (length, front, kappa) = (20e-3, 10e-3, 150.0);
    let stations = (0..n)
        .map(|i| {
            let s = length * i as f64 / (n - 1) as f64;
            let wet = s.min(front);
            let (theta, x, z) = ((kappa * wet), (kappa * wet).sin() / kappa, (1.0 - (kappa * wet).cos()) / kappa);
            let dry = s - wet;
            Station { s, x: x + dry * theta.cos(), z: z + dry * theta.sin(), theta }
        })
        .collect::<Vec<_>>();
    let intervals = stations
        .windows(2)
        .map(|w| {
            let mid = 0.5 * (w[0].s + w[1].s);
            let (a, k) = if mid < front { (1.0, kappa) } else { (0.0, 0.0) };
            let m = (length - mid) / length;
            Interval {
                saturation: a,
                paper_modulus_pa: if a > 0.0 { 2.0e7 } else { 1.1e9 },
                hygro_strain: 8.0e-3 * a,
                curvature_per_m: k,
                stress: LayerStress {
                    tape_free_face: -1.7e6 * m * m - 3.1e5 * a,
                    tape_interface: 1.3e6 * m * m + 2.2e5 * a,
                    paper_interface: -0.9e6 * m - 1.9e5 * a,
                    paper_free_face: 0.7e6 * m + 2.9e5 * a,
                },
            }
        })
        .collect();
    Frame { time: 1.0 / 3.0 + 17.0, stations, intervals }
}

/// Bytes of a `.pvd` listing `frames` frames with the pad.
fn pvd_bytes(frames: usize) -> f64 {
    let entries: Vec<(f64, String)> =
        (0..frames).map(|k| (123.456_789_012_345_67 + k as f64, "strip_000000.vtu".to_string())).collect();
    vtk::pvd_xml(&entries, Some("strip_pad.vtu")).len() as f64
}

/// What each frame adds to the `.pvd`.
fn pvd_bytes_per_frame() -> f64 {
    pvd_bytes(1) - pvd_bytes(0)
}

/// An animation output over [`MAX_ANIMATION_BYTES`], refused before solving.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error(
    "the VTK output would write about {megabytes:.0} MB ({what}), over the limit of {limit_megabytes:.0} MB; ask for fewer frames (--vtk-frames, --vtk-every, --vtk-until){zlib_advice} or lower [solver] beam_nodes"
)]
pub struct AnimationTooLarge {
    /// The estimate, MB.
    pub megabytes: f64,
    /// The limit, MB.
    pub limit_megabytes: f64,
    /// What was asked for.
    pub what: String,
    /// `, or add --vtk-zlib (…)` when the output is uncompressed.
    pub zlib_advice: String,
}

/// Refuse `animations` animations of `frames` frames of `stations` stations each if together
/// they would write more than [`MAX_ANIMATION_BYTES`]; returns the estimate, bytes.
pub fn check_animation_budget(
    stations: usize,
    frames: usize,
    zlib: bool,
    animations: usize,
) -> Result<f64, AnimationTooLarge> {
    let bytes = animations as f64 * animation_bytes(stations, frames, zlib);
    if bytes <= MAX_ANIMATION_BYTES {
        return Ok(bytes);
    }
    let each = if animations == 1 { String::new() } else { format!("{animations} animations of ") };
    let zlib_advice = if zlib {
        String::new()
    } else {
        let ratio = animation_bytes(stations, frames, false) / animation_bytes(stations, frames, true);
        format!(", add --vtk-zlib (about {ratio:.0} times smaller)")
    };
    Err(AnimationTooLarge {
        megabytes: bytes / 1e6,
        limit_megabytes: MAX_ANIMATION_BYTES / 1e6,
        what: format!(
            "{each}{frames} frames of {stations} stations, {}",
            if zlib { "zlib-compressed" } else { "uncompressed" }
        ),
        zlib_advice,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The uncompressed size is the encoder's own: a frame of the same station count differs
    /// only in the digits of its time and tip and the attributes' digits (under 200 bytes).
    #[test]
    fn uncompressed_frames_match_the_encoder_to_the_byte_count() {
        let section = representative_section();
        for n in [2, 41, 201, 1025, 3001] {
            let per_frame = animation_bytes(n, 2, false) - animation_bytes(n, 1, false);
            let mut frame = representative_frame(n);
            frame.time = 2.0;
            let actual = vtk::frame_vtu(&section, &frame, Compression::None).unwrap().len() as f64;
            // Above LARGEST_ENCODED the size is extrapolated: 226 bytes off at 3001 stations.
            assert!(
                (per_frame - actual).abs() < 200f64.max(1e-4 * actual),
                "{n} stations: {per_frame} estimated, {actual} encoded"
            );
        }
    }

    #[test]
    fn the_estimate_grows_with_frames_and_zlib_is_smaller() {
        let (one, many) = (animation_bytes(201, 1, false), animation_bytes(201, 5000, false));
        // The measurement: about 800 kB a frame at 200 beam nodes.
        assert!((many / 5000.0 - 806e3).abs() < 0.02 * 806e3, "{}", many / 5000.0);
        assert!(one < many);
        let z = animation_bytes(201, 5000, true);
        assert!(z < many / 5.0 && z > many / 12.0, "{z} vs {many}");
    }

    #[test]
    fn over_the_limit_is_refused_with_the_estimate_limit_and_flags() {
        assert!(check_animation_budget(201, 100, false, 1).is_ok());
        let e = check_animation_budget(201, 5000, false, 1).unwrap_err();
        let text = e.to_string();
        assert!(e.megabytes > 3000.0 && e.megabytes < 5000.0, "{text}");
        for want in ["1074 MB", "--vtk-frames", "--vtk-every", "--vtk-until", "--vtk-zlib", "beam_nodes"] {
            assert!(text.contains(want), "{want} in {text}");
        }
        let e = check_animation_budget(201, 5000, true, 3).unwrap_err();
        assert!(!e.to_string().contains("add --vtk-zlib") && e.to_string().contains("3 animations"), "{e}");
    }
}

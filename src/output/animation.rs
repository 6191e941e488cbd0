//! A run's strip frames as a VTK animation folder: the output times to ask the simulation
//! for, the conversion of each [`StripFrame`] to a [`vtk::Frame`], the counterpart pad, and
//! [`write_run_animation`], which streams the frames into an [`AnimationWriter`].
//!
//! Formatting only: every number written (stations, saturation, modulus, hygro strain,
//! curvature, layer stresses) comes from the simulation's frames; this module copies and
//! names them, and places the pad from the design's gap and the frames' tip positions.
//!
//! ```no_run
//! # fn demo(spec: &bmac::sim::ValveSpec) -> Result<(), Box<dyn std::error::Error>> {
//! use bmac::output::animation::{frame_times, write_run_animation, AnimationOptions, FrameSpacing};
//! use bmac::sim::{self, Request, RunOptions};
//! let request = Request {
//!     frame_times: frame_times(spec.t_end, FrameSpacing::Count(100))?,
//!     frame_at_actuation: true,
//!     ..Request::default()
//! };
//! let options = RunOptions { request, ..RunOptions::default() };
//! let (result, recording) = sim::plan(spec, &options)?.run(&options);
//! let frames: Vec<_> = recording.frames.iter().collect();
//! let summary =
//!     write_run_animation("run/vtk".as_ref(), spec, result.actuation_time, &frames, &AnimationOptions::default())?;
//! println!("{} frames in {}", summary.frames.len(), summary.pvd.display());
//! # Ok(()) }
//! ```

use std::path::{Path, PathBuf};

use crate::output::vtk::{
    self, AnimationSummary, AnimationWriter, Compression, Interval, LayerStress, Pad, Section, VtkError, VtkOptions,
};
use crate::sim::frames::StripFrame;
use crate::sim::ValveSpec;

/// Largest number of frames [`frame_times`] gives (about 30 GB of uncompressed `.vtu` files at
/// 200 beam nodes; the simulation's output budget usually refuses far fewer).
pub const MAX_FRAMES: usize = 100_000;

/// Two times closer than this, relative, are the same output time.
const SAME_TIME: f64 = 1e-12;

/// How the output times of an animation are spaced over `[0, until]`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FrameSpacing {
    /// `n ≥ 2` evenly spaced times `until·k/(n−1)`, `k = 0 … n−1`, both ends included.
    Count(usize),
    /// Every `dt` seconds from 0: `k·dt` for every `k` with `k·dt ≤ until`.
    Every(f64),
}

/// The output times of an animation over `[0, until]`, increasing and distinct. With
/// [`FrameSpacing::Count`]`(n)` the times are exactly the simulation's series times of
/// `n − 1` samples ([`crate::sim::Request::series`]`(until, n − 1)`), so a frame and a series
/// row of the same time can be compared. The actuation frame is added by the simulation
/// (`Request::frame_at_actuation`), not here.
pub fn frame_times(until: f64, spacing: FrameSpacing) -> Result<Vec<f64>, FrameError> {
    if !(until.is_finite() && until > 0.0) {
        return Err(FrameError::Until(until));
    }
    match spacing {
        FrameSpacing::Count(n) => {
            if !(2..=MAX_FRAMES).contains(&n) {
                return Err(FrameError::Count(n));
            }
            let intervals = n - 1;
            Ok((0..n).map(|k| until * k as f64 / intervals as f64).collect())
        }
        FrameSpacing::Every(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(FrameError::Every(dt));
            }
            let last = (until / dt * (1.0 + SAME_TIME)).floor();
            if last + 1.0 > MAX_FRAMES as f64 {
                return Err(FrameError::TooMany { every: dt, until, frames: last + 1.0 });
            }
            Ok((0..=last as usize).map(|k| (k as f64 * dt).min(until)).collect())
        }
    }
}

/// Why an animation has no frame times.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FrameError {
    /// An end time that is not positive and finite.
    #[error("the animation's end time must be positive and finite, not {0}")]
    Until(f64),
    /// Too few or too many frames.
    #[error("an animation needs 2 to {MAX_FRAMES} frames, not {0}")]
    Count(usize),
    /// A frame interval that is not positive and finite.
    #[error("the frame interval must be positive and finite, not {0} s")]
    Every(f64),
    /// An interval that makes too many frames.
    #[error("a frame every {every} s over {until} s is {frames} frames, more than {MAX_FRAMES}")]
    TooMany {
        /// The interval, s.
        every: f64,
        /// The end time, s.
        until: f64,
        /// The frames it makes.
        frames: f64,
    },
}

/// How a run's animation is meshed and written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct AnimationOptions {
    /// Compression, overwriting and the file stem.
    pub vtk: VtkOptions,
    /// Cells through the paper (at least 2).
    pub paper_cells: usize,
    /// Cells through the tape (at least 2).
    pub tape_cells: usize,
    /// Cells across the width (at least 4).
    pub width_cells: usize,
}

impl Default for AnimationOptions {
    fn default() -> Self {
        AnimationOptions { vtk: VtkOptions::default(), paper_cells: 2, tape_cells: 2, width_cells: 4 }
    }
}

impl AnimationOptions {
    /// Default meshing, with `compression` and `overwrite`.
    pub fn new(compression: Compression, overwrite: bool) -> Self {
        AnimationOptions { vtk: VtkOptions { compression, overwrite, ..VtkOptions::default() }, ..Self::default() }
    }
}

/// The strip's cross-section for the VTK mesh: the laminate's width and layer thicknesses, and
/// the frames' reference line at the laminate's geometric mid-thickness (as
/// [`crate::sim::frames`] places its stations).
pub fn run_section(spec: &ValveSpec, options: &AnimationOptions) -> Section {
    let lam = &spec.laminate;
    Section {
        width: lam.width,
        paper_thickness: lam.paper.thickness,
        tape_thickness: lam.tape.thickness,
        ref_height: 0.5 * (lam.paper.thickness + lam.tape.thickness),
        paper_cells: options.paper_cells,
        tape_cells: options.tape_cells,
        width_cells: options.width_cells,
    }
}

/// Whether two output times are the same.
fn same_time(a: f64, b: f64) -> bool {
    (a - b).abs() <= SAME_TIME * a.abs().max(b.abs())
}

/// The frame at the actuation time, if the valve closes and there is one.
pub fn actuation_frame<'a>(frames: &[&'a StripFrame], actuation_time: Option<f64>) -> Option<&'a StripFrame> {
    let t = actuation_time?;
    frames.iter().copied().find(|f| f.time == t).or_else(|| frames.iter().copied().find(|f| same_time(f.time, t)))
}

/// The counterpart the tip closes on: its near face at the gap above the flat strip's facing
/// surface ([`ValveSpec::pad_height`] above the reference line, the mid-plane), centred in `x` on the tip of the actuation frame (or, if the valve
/// does not close, of the frame whose tip travels farthest), 0.2 strip lengths long and 0.025
/// strip lengths thick. (The model has no contact: a strip that keeps curling after actuation
/// passes through the pad in the animation.)
pub fn run_pad(spec: &ValveSpec, frames: &[&StripFrame], actuation_time: Option<f64>) -> Pad {
    let length = spec.strip_length;
    let tip_x = actuation_frame(frames, actuation_time)
        .or_else(|| frames.iter().copied().max_by(|a, b| a.tip().z.total_cmp(&b.tip().z)))
        .map_or(length, |f| f.tip().x);
    Pad {
        near_face: spec.pad_height(),
        x_min: tip_x - 0.1 * length,
        x_max: tip_x + 0.1 * length,
        thickness: 0.025 * length,
    }
}

/// Fill `out` with `frame`, reusing `out`'s allocations: the same stations, and per interval
/// the saturation, paper modulus, hygro strain, curvature and the four face stresses.
pub fn to_vtk_frame(frame: &StripFrame, out: &mut vtk::Frame) {
    out.clear();
    out.time = frame.time;
    out.stations.extend_from_slice(&frame.stations);
    out.intervals.extend(frame.intervals.iter().map(|iv| {
        let [[tape_free_face, tape_interface], [paper_interface, paper_free_face]] = iv.stresses;
        Interval {
            saturation: iv.saturation,
            paper_modulus_pa: iv.paper_modulus,
            hygro_strain: iv.hygro_strain,
            curvature_per_m: iv.curvature,
            stress: LayerStress { tape_free_face, tape_interface, paper_interface, paper_free_face },
        }
    }));
}

/// The frames to write, in time order, one per output time: of frames whose times coincide
/// (the actuation time landing on a requested time), the one at exactly `actuation_time` is
/// kept, else the first.
pub fn distinct_frames<'a>(frames: &[&'a StripFrame], actuation_time: Option<f64>) -> Vec<&'a StripFrame> {
    let mut sorted: Vec<&StripFrame> = frames.to_vec();
    sorted.sort_by(|a, b| a.time.total_cmp(&b.time));
    let mut out: Vec<&StripFrame> = Vec::with_capacity(sorted.len());
    for f in sorted {
        match out.last_mut() {
            Some(last) if same_time(last.time, f.time) => {
                if Some(f.time) == actuation_time && Some(last.time) != actuation_time {
                    *last = f;
                }
            }
            _ => out.push(f),
        }
    }
    out
}

/// Write the animation of a run's `frames` to `dir`: `strip.pvd`, `strip_NNNNNN.vtu` (one per
/// distinct time, in time order) and `strip_pad.vtu` (see [`run_pad`]). Frames are converted
/// and written one at a time (one [`vtk::Frame`] buffer in memory); the `.pvd` is rewritten
/// after each, so an interrupted write leaves an animation that opens. Existing files are
/// replaced only with `options.vtk.overwrite`. For `bmac run --vtk`, and for the sweeps'
/// animations of ranked designs.
pub fn write_run_animation(
    dir: &Path,
    spec: &ValveSpec,
    actuation_time: Option<f64>,
    frames: &[&StripFrame],
    options: &AnimationOptions,
) -> Result<AnimationSummary, VtkError> {
    let frames = distinct_frames(frames, actuation_time);
    if frames.is_empty() {
        return Err(VtkError::NoFrames);
    }
    let pad = run_pad(spec, &frames, actuation_time);
    let mut writer = AnimationWriter::create(dir, run_section(spec, options), Some(pad), options.vtk.clone())?;
    let mut buffer = vtk::Frame::default();
    for frame in frames {
        to_vtk_frame(frame, &mut buffer);
        writer.push(&buffer)?;
    }
    writer.finish()
}

/// An animation's `.vtu` files in memory.
#[derive(Debug, Clone, PartialEq)]
pub struct VtuFiles {
    /// `(time, bytes)` of each frame, in time order.
    pub frames: Vec<(f64, Vec<u8>)>,
    /// The pad's file.
    pub pad: Vec<u8>,
}

/// The `.vtu` files that [`write_run_animation`] writes, in memory: each distinct frame in
/// time order, and the pad. The same section, pad and encoder, so the bytes are the files'
/// (the Python API's `bmac.animation`).
pub fn run_animation_vtus(
    spec: &ValveSpec,
    actuation_time: Option<f64>,
    frames: &[&StripFrame],
    options: &AnimationOptions,
) -> Result<VtuFiles, VtkError> {
    let frames = distinct_frames(frames, actuation_time);
    if frames.is_empty() {
        return Err(VtkError::NoFrames);
    }
    let (section, pad) = (run_section(spec, options), run_pad(spec, &frames, actuation_time));
    let compression = options.vtk.compression;
    let mut buffer = vtk::Frame::default();
    let mut out = Vec::with_capacity(frames.len());
    for frame in frames {
        to_vtk_frame(frame, &mut buffer);
        out.push((frame.time, vtk::frame_vtu(&section, &buffer, compression)?));
    }
    Ok(VtuFiles { frames: out, pad: vtk::pad_vtu(&section, &pad, compression)? })
}

/// Whether `name` is a frame file of an animation with file stem `stem` (`STEM_NNNNNN.vtu`).
fn is_frame_file(name: &str, stem: &str) -> bool {
    name.strip_prefix(stem)
        .and_then(|r| r.strip_prefix('_'))
        .and_then(|r| r.strip_suffix(".vtu"))
        .is_some_and(|n| n.len() == 6 && n.bytes().all(|b| b.is_ascii_digit()))
}

/// The files of an animation with file stem `stem` already in `dir` (its `.pvd`, pad and
/// frames, from this or an earlier run), sorted; empty if `dir` does not exist.
pub fn animation_files(dir: &Path, stem: &str) -> Vec<PathBuf> {
    let Ok(entries) = std::fs::read_dir(dir) else { return Vec::new() };
    let (pvd, pad) = (format!("{stem}.pvd"), format!("{stem}_pad.vtu"));
    let mut out: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .filter(|e| {
            let name = e.file_name();
            let name = name.to_string_lossy();
            name == pvd || name == pad || is_frame_file(&name, stem)
        })
        .map(|e| e.path())
        .collect();
    out.sort();
    out
}

/// Remove the frame files of `summary`'s stem in its folder that it does not list (left by an
/// earlier, longer animation in the same folder, which the new `.pvd` no longer names).
/// Returns how many were removed.
pub fn remove_stale_frames(summary: &AnimationSummary, stem: &str) -> std::io::Result<usize> {
    let Some(dir) = summary.pvd.parent() else { return Ok(0) };
    let mut removed = 0;
    for path in animation_files(dir, stem) {
        let is_frame = path.file_name().is_some_and(|n| is_frame_file(&n.to_string_lossy(), stem));
        if is_frame && !summary.frames.iter().any(|(_, p)| *p == path) {
            std::fs::remove_file(&path)?;
            removed += 1;
        }
    }
    Ok(removed)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::frames::{IntervalState, Station};

    fn frame(time: f64, tip_x: f64, tip_z: f64) -> StripFrame {
        StripFrame {
            time,
            wetted_length: 0.0,
            stations: vec![Station::default(), Station { s: 0.02, x: tip_x, z: tip_z, theta: 0.3 }],
            intervals: vec![IntervalState {
                saturation: 0.5,
                paper_modulus: 2e8,
                hygro_strain: 4e-3,
                curvature: 40.0,
                stresses: [[1.0, 2.0], [3.0, 4.0]],
            }],
        }
    }

    #[test]
    fn count_spacing_equals_the_series_times() {
        let t = frame_times(300.0, FrameSpacing::Count(101)).unwrap();
        assert_eq!(t, crate::sim::Request::series(300.0, 100));
        assert_eq!(frame_times(2.0, FrameSpacing::Count(2)).unwrap(), vec![0.0, 2.0]);
        assert!(frame_times(2.0, FrameSpacing::Count(1)).is_err());
        assert!(frame_times(2.0, FrameSpacing::Count(MAX_FRAMES + 1)).is_err());
        assert!(frame_times(0.0, FrameSpacing::Count(10)).is_err());
        assert!(frame_times(f64::NAN, FrameSpacing::Count(10)).is_err());
    }

    #[test]
    fn every_spacing_includes_an_end_that_is_a_multiple() {
        assert_eq!(frame_times(1.0, FrameSpacing::Every(0.25)).unwrap(), vec![0.0, 0.25, 0.5, 0.75, 1.0]);
        let t = frame_times(0.3, FrameSpacing::Every(0.1)).unwrap();
        assert_eq!(t.len(), 4, "{t:?}");
        assert_eq!(*t.last().unwrap(), 0.3);
        assert_eq!(frame_times(1.0, FrameSpacing::Every(0.4)).unwrap(), vec![0.0, 0.4, 0.8]);
        assert!(frame_times(1.0, FrameSpacing::Every(0.0)).is_err());
        assert!(frame_times(1.0, FrameSpacing::Every(-1.0)).is_err());
        assert!(frame_times(300.0, FrameSpacing::Every(1e-9)).is_err());
    }

    #[test]
    fn conversion_copies_every_value() {
        let f = frame(1.5, 0.019, 0.003);
        let mut out = vtk::Frame::default();
        out.stations.push(Station::default()); // stale content is cleared
        to_vtk_frame(&f, &mut out);
        assert_eq!(out.time, 1.5);
        assert_eq!(out.stations.len(), 2);
        assert_eq!(out.stations[1], Station { s: 0.02, x: 0.019, z: 0.003, theta: 0.3 });
        assert_eq!(
            out.intervals,
            vec![Interval {
                saturation: 0.5,
                paper_modulus_pa: 2e8,
                hygro_strain: 4e-3,
                curvature_per_m: 40.0,
                stress: LayerStress {
                    tape_free_face: 1.0,
                    tape_interface: 2.0,
                    paper_interface: 3.0,
                    paper_free_face: 4.0
                },
            }]
        );
    }

    #[test]
    fn duplicate_times_keep_the_actuation_frame() {
        let a = frame(0.0, 0.02, 0.0);
        let b = frame(1.0, 0.019, 0.0029);
        let act = frame(1.0 + 1e-14, 0.0189, 0.003);
        let c = frame(2.0, 0.018, 0.005);
        let all = [&c, &b, &act, &a];
        let kept = distinct_frames(&all, Some(act.time));
        let times: Vec<f64> = kept.iter().map(|f| f.time).collect();
        assert_eq!(times, vec![0.0, act.time, 2.0]);
        let kept = distinct_frames(&all, None);
        assert_eq!(kept.len(), 3);
        assert_eq!(kept[1].time, 1.0);
    }

    #[test]
    fn frame_files_are_recognised_by_stem_and_six_digits() {
        assert!(is_frame_file("strip_000012.vtu", "strip"));
        assert!(!is_frame_file("strip_pad.vtu", "strip"));
        assert!(!is_frame_file("strip_00012.vtu", "strip"));
        assert!(!is_frame_file("other_000012.vtu", "strip"));
        assert!(!is_frame_file("strip_000012.vtu.tmp", "strip"));
    }
}

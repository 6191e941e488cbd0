//! VTK animations of the strip for ParaView, pyvista and meshio: one `.vtu` file per output
//! time, a static `.vtu` of the counterpart pad, and a `.pvd` collection with the true times.
//!
//! This module formats data it is handed; it computes no physics. The simulation fills a
//! [`Frame`] per output time (the stations of the reference line and the per-interval fields,
//! stresses included) and pushes it to an [`AnimationWriter`]:
//!
//! ```no_run
//! use bmac::output::vtk::{AnimationWriter, Frame, Interval, Pad, Section, Station, VtkOptions};
//! let section = Section {
//!     width: 5e-3, paper_thickness: 180e-6, tape_thickness: 60e-6, ref_height: 90e-6,
//!     paper_cells: 2, tape_cells: 2, width_cells: 4,
//! };
//! let pad = Pad { near_face: 3e-3, x_min: 20e-3, x_max: 32e-3, thickness: 0.5e-3 };
//! let mut writer = AnimationWriter::create("run/vtk".as_ref(), section, Some(pad), VtkOptions::default())?;
//! let mut frame = Frame::default();
//! for step in 0..3 {
//!     frame.clear();
//!     frame.time = step as f64 * 0.5;
//!     for i in 0..=100 {
//!         let s = i as f64 * 0.3e-3;
//!         frame.stations.push(Station { s, x: s, z: 0.0, theta: 0.0 });
//!     }
//!     frame.intervals.resize(100, Interval::default());
//!     writer.push(&frame)?; // writes strip_00000N.vtu, then rewrites strip.pvd
//! }
//! let summary = writer.finish()?;
//! # Ok::<(), bmac::output::vtk::VtkError>(())
//! ```
//!
//! # Geometry
//!
//! Coordinates are SI metres: `x` along the undeformed strip from the clamp, `y` across the
//! width (centred, `y ∈ [−w/2, w/2]`), `z` across the strip toward the **tape** side. The strip
//! is drawn as 3-D hexahedra (`VTK_HEXAHEDRON`, 12) with its true layer thicknesses and width:
//! [`Section::tape_cells`] cells through the tape, [`Section::paper_cells`] through the paper,
//! [`Section::width_cells`] across the width, and one cell along the length per interval
//! between consecutive [`Station`]s. Put a station exactly at the wetting front and the front
//! falls on a cell face.
//!
//! A material point at section height `ζ` (0 at the tape's free face, growing through the tape
//! into the paper) and width coordinate `y`, at a station `(x, z, θ)` of the reference line,
//! sits at `(x − (h_ref − ζ)·sin θ, y, z + (h_ref − ζ)·cos θ)`; its undeformed position is
//! `(s, y, h_ref − ζ)`. So the tape's free face is on the `+z` (concave) side, and `θ` turns
//! the strip toward `+z`. Points are shared by neighbouring cells; every cell has a positive
//! Jacobian as long as each layer point stays on the convex side of its centre of curvature
//! (`1 − κ·(h_ref − ζ) > 0`, true for any physical strip).
//!
//! # Arrays
//!
//! Strip frames (`STEM_NNNNNN.vtu`):
//!
//! | where | name | meaning |
//! |---|---|---|
//! | cell | `layer` (UInt8) | 0 paper, 1 tape (the pad file has 2) |
//! | cell | `saturation` | paper cells: the interval's paper saturation; tape cells: NaN |
//! | cell | `paper_modulus_pa` | paper cells: the interval's paper modulus, Pa; tape cells: NaN |
//! | cell | `hygro_strain` | paper cells: the interval's hygroscopic strain; tape cells: NaN |
//! | cell | `curvature_per_m` | the interval's curvature, 1/m (every cell of the section) |
//! | cell | `bending_stress_pa` | bending stress at the cell's centre height, Pa, linear in `ζ` within a layer between the layer's two face values (each layer its own) |
//! | point | `displacement_m` (3 components) | deformed − undeformed position, m (pyvista `warp_by_vector`, ParaView *Warp By Vector* / glyphs) |
//! | field | `TimeValue` (1 tuple) | the frame's time, s |
//! | field | `TipPosition` (3 components, 1 tuple) | the reference line's tip, `(x, 0, z)` of the last station, m |
//!
//! All arrays are Float64 except `layer`. `TimeValue` is what ParaView reads as the time of
//! a single file (and what `pyvista.read(f).field_data["TimeValue"]` returns); the `.pvd`
//! carries the same times for the collection. `TipPosition` lets a client compare the tip
//! with a run's JSON exactly: the reference line is generally not a row of mesh points (it lies
//! inside a layer), but it lies on the straight tip face of the mesh, which the client can check.
//!
//! The pad (`STEM_pad.vtu`, static, written once by [`AnimationWriter::create`]) is one box
//! whose face nearest the strip lies at `z = near_face`, `x ∈ [x_min, x_max]`, spanning 1.2
//! times the strip's width; it has `layer` = 2 and zero `displacement_m`, and no other arrays.
//! A run puts the near face at its gap above the flat strip's facing surface (the tape's free
//! face, `h_ref` above the reference line): the valve closes when the tip's corner on that face
//! reaches the pad, so at actuation that corner touches the pad's near face.
//!
//! # Files
//!
//! `.vtu` UnstructuredGrid, inline binary (base64), little-endian, UInt64 headers,
//! uncompressed by default or zlib ([`Compression::Zlib`]). The `.pvd` lists every frame as
//! `part="0"` and the pad as `part="1"` at every time, in time order, and is rewritten
//! atomically after every frame, so an interrupted run still opens. Every file goes through
//! [`crate::files::write_atomic`]: nothing is replaced unless [`VtkOptions::overwrite`].
//! Frames may be pushed in any time order but times must be distinct; only the list of
//! (time, file name) is kept in memory, never the frames.
//!
//! The XML is encoded here directly (no library type leaks out of this module, so the
//! encoder can be swapped): vtkio 0.7.0-rc2's writer is several times over the time budget
//! and cannot write field data (see the encoder notes in the source). vtkio is the independent reader
//! in the round-trip tests; meshio and pyvista read the files in `tests/vtk_clients.rs`.
//!
//! The module's parts: the frame, section, pad and option types here; `mesh` (the strip's and
//! the pad's hexahedra and arrays), `encode` (the VTK XML encoder) and `pvd` (the `.pvd`
//! collection and the [`AnimationWriter`] that writes a folder frame by frame).

use std::path::PathBuf;

use crate::files::atomic::WriteError;

mod encode;
mod mesh;
mod pvd;
#[cfg(test)]
mod tests;

pub use mesh::{frame_vtu, pad_vtu};
pub use pvd::{pvd_xml, write_animation, AnimationSummary, AnimationWriter};

/// Why a VTK file was not written.
#[derive(Debug, thiserror::Error)]
pub enum VtkError {
    /// The section, frame, pad or options are not usable.
    #[error("invalid VTK input: {0}")]
    Invalid(String),
    /// `finish` was called before any frame was pushed.
    #[error("no frame was written, so there is no animation")]
    NoFrames,
    /// The VTK library failed to encode a file.
    #[error("cannot encode VTK data: {0}")]
    Encode(String),
    /// Writing a file failed (or it exists and overwriting was not allowed).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The output folder could not be created.
    #[error("cannot create {}: {source}", path.display())]
    Dir {
        /// The folder.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
}

/// The strip's cross-section and how finely it is meshed. SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Section {
    /// Strip width, m.
    pub width: f64,
    /// Paper thickness, m.
    pub paper_thickness: f64,
    /// Tape thickness, m.
    pub tape_thickness: f64,
    /// Height of the beam's reference line above the tape's free face, m (`h_ref`).
    pub ref_height: f64,
    /// Cells through the paper (at least 2).
    pub paper_cells: usize,
    /// Cells through the tape (at least 2).
    pub tape_cells: usize,
    /// Cells across the width (at least 4).
    pub width_cells: usize,
}

impl Section {
    fn validate(&self) -> Result<(), VtkError> {
        for (name, v) in
            [("width", self.width), ("paper_thickness", self.paper_thickness), ("tape_thickness", self.tape_thickness)]
        {
            if !(v.is_finite() && v > 0.0) {
                return Err(VtkError::Invalid(format!("section {name} must be positive and finite, not {v}")));
            }
        }
        if !self.ref_height.is_finite() {
            return Err(VtkError::Invalid(format!("section ref_height must be finite, not {}", self.ref_height)));
        }
        if self.paper_cells < 2 || self.tape_cells < 2 || self.width_cells < 4 {
            return Err(VtkError::Invalid(format!(
                "section needs at least 2 cells through each layer and 4 across the width, not {} paper, {} tape, {} width",
                self.paper_cells, self.tape_cells, self.width_cells
            )));
        }
        if self.paper_cells > 64 || self.tape_cells > 64 || self.width_cells > 256 {
            return Err(VtkError::Invalid("section has more than 64 cells through a layer or 256 across".into()));
        }
        Ok(())
    }

    /// `ζ` of point level `k` (0 at the tape's free face).
    fn zeta(&self, k: usize) -> f64 {
        if k <= self.tape_cells {
            self.tape_thickness * k as f64 / self.tape_cells as f64
        } else {
            self.tape_thickness + self.paper_thickness * (k - self.tape_cells) as f64 / self.paper_cells as f64
        }
    }
}

/// A station of the reference line (arc length strictly increasing along a frame): the
/// simulation's own type, so frames pass to the writer without a copy.
pub use crate::sim::frames::Station;

/// Bending stress at the four layer faces of a section, Pa. Within a layer the stress is
/// linear in `ζ`, so the writer interpolates between a layer's two faces.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct LayerStress {
    /// Tape, at its free face (`ζ = 0`).
    pub tape_free_face: f64,
    /// Tape, at the bond (`ζ = t_tape`).
    pub tape_interface: f64,
    /// Paper, at the bond (`ζ = t_tape`).
    pub paper_interface: f64,
    /// Paper, at its free face (`ζ = t_tape + t_paper`).
    pub paper_free_face: f64,
}

/// Fields on the interval between two consecutive stations.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Interval {
    /// Paper saturation (0 dry … 1 saturated).
    pub saturation: f64,
    /// Paper Young's modulus, Pa.
    pub paper_modulus_pa: f64,
    /// Hygroscopic strain of the paper.
    pub hygro_strain: f64,
    /// Curvature of the reference line, 1/m.
    pub curvature_per_m: f64,
    /// Bending stress at the layer faces.
    pub stress: LayerStress,
}

/// The strip at one output time.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Time, s.
    pub time: f64,
    /// Stations of the reference line from the clamp to the tip (at least 2).
    pub stations: Vec<Station>,
    /// One per interval between consecutive stations (`stations.len() − 1`).
    pub intervals: Vec<Interval>,
}

impl Frame {
    /// Empty the frame, keeping its allocations, to fill it again.
    pub fn clear(&mut self) {
        self.time = 0.0;
        self.stations.clear();
        self.intervals.clear();
    }

    fn validate(&self) -> Result<(), VtkError> {
        if !self.time.is_finite() {
            return Err(VtkError::Invalid(format!("frame time must be finite, not {}", self.time)));
        }
        let n = self.stations.len();
        if n < 2 {
            return Err(VtkError::Invalid(format!("a frame needs at least 2 stations, not {n}")));
        }
        if self.intervals.len() != n - 1 {
            return Err(VtkError::Invalid(format!(
                "a frame with {n} stations needs {} intervals, not {}",
                n - 1,
                self.intervals.len()
            )));
        }
        for (i, st) in self.stations.iter().enumerate() {
            if !(st.s.is_finite() && st.x.is_finite() && st.z.is_finite() && st.theta.is_finite()) {
                return Err(VtkError::Invalid(format!("station {i} at t = {} s is not finite: {st:?}", self.time)));
            }
            if i > 0 && st.s <= self.stations[i - 1].s {
                return Err(VtkError::Invalid(format!(
                    "station arc lengths must increase: s[{i}] = {} after {}",
                    st.s,
                    self.stations[i - 1].s
                )));
            }
        }
        for (i, iv) in self.intervals.iter().enumerate() {
            let st = iv.stress;
            let all = [
                iv.saturation,
                iv.paper_modulus_pa,
                iv.hygro_strain,
                iv.curvature_per_m,
                st.tape_free_face,
                st.tape_interface,
                st.paper_interface,
                st.paper_free_face,
            ];
            if all.iter().any(|v| !v.is_finite()) {
                return Err(VtkError::Invalid(format!("interval {i} at t = {} s is not finite: {iv:?}", self.time)));
            }
        }
        Ok(())
    }
}

/// The counterpart the tip must reach: a thin box whose face nearest the strip lies at
/// `z = near_face`, over `x ∈ [x_min, x_max]`, `thickness` thick (toward `+z`). SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad {
    /// Height of the pad's near face above the undeformed reference line, m (for a valve, its
    /// gap above the strip's facing surface: the gap plus half the laminate).
    pub near_face: f64,
    /// Start of the pad along x, m.
    pub x_min: f64,
    /// End of the pad along x, m.
    pub x_max: f64,
    /// Thickness of the box, m.
    pub thickness: f64,
}

impl Pad {
    fn validate(&self) -> Result<(), VtkError> {
        let ok = self.near_face.is_finite()
            && self.x_min.is_finite()
            && self.x_max.is_finite()
            && self.x_min < self.x_max
            && self.thickness.is_finite()
            && self.thickness > 0.0;
        if ok {
            Ok(())
        } else {
            Err(VtkError::Invalid(format!(
                "pad needs a finite near face, x_min < x_max and a positive thickness, not {self:?}"
            )))
        }
    }
}

/// Binary compression of the `.vtu` arrays.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Compression {
    /// Uncompressed (the default: fastest, and every reader handles it).
    #[default]
    None,
    /// zlib at `level` 1 (fastest) … 9 (smallest).
    Zlib {
        /// 1..=9.
        level: u32,
    },
}

/// How an animation is written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct VtkOptions {
    /// Array compression.
    pub compression: Compression,
    /// Replace existing files of the same names.
    pub overwrite: bool,
    /// File name stem: `STEM.pvd`, `STEM_000000.vtu` …, `STEM_pad.vtu`. Letters, digits, `_`,
    /// `-` and `.` only (not starting with `.`).
    pub stem: String,
}

impl Default for VtkOptions {
    fn default() -> Self {
        VtkOptions { compression: Compression::None, overwrite: false, stem: "strip".into() }
    }
}

impl VtkOptions {
    fn validate(&self) -> Result<(), VtkError> {
        let stem_ok = !self.stem.is_empty()
            && !self.stem.starts_with('.')
            && self.stem.len() <= 100
            && self.stem.chars().all(|c| c.is_ascii_alphanumeric() || matches!(c, '_' | '-' | '.'));
        if !stem_ok {
            return Err(VtkError::Invalid(format!(
                "file stem {:?} must be 1-100 letters, digits, '_', '-' or '.', not starting with '.'",
                self.stem
            )));
        }
        if let Compression::Zlib { level } = self.compression {
            if !(1..=9).contains(&level) {
                return Err(VtkError::Invalid(format!("zlib level must be 1..=9, not {level}")));
            }
        }
        Ok(())
    }
}

/// Layer codes of the `layer` cell array.
pub const LAYER_PAPER: u8 = 0;
/// Tape cells.
pub const LAYER_TAPE: u8 = 1;
/// The pad.
pub const LAYER_PAD: u8 = 2;

/// Names of the strip's cell arrays, in file order.
pub const CELL_ARRAYS: [&str; 6] =
    ["layer", "saturation", "paper_modulus_pa", "hygro_strain", "curvature_per_m", "bending_stress_pa"];
/// Name of the point array.
pub const POINT_ARRAY: &str = "displacement_m";
/// Names of the strip's field arrays.
pub const FIELD_ARRAYS: [&str; 2] = ["TimeValue", "TipPosition"];

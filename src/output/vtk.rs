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
//! let pad = Pad { gap: 3e-3, x_min: 20e-3, x_max: 32e-3, thickness: 0.5e-3 };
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
//! whose face nearest the strip lies at `z = gap`, `x ∈ [x_min, x_max]`, spanning 1.2 times the
//! strip's width; it has `layer` = 2 and zero `displacement_m`, and no other arrays. Note that
//! the gap is measured on the reference line, as the solver measures tip travel.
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

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use crate::files::atomic::WriteError;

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
/// `z = gap`, over `x ∈ [x_min, x_max]`, `thickness` thick (toward `+z`). SI units.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pad {
    /// Distance of the pad's near face from the undeformed reference line, m.
    pub gap: f64,
    /// Start of the pad along x, m.
    pub x_min: f64,
    /// End of the pad along x, m.
    pub x_max: f64,
    /// Thickness of the box, m.
    pub thickness: f64,
}

impl Pad {
    fn validate(&self) -> Result<(), VtkError> {
        let ok = self.gap.is_finite()
            && self.x_min.is_finite()
            && self.x_max.is_finite()
            && self.x_min < self.x_max
            && self.thickness.is_finite()
            && self.thickness > 0.0;
        if ok {
            Ok(())
        } else {
            Err(VtkError::Invalid(format!(
                "pad needs finite gap, x_min < x_max and a positive thickness, not {self:?}"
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

/// What an animation folder holds once finished.
#[derive(Debug, Clone, PartialEq)]
pub struct AnimationSummary {
    /// The `.pvd` collection.
    pub pvd: PathBuf,
    /// The pad's `.vtu`, if any.
    pub pad: Option<PathBuf>,
    /// `(time, .vtu path)` of every frame, in time order.
    pub frames: Vec<(f64, PathBuf)>,
}

/// Writes an animation folder frame by frame: [`push`](Self::push) each frame as the
/// simulation produces it, then [`finish`](Self::finish). The `.pvd` is valid after every push.
#[derive(Debug)]
pub struct AnimationWriter {
    dir: PathBuf,
    section: Section,
    options: VtkOptions,
    pad_file: Option<String>,
    /// `(time, file name)` in time order.
    entries: Vec<(f64, String)>,
    next_index: usize,
    pvd_written: bool,
}

impl AnimationWriter {
    /// Create `dir` if needed, check that no file would be replaced (unless
    /// `options.overwrite`), and write the pad's `.vtu` when there is a pad.
    pub fn create(dir: &Path, section: Section, pad: Option<Pad>, options: VtkOptions) -> Result<Self, VtkError> {
        section.validate()?;
        options.validate()?;
        if let Some(p) = &pad {
            p.validate()?;
        }
        std::fs::create_dir_all(dir).map_err(|source| VtkError::Dir { path: dir.to_path_buf(), source })?;
        let pvd = dir.join(format!("{}.pvd", options.stem));
        if !options.overwrite && pvd.exists() {
            return Err(WriteError::Exists(pvd).into());
        }
        let pad_file = match pad {
            Some(p) => {
                let name = format!("{}_pad.vtu", options.stem);
                let bytes = pad_vtu(&section, &p, options.compression)?;
                crate::files::write_atomic(&dir.join(&name), &bytes, options.overwrite)?;
                Some(name)
            }
            None => None,
        };
        Ok(AnimationWriter {
            dir: dir.to_path_buf(),
            section,
            options,
            pad_file,
            entries: Vec::new(),
            next_index: 0,
            pvd_written: false,
        })
    }

    /// Write the frame's `.vtu` (named by push order, `STEM_NNNNNN.vtu`), then rewrite the
    /// `.pvd`. Returns the `.vtu` path. A frame whose time was already pushed is refused.
    pub fn push(&mut self, frame: &Frame) -> Result<PathBuf, VtkError> {
        if self.entries.iter().any(|(t, _)| *t == frame.time) {
            return Err(VtkError::Invalid(format!("a frame at t = {} s was already written", frame.time)));
        }
        let bytes = frame_vtu(&self.section, frame, self.options.compression)?;
        let name = format!("{}_{:06}.vtu", self.options.stem, self.next_index);
        let path = self.dir.join(&name);
        crate::files::write_atomic(&path, &bytes, self.options.overwrite)?;
        self.next_index += 1;
        let at = self.entries.partition_point(|(t, _)| *t < frame.time);
        self.entries.insert(at, (frame.time, name));
        self.write_pvd()?;
        Ok(path)
    }

    /// Number of frames written so far.
    pub fn frames(&self) -> usize {
        self.entries.len()
    }

    /// The `.pvd` path.
    pub fn pvd_path(&self) -> PathBuf {
        self.dir.join(format!("{}.pvd", self.options.stem))
    }

    fn write_pvd(&mut self) -> Result<(), VtkError> {
        let xml = pvd_xml(&self.entries, self.pad_file.as_deref());
        // Our own file after the first write.
        let overwrite = self.options.overwrite || self.pvd_written;
        crate::files::write_atomic(&self.pvd_path(), xml.as_bytes(), overwrite)?;
        self.pvd_written = true;
        Ok(())
    }

    /// Finish the animation. The `.pvd` is already current; this reports what was written.
    pub fn finish(self) -> Result<AnimationSummary, VtkError> {
        if self.entries.is_empty() {
            return Err(VtkError::NoFrames);
        }
        Ok(AnimationSummary {
            pvd: self.pvd_path(),
            pad: self.pad_file.as_ref().map(|n| self.dir.join(n)),
            frames: self.entries.iter().map(|(t, n)| (*t, self.dir.join(n))).collect(),
        })
    }
}

/// Write a whole animation folder from frames as they come (never holding them all).
pub fn write_animation(
    dir: &Path,
    section: Section,
    pad: Option<Pad>,
    frames: impl IntoIterator<Item = Frame>,
    options: VtkOptions,
) -> Result<AnimationSummary, VtkError> {
    let mut writer = AnimationWriter::create(dir, section, pad, options)?;
    for frame in frames {
        writer.push(&frame)?;
    }
    writer.finish()
}

/// The `.pvd` collection for `(time, file name)` entries (any order; listed by time, stable)
/// and an optional static pad listed as part 1 at every time.
pub fn pvd_xml(entries: &[(f64, String)], pad_file: Option<&str>) -> String {
    let mut sorted: Vec<&(f64, String)> = entries.iter().collect();
    sorted.sort_by(|a, b| a.0.total_cmp(&b.0));
    let mut out = String::with_capacity(200 + 120 * entries.len());
    out.push_str("<?xml version=\"1.0\"?>\n");
    out.push_str("<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n");
    for (t, file) in sorted {
        let t = fmt_f64(*t);
        let _ = writeln!(out, "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{}\"/>", xml_escape(file));
        if let Some(pad) = pad_file {
            let _ = writeln!(out, "    <DataSet timestep=\"{t}\" group=\"\" part=\"1\" file=\"{}\"/>", xml_escape(pad));
        }
    }
    out.push_str("  </Collection>\n</VTKFile>\n");
    out
}

/// A round-trip-exact decimal for XML text (shortest digits that read back to the same f64).
fn fmt_f64(v: f64) -> String {
    let a = v.abs();
    if v == 0.0 || (1e-4..1e15).contains(&a) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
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

/// Hexahedron connectivity for a structured block of `ni × nk × nj` cells whose points are
/// numbered `(i·(nk+1) + k)·(nj+1) + j`, with point level `k + 1` below level `k` in the local
/// normal direction (so `i`, `j`, `−k` is right-handed). Appends Int64 connectivity and offsets.
fn hex_connectivity(ni: usize, nk: usize, nj: usize, conn: &mut Raw, offsets: &mut Raw) {
    let (pk, pj) = (nk + 1, nj + 1);
    let pid = |i: usize, k: usize, j: usize| ((i * pk + k) * pj + j) as i64;
    let mut end = 0i64;
    for i in 0..ni {
        for k in 0..nk {
            for j in 0..nj {
                // Bottom face (lower z: level k + 1), counter-clockwise seen from +z, then top.
                for p in [
                    pid(i, k + 1, j),
                    pid(i + 1, k + 1, j),
                    pid(i + 1, k + 1, j + 1),
                    pid(i, k + 1, j + 1),
                    pid(i, k, j),
                    pid(i + 1, k, j),
                    pid(i + 1, k, j + 1),
                    pid(i, k, j + 1),
                ] {
                    conn.i64(p);
                }
                end += 8;
                offsets.i64(end);
            }
        }
    }
}

/// The `.vtu` file of one strip frame.
pub fn frame_vtu(section: &Section, frame: &Frame, compression: Compression) -> Result<Vec<u8>, VtkError> {
    section.validate()?;
    frame.validate()?;
    let ns = frame.stations.len();
    let (ni, nk, nj) = (ns - 1, section.tape_cells + section.paper_cells, section.width_cells);
    let n_points = ns * (nk + 1) * (nj + 1);
    let n_cells = ni * nk * nj;
    let (mut points, mut displacement) = point_arrays(section, frame, n_points);
    let mut cells = cell_arrays(section, frame, n_cells);
    let mut conn = Raw::with_capacity(64 * n_cells);
    let mut offsets = Raw::with_capacity(8 * n_cells);
    hex_connectivity(ni, nk, nj, &mut conn, &mut offsets);

    let tip = frame.stations[ns - 1];
    let mut w = VtuWriter::new(compression, 4 * (24 * n_points) + 150 * n_cells);
    w.begin(
        Some(&[(FIELD_ARRAYS[0], &[frame.time][..]), (FIELD_ARRAYS[1], &[tip.x, 0.0, tip.z][..])]),
        n_points,
        n_cells,
    );
    w.open("PointData", &format!(" Vectors=\"{POINT_ARRAY}\""));
    w.array(POINT_ARRAY, Kind::F64, 3, &mut displacement)?;
    w.close("PointData");
    w.open("CellData", &format!(" Scalars=\"{}\"", CELL_ARRAYS[1]));
    w.array(CELL_ARRAYS[0], Kind::U8, 1, &mut cells.layer)?;
    for (name, raw) in CELL_ARRAYS[1..].iter().zip(cells.values.iter_mut()) {
        w.array(name, Kind::F64, 1, raw)?;
    }
    w.close("CellData");
    w.geometry(&mut points, &mut conn, &mut offsets, n_cells)?;
    Ok(w.end())
}

/// The point coordinates and displacements, point (i, k, j) at (i·pk + k)·pj + j: each station's
/// section line at lever arm (h_ref − ζ_k) from the reference line, across the width.
fn point_arrays(sec: &Section, frame: &Frame, n_points: usize) -> (Raw, Raw) {
    let (pk, pj) = (sec.tape_cells + sec.paper_cells + 1, sec.width_cells + 1);
    let lever: Vec<f64> = (0..pk).map(|k| sec.ref_height - sec.zeta(k)).collect();
    let ys: Vec<f64> = (0..pj).map(|j| -0.5 * sec.width + sec.width * j as f64 / sec.width_cells as f64).collect();
    let mut points = Raw::with_capacity(24 * n_points);
    let mut displacement = Raw::with_capacity(24 * n_points);
    for st in &frame.stations {
        let (sin, cos) = st.theta.sin_cos();
        for &d in &lever {
            let px = st.x - d * sin;
            let pz = st.z + d * cos;
            let (ux, uz) = (px - st.s, pz - d);
            for &y in &ys {
                points.f64s(&[px, y, pz]);
                displacement.f64s(&[ux, 0.0, uz]);
            }
        }
    }
    (points, displacement)
}

/// The cell arrays in `CELL_ARRAYS` order: `layer`, then the five f64 arrays.
struct CellArrays {
    layer: Raw,
    values: [Raw; 5],
}

/// Cell (i, k, j) at (i·nk + k)·nj + j; tape levels k < tape_cells first. The stress varies
/// linearly across each layer between its face values; the paper-only arrays are NaN on tape
/// cells.
fn cell_arrays(sec: &Section, frame: &Frame, n_cells: usize) -> CellArrays {
    let nk = sec.tape_cells + sec.paper_cells;
    let mut layer = Raw::with_capacity(n_cells);
    let mut values: [Raw; 5] = std::array::from_fn(|_| Raw::with_capacity(8 * n_cells));
    for iv in &frame.intervals {
        let s = iv.stress;
        for k in 0..nk {
            let (code, sigma) = if k < sec.tape_cells {
                let w = (k as f64 + 0.5) / sec.tape_cells as f64;
                (LAYER_TAPE, s.tape_free_face + (s.tape_interface - s.tape_free_face) * w)
            } else {
                let w = ((k - sec.tape_cells) as f64 + 0.5) / sec.paper_cells as f64;
                (LAYER_PAPER, s.paper_interface + (s.paper_free_face - s.paper_interface) * w)
            };
            // The paper's own fields are NaN on the tape (as on the pad): no reader colours
            // the tape by the paper's saturation or swelling.
            let row = if code == LAYER_TAPE {
                [f64::NAN, f64::NAN, f64::NAN, iv.curvature_per_m, sigma]
            } else {
                [iv.saturation, iv.paper_modulus_pa, iv.hygro_strain, iv.curvature_per_m, sigma]
            };
            for _ in 0..sec.width_cells {
                layer.u8(code);
                for (raw, v) in values.iter_mut().zip(row) {
                    raw.f64(v);
                }
            }
        }
    }
    CellArrays { layer, values }
}

/// The `.vtu` file of the pad: one hexahedron, `layer` = 2, zero displacement.
pub fn pad_vtu(section: &Section, pad: &Pad, compression: Compression) -> Result<Vec<u8>, VtkError> {
    section.validate()?;
    pad.validate()?;
    let half = 0.6 * section.width;
    let (z_near, z_far) = (pad.gap, pad.gap + pad.thickness);
    // Same numbering as the strip: level 0 is the larger z.
    let mut points = Raw::with_capacity(8 * 24);
    for x in [pad.x_min, pad.x_max] {
        for z in [z_far, z_near] {
            for y in [-half, half] {
                points.f64s(&[x, y, z]);
            }
        }
    }
    let mut conn = Raw::with_capacity(64);
    let mut offsets = Raw::with_capacity(8);
    hex_connectivity(1, 1, 1, &mut conn, &mut offsets);
    let mut layer = Raw::with_capacity(1);
    layer.u8(LAYER_PAD);
    let mut displacement = Raw::with_capacity(8 * 24);
    displacement.f64s(&[0.0; 24]);
    let mut w = VtuWriter::new(compression, 4096);
    w.begin(None, 8, 1);
    w.open("PointData", &format!(" Vectors=\"{POINT_ARRAY}\""));
    w.array(POINT_ARRAY, Kind::F64, 3, &mut displacement)?;
    w.close("PointData");
    w.open("CellData", " Scalars=\"layer\"");
    w.array("layer", Kind::U8, 1, &mut layer)?;
    w.close("CellData");
    w.geometry(&mut points, &mut conn, &mut offsets, 1)?;
    Ok(w.end())
}

// ---------------------------------------------------------------------------------------------
// The VTK XML encoding (UnstructuredGrid, inline binary, little-endian, UInt64 headers).
//
// Written directly rather than through vtkio's writer: vtkio 0.7.0-rc2 converts and escapes
// element by element (about 7 ms for a 200-station frame, 30-40 ms with zlib, where 1 ms is
// the budget), writes no dataset-level FieldData, and adds an empty extra block to the zlib
// header of arrays whose size is a multiple of the 32 KiB block. vtkio stays the independent
// reader of the round-trip tests.

/// Raw little-endian array bytes after an 8-byte slot for the uncompressed size header.
struct Raw {
    bytes: Vec<u8>,
}

impl Raw {
    fn with_capacity(n: usize) -> Self {
        let mut bytes = Vec::with_capacity(8 + n);
        bytes.extend_from_slice(&[0; 8]);
        Raw { bytes }
    }
    fn f64(&mut self, v: f64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    fn f64s<const N: usize>(&mut self, v: &[f64; N]) {
        for x in v {
            self.f64(*x);
        }
    }
    fn i64(&mut self, v: i64) {
        self.bytes.extend_from_slice(&v.to_le_bytes());
    }
    fn u8(&mut self, v: u8) {
        self.bytes.push(v);
    }
    fn data_len(&self) -> usize {
        self.bytes.len() - 8
    }
}

#[derive(Clone, Copy)]
enum Kind {
    F64,
    I64,
    U8,
}

impl Kind {
    fn name(self) -> &'static str {
        match self {
            Kind::F64 => "Float64",
            Kind::I64 => "Int64",
            Kind::U8 => "UInt8",
        }
    }
}

/// Uncompressed size of a zlib block, as VTK writes it.
const BLOCK: usize = 32768;

struct VtuWriter {
    out: Vec<u8>,
    compression: Compression,
    zbuf: Vec<u8>,
    zheader: Vec<u8>,
}

impl VtuWriter {
    fn new(compression: Compression, capacity: usize) -> Self {
        VtuWriter { out: Vec::with_capacity(capacity), compression, zbuf: Vec::new(), zheader: Vec::new() }
    }

    fn text(&mut self, s: &str) {
        self.out.extend_from_slice(s.as_bytes());
    }

    fn begin(&mut self, field: Option<&[(&str, &[f64])]>, n_points: usize, n_cells: usize) {
        let compressor = match self.compression {
            Compression::None => "",
            Compression::Zlib { .. } => " compressor=\"vtkZLibDataCompressor\"",
        };
        self.text(&format!(
            "<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" \
             byte_order=\"LittleEndian\" header_type=\"UInt64\"{compressor}>\n  <UnstructuredGrid>\n"
        ));
        if let Some(arrays) = field {
            // Field data in ASCII with round-trip-exact numbers (a few values).
            self.text("    <FieldData>\n");
            for (name, values) in arrays {
                let comps =
                    if values.len() > 1 { format!(" NumberOfComponents=\"{}\"", values.len()) } else { String::new() };
                let text: Vec<String> = values.iter().map(|v| fmt_f64(*v)).collect();
                self.text(&format!(
                    "      <DataArray type=\"Float64\" Name=\"{name}\"{comps} NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n",
                    text.join(" ")
                ));
            }
            self.text("    </FieldData>\n");
        }
        self.text(&format!("    <Piece NumberOfPoints=\"{n_points}\" NumberOfCells=\"{n_cells}\">\n"));
    }

    fn open(&mut self, tag: &str, attrs: &str) {
        self.text(&format!("      <{tag}{attrs}>\n"));
    }

    fn close(&mut self, tag: &str) {
        self.text(&format!("      </{tag}>\n"));
    }

    fn array(&mut self, name: &str, kind: Kind, components: usize, raw: &mut Raw) -> Result<(), VtkError> {
        let comps = if components > 1 { format!(" NumberOfComponents=\"{components}\"") } else { String::new() };
        self.text(&format!(
            "        <DataArray type=\"{}\" Name=\"{name}\"{comps} format=\"binary\">\n          ",
            kind.name()
        ));
        let n = raw.data_len();
        match self.compression {
            Compression::None => {
                raw.bytes[..8].copy_from_slice(&(n as u64).to_le_bytes());
                base64_append(&mut self.out, &raw.bytes);
            }
            Compression::Zlib { level } => {
                // [nb][nu][np][nc_1 … nc_nb] then the blocks, base64-encoded separately.
                let data = &raw.bytes[8..];
                let nb = n.div_ceil(BLOCK);
                self.zbuf.clear();
                self.zheader.clear();
                for v in [nb, BLOCK, n % BLOCK] {
                    self.zheader.extend_from_slice(&(v as u64).to_le_bytes());
                }
                let mut z = flate2::Compress::new(flate2::Compression::new(level), true);
                for block in data.chunks(BLOCK) {
                    z.reset();
                    let before = self.zbuf.len();
                    loop {
                        self.zbuf.reserve(block.len() / 2 + 1024);
                        let done = z.total_in() as usize;
                        let status = z
                            .compress_vec(&block[done..], &mut self.zbuf, flate2::FlushCompress::Finish)
                            .map_err(|e| VtkError::Encode(format!("zlib: {e}")))?;
                        if status == flate2::Status::StreamEnd {
                            break;
                        }
                    }
                    self.zheader.extend_from_slice(&((self.zbuf.len() - before) as u64).to_le_bytes());
                }
                base64_append(&mut self.out, &self.zheader);
                base64_append(&mut self.out, &self.zbuf);
            }
        }
        self.text("\n        </DataArray>\n");
        Ok(())
    }

    fn geometry(
        &mut self,
        points: &mut Raw,
        conn: &mut Raw,
        offsets: &mut Raw,
        n_cells: usize,
    ) -> Result<(), VtkError> {
        self.open("Points", "");
        self.array("Points", Kind::F64, 3, points)?;
        self.close("Points");
        self.open("Cells", "");
        self.array("connectivity", Kind::I64, 1, conn)?;
        self.array("offsets", Kind::I64, 1, offsets)?;
        let mut types = Raw::with_capacity(n_cells);
        types.bytes.resize(8 + n_cells, VTK_HEXAHEDRON);
        self.array("types", Kind::U8, 1, &mut types)?;
        self.close("Cells");
        Ok(())
    }

    fn end(mut self) -> Vec<u8> {
        self.text("    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n");
        self.out
    }
}

/// VTK's cell type code of a hexahedron.
const VTK_HEXAHEDRON: u8 = 12;

fn base64_append(out: &mut Vec<u8>, bytes: &[u8]) {
    use base64::Engine as _;
    let start = out.len();
    let len = base64::encoded_len(bytes.len(), true).expect("array size fits in memory");
    out.resize(start + len, 0);
    let written =
        base64::engine::general_purpose::STANDARD.encode_slice(bytes, &mut out[start..]).expect("output sized above");
    debug_assert_eq!(written, len);
}

#[cfg(test)]
mod tests {
    use super::*;
    use vtkio::model::{Attribute, ByteOrder, CellType, DataArray, DataSet, ElementType, Vtk};

    fn section() -> Section {
        Section {
            width: 5e-3,
            paper_thickness: 180e-6,
            tape_thickness: 60e-6,
            ref_height: 90e-6,
            paper_cells: 2,
            tape_cells: 3,
            width_cells: 4,
        }
    }

    /// A uniform arc of curvature `kappa` over `n` intervals of a 30 mm strip, with known
    /// per-interval values (interval `i` has saturation `i / n`, stresses scaled by `i + 1`).
    fn arc_frame(time: f64, n: usize, kappa: f64) -> Frame {
        let len = 30e-3;
        let stations = (0..=n)
            .map(|i| {
                let s = len * i as f64 / n as f64;
                let (x, z) = if kappa == 0.0 {
                    (s, 0.0)
                } else {
                    ((kappa * s).sin() / kappa, (1.0 - (kappa * s).cos()) / kappa)
                };
                Station { s, x, z, theta: kappa * s }
            })
            .collect();
        let intervals = (0..n)
            .map(|i| {
                let f = (i + 1) as f64;
                Interval {
                    saturation: i as f64 / n as f64,
                    paper_modulus_pa: 2e9,
                    hygro_strain: 1e-3,
                    curvature_per_m: kappa,
                    stress: LayerStress {
                        tape_free_face: 1e6 * f,
                        tape_interface: 4e6 * f,
                        paper_interface: -2e6 * f,
                        paper_free_face: -6e6 * f,
                    },
                }
            })
            .collect();
        Frame { time, stations, intervals }
    }

    struct ReadBack {
        points: Vec<f64>,
        connectivity: Vec<u64>,
        offsets: Vec<u64>,
        types: Vec<CellType>,
        cell: Vec<(String, ElementType, Vec<f64>)>,
        point: Vec<(String, ElementType, Vec<f64>)>,
    }

    fn read_back(bytes: &[u8]) -> ReadBack {
        let vtk = Vtk::parse_xml(bytes).expect("vtkio reads the file");
        assert_eq!(vtk.byte_order, ByteOrder::LittleEndian);
        let DataSet::UnstructuredGrid { pieces, .. } = vtk.data else { panic!("not an UnstructuredGrid") };
        assert_eq!(pieces.len(), 1);
        let piece = pieces.into_iter().next().unwrap().into_loaded_piece_data(None).unwrap();
        let arrays = |attrs: Vec<Attribute>| {
            attrs
                .into_iter()
                .map(|a| match a {
                    Attribute::DataArray(DataArray { name, elem, data }) => {
                        (name, elem, data.cast_into::<f64>().unwrap())
                    }
                    Attribute::Field { name, .. } => panic!("unexpected field {name}"),
                })
                .collect::<Vec<_>>()
        };
        let (connectivity, offsets) = piece.cells.cell_verts.into_xml();
        ReadBack {
            points: piece.points.cast_into::<f64>().unwrap(),
            connectivity,
            offsets,
            types: piece.cells.types,
            cell: arrays(piece.data.cell),
            point: arrays(piece.data.point),
        }
    }

    fn field_values(bytes: &[u8], name: &str) -> Vec<f64> {
        let text = std::str::from_utf8(bytes).unwrap();
        let start = text.find(&format!("Name=\"{name}\"")).unwrap_or_else(|| panic!("{name} in the file"));
        let open = start + text[start..].find('>').unwrap() + 1;
        let close = open + text[open..].find('<').unwrap();
        text[open..close].split_whitespace().map(|v| v.parse().unwrap()).collect()
    }

    fn cell_array<'a>(rb: &'a ReadBack, name: &str) -> &'a [f64] {
        &rb.cell.iter().find(|(n, _, _)| n == name).unwrap_or_else(|| panic!("cell array {name}")).2
    }

    /// Smallest corner Jacobian determinant of each hexahedron (VTK node order).
    fn min_corner_jacobians(points: &[f64], connectivity: &[u64]) -> Vec<f64> {
        // Each corner's three edge neighbours, ordered so that the triple is right-handed.
        const NEIGHBOURS: [[usize; 3]; 8] =
            [[1, 3, 4], [2, 0, 5], [3, 1, 6], [0, 2, 7], [7, 5, 0], [4, 6, 1], [5, 7, 2], [6, 4, 3]];
        let p = |i: u64| [points[3 * i as usize], points[3 * i as usize + 1], points[3 * i as usize + 2]];
        connectivity
            .chunks(8)
            .map(|c| {
                NEIGHBOURS
                    .iter()
                    .enumerate()
                    .map(|(corner, nb)| {
                        let o = p(c[corner]);
                        let e: Vec<[f64; 3]> = nb
                            .iter()
                            .map(|&k| {
                                let q = p(c[k]);
                                [q[0] - o[0], q[1] - o[1], q[2] - o[2]]
                            })
                            .collect();
                        let (a, b, d) = (e[0], e[1], e[2]);
                        let cross = [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
                        cross[0] * d[0] + cross[1] * d[1] + cross[2] * d[2]
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .collect()
    }

    #[test]
    fn round_trip_through_vtkio_keeps_names_sizes_and_values() {
        let sec = section();
        let n = 20;
        let kappa = 60.0;
        let frame = arc_frame(1.25, n, kappa);
        for compression in [Compression::None, Compression::Zlib { level: 6 }] {
            let bytes = frame_vtu(&sec, &frame, compression).unwrap();
            let rb = read_back(&bytes);
            check_sizes_and_names(&rb, &sec, n);
            check_cell_values(&rb, &sec, n, kappa);
            check_points(&rb, &sec, &frame);
            // Field data: exact time and tip.
            assert_eq!(field_values(&bytes, "TimeValue"), vec![1.25]);
            let tip = frame.stations[n];
            assert_eq!(field_values(&bytes, "TipPosition"), vec![tip.x, 0.0, tip.z]);
        }
    }

    fn check_sizes_and_names(rb: &ReadBack, sec: &Section, n: usize) {
        let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
        let n_points = (n + 1) * (nk + 1) * (nj + 1);
        let n_cells = n * nk * nj;
        assert_eq!(rb.points.len(), 3 * n_points);
        assert_eq!(rb.types.len(), n_cells);
        assert!(rb.types.iter().all(|t| *t == CellType::Hexahedron));
        assert_eq!(rb.connectivity.len(), 8 * n_cells);
        assert_eq!(rb.offsets.last().copied(), Some(8 * n_cells as u64));
        let names: Vec<&str> = rb.cell.iter().map(|c| c.0.as_str()).collect();
        assert_eq!(names, CELL_ARRAYS);
        for (name, _, data) in &rb.cell {
            assert_eq!(data.len(), n_cells, "{name}");
        }
        assert_eq!(rb.point.len(), 1);
        assert_eq!(rb.point[0].0, POINT_ARRAY);
        assert_eq!(rb.point[0].1, ElementType::Vectors);
        assert_eq!(rb.point[0].2.len(), 3 * n_points);
    }

    fn check_cell_values(rb: &ReadBack, sec: &Section, n: usize, kappa: f64) {
        let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
        // Cell (i, k, j) is number (i·nk + k)·nj + j; tape levels first.
        let id = |i: usize, k: usize, j: usize| (i * nk + k) * nj + j;
        let layer = cell_array(rb, "layer");
        let stress = cell_array(rb, "bending_stress_pa");
        let sat = cell_array(rb, "saturation");
        for i in [0, 7, n - 1] {
            let f = (i + 1) as f64;
            for j in 0..nj {
                // Tape: 3 cells between 1 and 4 MPa·f → centres at 1.5, 2.5, 3.5 MPa·f.
                for (k, want) in [(0, 1.5e6), (1, 2.5e6), (2, 3.5e6)] {
                    assert_eq!(layer[id(i, k, j)], f64::from(LAYER_TAPE));
                    assert!((stress[id(i, k, j)] - want * f).abs() < 1e-6 * f * 1e6, "tape stress {i} {k}");
                }
                // Paper: 2 cells between −2 and −6 MPa·f → −3, −5 MPa·f.
                for (k, want) in [(3, -3e6), (4, -5e6)] {
                    assert_eq!(layer[id(i, k, j)], f64::from(LAYER_PAPER));
                    assert!((stress[id(i, k, j)] - want * f).abs() < 1e-6 * f * 1e6, "paper stress {i} {k}");
                }
                for k in 0..nk {
                    // The paper's fields on paper cells only; NaN on the tape.
                    for name in ["saturation", "paper_modulus_pa", "hygro_strain"] {
                        let v = cell_array(rb, name)[id(i, k, j)];
                        assert_eq!(v.is_nan(), k < sec.tape_cells, "{name} at level {k}: {v}");
                    }
                    if k >= sec.tape_cells {
                        assert_eq!(sat[id(i, k, j)], i as f64 / n as f64);
                    }
                    assert_eq!(cell_array(rb, "curvature_per_m")[id(i, k, j)], kappa);
                }
            }
        }
    }

    fn check_points(rb: &ReadBack, sec: &Section, frame: &Frame) {
        let (nk, nj) = (sec.tape_cells + sec.paper_cells, sec.width_cells);
        let n = frame.stations.len() - 1;
        // Points: point (i, k, j) is (i·(nk+1) + k)·(nj+1) + j.
        let pid = |i: usize, k: usize, j: usize| (i * (nk + 1) + k) * (nj + 1) + j;
        let disp = &rb.point[0].2;
        for (i, k, j) in [(0, 0, 0), (n, 0, nj), (n, nk, 2), (5, 3, 1)] {
            let st = frame.stations[i];
            let zeta = sec.zeta(k);
            let d = sec.ref_height - zeta;
            let y = -0.5 * sec.width + sec.width * j as f64 / nj as f64;
            let want = [st.x - d * st.theta.sin(), y, st.z + d * st.theta.cos()];
            let undeformed = [st.s, y, d];
            let q = pid(i, k, j);
            for c in 0..3 {
                assert!((rb.points[3 * q + c] - want[c]).abs() < 1e-15, "point {i} {k} {j} component {c}");
                let u = want[c] - undeformed[c];
                assert!((disp[3 * q + c] - u).abs() < 1e-15, "displacement {i} {k} {j} component {c}");
            }
        }
        // The clamp section does not move; the tape face is on +z.
        for k in 0..=nk {
            assert!(disp[3 * pid(0, k, 0)].abs() < 1e-18 && disp[3 * pid(0, k, 0) + 2].abs() < 1e-18);
        }
        assert!(rb.points[3 * pid(0, 0, 0) + 2] > rb.points[3 * pid(0, nk, 0) + 2]);
    }

    #[test]
    fn compressed_files_are_smaller_and_equal_after_decoding() {
        let sec = section();
        let frame = arc_frame(0.5, 200, 10.0);
        let raw = frame_vtu(&sec, &frame, Compression::None).unwrap();
        let zip = frame_vtu(&sec, &frame, Compression::Zlib { level: 6 }).unwrap();
        assert!(std::str::from_utf8(&zip).unwrap().contains("compressor=\"vtkZLibDataCompressor\""));
        assert!(zip.len() < raw.len() / 2, "{} vs {}", zip.len(), raw.len());
        let (a, b) = (read_back(&raw), read_back(&zip));
        assert_eq!(a.points, b.points);
        assert_eq!(a.connectivity, b.connectivity);
        // Bit for bit (the tape's NaNs included).
        let bits = |rb: &ReadBack| -> Vec<(String, Vec<u64>)> {
            rb.cell.iter().map(|(n, _, v)| (n.clone(), v.iter().map(|x| x.to_bits()).collect())).collect()
        };
        assert!(bits(&a) == bits(&b), "cell arrays differ after decoding");
        assert_eq!(a.point, b.point);
    }

    #[test]
    fn every_cell_has_positive_volume_even_curled_to_a_full_circle() {
        let sec = section();
        let pad = Pad { gap: 3e-3, x_min: 10e-3, x_max: 20e-3, thickness: 1e-3 };
        let rb = read_back(&pad_vtu(&sec, &pad, Compression::None).unwrap());
        assert!(min_corner_jacobians(&rb.points, &rb.connectivity)[0] > 0.0, "pad");
        // The check itself: swapping the bottom and top faces turns every cell inside out.
        let rb = read_back(&frame_vtu(&sec, &arc_frame(0.0, 10, 30.0), Compression::None).unwrap());
        let flipped: Vec<u64> = rb.connectivity.chunks(8).flat_map(|c| [&c[4..], &c[..4]].concat()).collect();
        assert!(min_corner_jacobians(&rb.points, &flipped).iter().all(|&j| j < 0.0));
        let len = 30e-3;
        for kappa in [0.0, 20.0, 2.0 * std::f64::consts::PI / len, -50.0, 1000.0] {
            for n in [2, 50, 400] {
                let rb = read_back(&frame_vtu(&sec, &arc_frame(0.0, n, kappa), Compression::None).unwrap());
                let jac = min_corner_jacobians(&rb.points, &rb.connectivity);
                assert_eq!(jac.len(), n * 5 * 4);
                let worst = jac.iter().copied().fold(f64::INFINITY, f64::min);
                assert!(worst > 0.0, "kappa {kappa}, {n} intervals: min corner Jacobian {worst}");
            }
        }
    }

    #[test]
    fn pad_box_sits_at_the_gap() {
        let sec = section();
        let pad = Pad { gap: 3e-3, x_min: 10e-3, x_max: 20e-3, thickness: 1e-3 };
        let bytes = pad_vtu(&sec, &pad, Compression::None).unwrap();
        let rb = read_back(&bytes);
        let z: Vec<f64> = rb.points.chunks(3).map(|p| p[2]).collect();
        assert_eq!(z.iter().copied().fold(f64::INFINITY, f64::min), 3e-3);
        assert_eq!(z.iter().copied().fold(f64::NEG_INFINITY, f64::max), 4e-3);
        let y: Vec<f64> = rb.points.chunks(3).map(|p| p[1]).collect();
        assert!(y.iter().all(|y| y.abs() == 0.6 * sec.width));
        assert_eq!(cell_array(&rb, "layer"), &[f64::from(LAYER_PAD)]);
        assert!(!std::str::from_utf8(&bytes).unwrap().contains("FieldData"));
    }

    #[test]
    fn bad_input_is_refused() {
        let sec = section();
        let good = arc_frame(0.0, 4, 1.0);
        let mut f = good.clone();
        f.intervals.pop();
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        let mut f = good.clone();
        f.stations[2].theta = f64::NAN;
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        let mut f = good.clone();
        f.stations[2].s = f.stations[1].s;
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        let mut f = good.clone();
        f.intervals[1].stress.paper_free_face = f64::INFINITY;
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        let mut f = good.clone();
        f.time = f64::NAN;
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        let f = Frame { time: 0.0, stations: vec![Station::default()], intervals: vec![] };
        assert!(matches!(frame_vtu(&sec, &f, Compression::None), Err(VtkError::Invalid(_))));
        for bad in [
            Section { tape_cells: 1, ..sec },
            Section { paper_cells: 1, ..sec },
            Section { width_cells: 3, ..sec },
            Section { width: 0.0, ..sec },
            Section { paper_thickness: -1.0, ..sec },
            Section { ref_height: f64::NAN, ..sec },
        ] {
            assert!(matches!(frame_vtu(&bad, &good, Compression::None), Err(VtkError::Invalid(_))), "{bad:?}");
        }
        let pad = Pad { gap: 1e-3, x_min: 2.0, x_max: 1.0, thickness: 1e-3 };
        assert!(matches!(pad_vtu(&sec, &pad, Compression::None), Err(VtkError::Invalid(_))));
    }

    #[test]
    fn numbers_in_xml_read_back_exactly() {
        for v in [0.0, 1.25, 0.1, 1.0 / 3.0, -2.5e-7, 1e-300, 123456.789, 3e20, f64::MIN_POSITIVE, -0.0] {
            let s = fmt_f64(v);
            assert_eq!(s.parse::<f64>().unwrap(), v, "{s}");
            assert!(!s.contains(' '));
        }
        assert_eq!(fmt_f64(1.5), "1.5");
        assert_eq!(fmt_f64(2.5e-7), "2.5e-7");
    }
}

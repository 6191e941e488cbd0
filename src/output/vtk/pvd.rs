//! The `.pvd` collection and the [`AnimationWriter`] that writes an animation folder frame by
//! frame, every file atomically.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use super::encode::fmt_f64;
use super::mesh::{frame_vtu, pad_vtu};
use super::{Frame, Pad, Section, VtkError, VtkOptions};
use crate::files::atomic::WriteError;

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
        if !options.overwrite && crate::files::occupied(&pvd) {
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

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('"', "&quot;").replace('<', "&lt;").replace('>', "&gt;")
}

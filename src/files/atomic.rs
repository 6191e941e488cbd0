//! Atomic file output: write to a uniquely named temporary file beside the target (same folder,
//! so the same filesystem), then move it into place, so a failed run never leaves a half-written
//! file, and never replace a user's file unless asked.
//!
//! Without `overwrite` the move is [`tempfile::NamedTempFile::persist_noclobber`]: the kernel
//! refuses an existing target at the moment of the move, so a file that appears while writing
//! is never replaced. With `overwrite` it is a plain rename ([`tempfile::NamedTempFile::persist`]).

use std::io::Write;
use std::path::{Path, PathBuf};

/// Why an output file was not written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The target exists and overwriting was not allowed.
    #[error("{} already exists; pass --force to overwrite it", .0.display())]
    Exists(PathBuf),
    /// An I/O error.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
}

/// Whether something (a file, a folder, or a link, even a dangling one) already has this name:
/// what a move without overwriting would refuse.
pub fn occupied(path: &Path) -> bool {
    std::fs::symlink_metadata(path).is_ok()
}

/// The folder a file `path` goes into (`.` for a bare file name).
fn parent_dir(path: &Path) -> &Path {
    path.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."))
}

/// A new, uniquely named, empty temporary file in `dir`, named after `name`, with the
/// permissions a plain `File::create` would give (not the 0600 of a default temporary file).
/// It is removed when dropped.
pub(crate) fn temp_in(dir: &Path, name: &str) -> std::io::Result<tempfile::NamedTempFile> {
    let prefix = format!(".{name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    builder.tempfile_in(dir)
}

/// Write `bytes` to `path` atomically. Refuses to replace an existing file unless `overwrite`.
pub fn write_atomic(path: &Path, bytes: &[u8], overwrite: bool) -> Result<(), WriteError> {
    if !overwrite && occupied(path) {
        return Err(WriteError::Exists(path.to_path_buf()));
    }
    let io = |source| WriteError::Io { path: path.to_path_buf(), source };
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "out".into());
    let mut tmp = temp_in(parent_dir(path), &name).map_err(io)?;
    tmp.write_all(bytes).map_err(io)?;
    tmp.as_file().sync_all().map_err(io)?;
    // On failure the temporary file comes back inside the error and is removed when dropped.
    let moved = if overwrite { tmp.persist(path) } else { tmp.persist_noclobber(path) };
    match moved {
        Ok(_) => Ok(()),
        Err(e) if e.error.kind() == std::io::ErrorKind::AlreadyExists => Err(WriteError::Exists(path.to_path_buf())),
        Err(e) => Err(io(e.error)),
    }
}

/// Check, before any work, that `path` can be written: its folder exists and takes a file, and
/// it does not exist unless `overwrite`.
pub fn check_writable(path: &Path, overwrite: bool) -> Result<(), WriteError> {
    if !overwrite && occupied(path) {
        return Err(WriteError::Exists(path.to_path_buf()));
    }
    probe(parent_dir(path)).map_err(|source| WriteError::Io { path: path.to_path_buf(), source })
}

/// Whether a file can be created in `dir`: a uniquely named temporary file, created and removed.
pub(crate) fn probe(dir: &Path) -> std::io::Result<()> {
    temp_in(dir, "bmac-probe")?.close()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut v: Vec<String> =
            std::fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
        v.sort();
        v
    }

    #[test]
    fn an_existing_file_is_replaced_only_with_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.csv");
        write_atomic(&path, b"first", false).unwrap();
        assert!(matches!(write_atomic(&path, b"second", false), Err(WriteError::Exists(p)) if p == path));
        assert!(matches!(check_writable(&path, false), Err(WriteError::Exists(p)) if p == path));
        assert_eq!(std::fs::read(&path).unwrap(), b"first", "the refused write left the file alone");
        check_writable(&path, true).unwrap();
        write_atomic(&path, b"second", true).unwrap();
        assert_eq!(std::fs::read(&path).unwrap(), b"second");
        assert_eq!(names(dir.path()), ["out.csv"], "no temporary or probe file is left");
    }

    /// A dangling link is a name the user made: it is refused like a file, not replaced.
    #[cfg(unix)]
    #[test]
    fn a_dangling_link_is_not_replaced_without_overwrite() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("out.json");
        std::os::unix::fs::symlink(dir.path().join("nowhere"), &path).unwrap();
        assert!(matches!(check_writable(&path, false), Err(WriteError::Exists(_))));
        assert!(matches!(write_atomic(&path, b"x", false), Err(WriteError::Exists(_))));
        assert!(std::fs::symlink_metadata(&path).unwrap().file_type().is_symlink());
        assert_eq!(names(dir.path()), ["out.json"]);
    }

    #[test]
    fn a_failed_write_leaves_nothing_behind() {
        let dir = tempfile::tempdir().unwrap();
        // The target is a non-empty folder: the move fails after the temporary file is written.
        let path = dir.path().join("taken");
        std::fs::create_dir(&path).unwrap();
        std::fs::write(path.join("inside"), "x").unwrap();
        assert!(matches!(write_atomic(&path, b"data", true), Err(WriteError::Io { .. })));
        assert_eq!(names(dir.path()), ["taken"], "the temporary file is removed");
        assert_eq!(names(&path), ["inside"]);
        // The folder does not exist: nothing can be created, and nothing is.
        let missing = dir.path().join("no/such/out.csv");
        assert!(matches!(write_atomic(&missing, b"data", false), Err(WriteError::Io { .. })));
        assert!(matches!(check_writable(&missing, false), Err(WriteError::Io { .. })));
        assert_eq!(names(dir.path()), ["taken"]);
    }

    #[cfg(unix)]
    #[test]
    fn written_files_get_the_permissions_of_a_plain_create() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let (atomic, plain) = (dir.path().join("a"), dir.path().join("b"));
        write_atomic(&atomic, b"x", false).unwrap();
        std::fs::write(&plain, b"x").unwrap();
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&atomic), mode(&plain));
    }
}

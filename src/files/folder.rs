//! Output folders (an animation, a set of plots): checked before any work, like single files
//! ([`crate::files::atomic::check_writable`]).

use std::path::{Path, PathBuf};

use crate::files::atomic::{probe, WriteError};

/// Check, before any work, that files can be written into `dir`: `dir` is a folder (or will be
/// created inside an existing, writable folder), and unless `overwrite`, none of `existing`
/// (files already in `dir` that the output would replace or leave inconsistent) is there.
/// `existing` is called only when `dir` exists.
pub fn check_folder(
    dir: &Path,
    overwrite: bool,
    existing: impl FnOnce(&Path) -> Vec<PathBuf>,
) -> Result<(), WriteError> {
    let io = |path: &Path, source| WriteError::Io { path: path.to_path_buf(), source };
    if dir.exists() {
        if !dir.is_dir() {
            return Err(io(dir, std::io::Error::new(std::io::ErrorKind::AlreadyExists, "exists and is not a folder")));
        }
        if !overwrite {
            if let Some(first) = existing(dir).into_iter().next() {
                return Err(WriteError::Exists(first));
            }
        }
        return probe(dir).map_err(|e| io(dir, e));
    }
    // The nearest existing ancestor must be a writable folder; `dir` is created when written.
    let mut ancestor = dir.parent();
    while let Some(a) = ancestor {
        let a = if a.as_os_str().is_empty() { Path::new(".") } else { a };
        if a.exists() {
            if !a.is_dir() {
                return Err(io(a, std::io::Error::new(std::io::ErrorKind::AlreadyExists, "is not a folder")));
            }
            return probe(a).map_err(|e| io(dir, e));
        }
        ancestor = a.parent();
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn existing_files_need_overwrite_and_new_folders_a_writable_parent() {
        let root = tempfile::tempdir().unwrap();
        let dir = root.path().join("a/b/c");
        assert!(check_folder(&dir, false, |_| unreachable!()).is_ok());
        assert!(!dir.exists(), "the check creates nothing");
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("x.vtu");
        std::fs::write(&f, "x").unwrap();
        let listed = |d: &Path| vec![d.join("x.vtu")];
        assert!(matches!(check_folder(&dir, false, listed), Err(WriteError::Exists(p)) if p == f));
        assert!(check_folder(&dir, true, listed).is_ok());
        assert!(matches!(check_folder(&f, true, listed), Err(WriteError::Io { .. })));
        assert!(matches!(check_folder(&f.join("sub"), true, listed), Err(WriteError::Io { .. })));
    }
}

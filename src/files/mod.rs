//! The ground floor of file output: atomic writes and output-folder checks. It imports nothing
//! from the crate, so every layer that writes files (`sweep`, `output`, `cli`) can use it.

pub mod atomic;
pub mod folder;

pub use atomic::{check_writable, occupied, write_atomic, WriteError};
pub use folder::check_folder;

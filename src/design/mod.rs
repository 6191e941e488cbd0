//! Design files: TOML schema, the materials catalog, the key table, validation with source
//! spans, and the resolution of a design into the solver's typed inputs.

pub mod apply;
pub mod catalog;
pub mod error;
pub mod inputs;
pub mod keys;
pub mod plausible;
pub mod resolve;
pub mod robustness;
pub mod rules;
pub mod schema;
pub mod target;

pub use catalog::Catalog;
pub use error::{DesignError, SourceFile};
pub use inputs::{ChannelInputs, DesignInputs, EstimatedPermeability, Origin, ResolvedName, ResolvedValue};
pub use resolve::{load, parse, Design};

//! Richards' equation along the feed path (issue 24): the self-similar profile of a uniform
//! paper ([`similarity`]) and the implicit finite-volume solver of a path of segments.

pub mod column;
pub mod similarity;

pub use similarity::{Similarity, SimilarityError};

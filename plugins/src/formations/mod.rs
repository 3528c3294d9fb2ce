//! Formation shapes.

mod offsets;

pub use offsets::OffsetsSpec;

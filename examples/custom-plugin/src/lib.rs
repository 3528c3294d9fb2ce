//! Placeholder: the example crate is being written.

//! The commands of the `cohort` program.

pub mod report;
pub mod run;

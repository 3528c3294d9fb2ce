//! Sweeps: many runs of one spec, with values varied by path, in parallel.
//!
//! A sweep file ([`sweep_file`]) names a base spec, fixed values (`set`) and blocks of varied
//! values (`vary`: grids, zipped lists, random draws, [`vary`]). Each run's spec is the base's
//! text with the values written at their paths ([`path`], [`texts`]), read by the ordinary
//! loader, so that a wrong value is reported as in any spec, located. [`execute`] validates
//! every run, runs them on a thread pool (one run per thread) and makes one row per run
//! ([`metrics`], [`table`]); [`output`] writes the sweep folder and merges shards.

pub(crate) mod derivatives;
pub mod execute;
pub mod known_fields;
pub mod lanes;
pub mod metrics;
pub mod output;
pub mod packing;
pub mod path;
pub mod ron_tree;
pub mod shard;
pub mod sweep_file;
pub mod table;
pub mod texts;
pub mod value;
pub mod vary;
pub mod whole;

pub use execute::{InvalidRun, PreparedSweep, RunRow, Shard, SweepError};
pub use output::{SweepRecord, merge};
pub use packing::LaneWidth;
pub use sweep_file::{Keep, SweepFile, SweepFileError, SweepSensitivity};
pub use vary::Seeds;
pub use whole::SweepOutcome;

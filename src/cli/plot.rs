//! `cohort plot RUN_DIR`: draw the paper-style figures of a run.

use std::path::PathBuf;

use clap::Args;

use super::report::Failure;
use crate::figures;

/// The arguments of `cohort plot`.
#[derive(Args)]
pub struct PlotArgs {
    /// A run folder (with `agents.csv` and `edges.csv`).
    pub run_dir: PathBuf,
}

/// Draws the figures and says where they are.
pub fn plot(args: PlotArgs) -> Result<(), Failure> {
    let written = figures::draw_all(&args.run_dir).map_err(|e| Failure::Output(e.to_string()))?;
    for path in written {
        super::say(format!("{}\n", path.display()));
    }
    Ok(())
}

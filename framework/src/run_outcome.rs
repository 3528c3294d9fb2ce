//! How one run of a spec ended, and the `summary.json` that says it: shared by the programs
//! that run a spec whole (`cohort run`, the Python package's `cohort.run`), so that both write
//! the same file.

use std::path::Path;

use crate::budget::RunEstimate;
use crate::error::RunError;
use crate::record::{RunSummaryFile, Status, Summary};
use crate::simulate::RunStats;

/// What a run gave: its result, what the run loop did, and its summary (wall time and
/// integrator filled in).
#[derive(Debug)]
pub struct RunOutcome {
    /// The run loop's result.
    pub result: Result<RunStats, RunError>,
    /// What the run did, also when it stopped (`Simulation::last_run`).
    pub stats: RunStats,
    /// The summary recorder's summary, if the run started.
    pub summary: Option<Summary>,
}

impl RunOutcome {
    /// The outcome of a run, with the summary's wall time and integrator from `stats`.
    pub fn new(result: Result<RunStats, RunError>, stats: RunStats, mut summary: Option<Summary>) -> Self {
        if let Some(s) = summary.as_mut() {
            s.wall_time_s = stats.wall_time.as_secs_f64();
            s.set_integrator(&stats);
        }
        RunOutcome { result, stats, summary }
    }

    /// `ok`, `interrupted`, `diverged` or `failed`.
    pub fn status(&self) -> Status {
        Status::of(&self.result)
    }

    /// The run's `summary.json`: `spec` as given (its absolute path in `spec_file`), the time
    /// step and the estimate made before the run.
    pub fn summary_file<'a>(&'a self, spec: &Path, step: f64, estimate: &RunEstimate) -> RunSummaryFile<'a> {
        let status = self.status();
        RunSummaryFile {
            spec: spec.display().to_string(),
            spec_file: spec.canonicalize().unwrap_or_else(|_| spec.to_path_buf()).display().to_string(),
            status,
            error: match (&self.result, status) {
                (Err(e), Status::Diverged | Status::Failed) => Some(e.to_string()),
                _ => None,
            },
            t_reached: self.stats.t_final,
            last_sample_t: self.summary.as_ref().map(|s| s.duration),
            step,
            steps: self.stats.steps,
            evaluations: self.stats.evaluations,
            estimate: estimate.describe(),
            summary: self.summary.as_ref(),
        }
    }
}

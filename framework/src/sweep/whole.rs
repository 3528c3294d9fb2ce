//! A whole sweep as `cohort sweep` runs it (and the Python package's `cohort.sweep`): the
//! selected runs on a thread pool, the worst ones again with their full outputs, then the table
//! and the record of `sweep.json`.

use std::path::Path;
use std::sync::atomic::Ordering;
use std::time::Instant;

use super::execute::{PreparedSweep, RunRow, Shard, SweepError};
use super::metrics::Status;
use super::output::SweepRecord;
use super::sweep_file::Keep;
use super::table::Table;

/// What a sweep gave.
#[derive(Debug)]
pub struct SweepOutcome {
    /// One row per run that ran, by index.
    pub rows: Vec<RunRow>,
    /// The rows as the table of `runs.csv` and `runs.parquet`.
    pub table: Table,
    /// What `sweep.json` records.
    pub record: SweepRecord,
}

impl SweepOutcome {
    /// Whether the sweep was stopped before every run ran.
    pub fn interrupted(&self) -> bool {
        self.record.interrupted
    }
}

impl PreparedSweep {
    /// Runs the runs of `shard` (all without one) on `threads` threads, keeps the listed runs'
    /// outputs and runs the worst again with theirs (under `runs_dir/k`), and makes the table.
    /// `file` is the sweep file as named (for the record), `started` when the sweep began, and
    /// `done` is called after each run. Once [`stop`](PreparedSweep::stop) is set no run
    /// starts, and no worst run is run again.
    pub fn run_whole(
        &self,
        file: &Path,
        threads: usize,
        shard: Option<Shard>,
        runs_dir: &Path,
        started: Instant,
        done: impl Fn() + Sync,
    ) -> Result<SweepOutcome, SweepError> {
        let select = |k: usize| shard.is_none_or(|s| s.holds(k));
        let mut rows = self.run_all(threads, select, runs_dir, done)?;
        let mut kept: Vec<usize> = match &self.sweep.keep {
            Keep::Runs(list) => list.iter().copied().filter(|&k| select(k)).collect(),
            _ => Vec::new(),
        };
        let interrupted = self.stop.load(Ordering::Relaxed);
        for k in if interrupted { Vec::new() } else { self.worst(&rows) } {
            // the worst runs again, with their full outputs (a run is deterministic)
            let row = self.run_one(&self.runs[k], Some(&runs_dir.join(k.to_string())));
            if let Some(r) = rows.iter_mut().find(|r| r.index == k) {
                r.wall_time = row.wall_time;
            }
            kept.push(k);
        }
        kept.sort_unstable();
        let table = self.table(&rows);
        let (worst_metric, worst_count) = match &self.sweep.keep {
            Keep::Worst(m, k) => (Some(m.clone()), *k),
            _ => (None, 0),
        };
        let record = SweepRecord {
            name: self.sweep.name.clone(),
            sweep_file: file.display().to_string(),
            base: self.sweep.base.display().to_string(),
            seed: self.sweep.plan.seed,
            runs: self.runs.len(),
            shard: shard.map(|s| (s.number, s.count)),
            columns: self.columns(),
            varied: self.varied_names(),
            kept,
            worst_metric,
            worst_count,
            not_ok: rows.iter().filter(|r| r.status != Status::Ok).count(),
            threads,
            wall_time_s: started.elapsed().as_secs_f64(),
            interrupted,
        };
        Ok(SweepOutcome { rows, table, record })
    }
}

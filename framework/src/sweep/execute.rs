//! Running a sweep: validate every run's spec, then run them in parallel, one row each.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use rayon::prelude::*;

use super::metrics::{MetricColumns, Status};
use super::packing::LaneWidth;
use super::path::{PathError, SpecPath};
pub use super::shard::Shard;
use super::sweep_file::{Keep, SweepFile};
use super::table::{Column, Table};
use super::texts::SpecTexts;
use super::value::{Cell, ColumnKind, Value};
use super::vary::PlannedRun;
use crate::budget::{Limits, RunEstimate};
use crate::error::{Location, RunError, SpecError};
use crate::model::Model;
use crate::record::{Recorder, Summary, SummaryRecorder, SweepRunSummaryFile, TableFormat, TableRecorder};
use crate::sensitivity::SensitivityMetric;
use crate::simulate::Simulation;
use crate::spec::LoadedSpec;

/// A run whose spec is not valid.
#[derive(Debug)]
pub struct InvalidRun {
    /// Its index.
    pub index: usize,
    /// Its varied values, `path = value`.
    pub values: String,
    /// The sweep file.
    pub sweep_file: PathBuf,
    /// Where in the sweep file the value the error points into is written (its path's
    /// string), or, when the error points at no written value, the sweep's `vary` (or `set`).
    pub location: Option<Location>,
    /// The loader's or the assembly's error (located in the edited spec).
    pub error: String,
}

impl std::fmt::Display for InvalidRun {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "run {} ({}; {}): {}",
            self.index,
            self.values,
            at(&self.sweep_file, self.location.as_ref()),
            self.error
        )
    }
}

/// `file:line:column`, or `file` where the place is not known.
fn at(file: &Path, location: Option<&Location>) -> String {
    match location {
        Some(l) => format!("{}:{}:{}", file.display(), l.line, l.column),
        None => file.display().to_string(),
    }
}

/// A sweep that cannot start.
#[derive(Debug, thiserror::Error)]
pub enum SweepError {
    /// The sweep file's `base` names a file that cannot be read.
    #[error("{}: base: cannot read the sweep's base spec `{}` (`base` is relative to the sweep file's folder): {message}", at(file, location.as_ref()), base.display())]
    BaseUnreadable {
        /// The sweep file.
        file: PathBuf,
        /// Where `base` is written in it.
        location: Option<Location>,
        /// The base spec's path, as resolved.
        base: PathBuf,
        /// Why it cannot be read.
        message: String,
    },
    /// The base spec is not valid.
    #[error(transparent)]
    Base(#[from] SpecError),
    /// A path of the sweep does not name a value of the base spec.
    #[error("{}: {error}", at(file, location.as_ref()))]
    Path {
        /// The sweep file.
        file: PathBuf,
        /// The error.
        error: PathError,
        /// Where the path is written in the sweep file.
        location: Option<crate::error::Location>,
    },
    /// Some runs' specs are not valid (the first ones are listed).
    #[error("{} of the sweep's runs have an invalid spec:{}{}", runs.len(), runs.iter().take(5).map(|r| format!("\n  {r}")).collect::<String>(), if runs.len() > 5 { format!("\n  ... and {} more", runs.len() - 5) } else { String::new() })]
    Invalid {
        /// The invalid runs, by index.
        runs: Vec<InvalidRun>,
    },
    /// The worker threads could not start.
    #[error("cannot start {0} threads: {1}")]
    Threads(usize, String),
}

/// A sweep ready to run: its base, every run's values, and the columns of its table.
pub struct PreparedSweep {
    /// The sweep file.
    pub sweep: SweepFile,
    /// The base spec's texts with the fixed values written.
    pub base: SpecTexts,
    /// Every run of the sweep.
    pub runs: Vec<PlannedRun>,
    /// The varied columns and their types.
    pub varied: Vec<Column>,
    /// The metric columns.
    pub metrics: MetricColumns,
    /// Set to stop the sweep: runs not started are skipped, running ones stop at a step
    /// boundary with status `interrupted` (a Ctrl-C handler sets it).
    pub stop: Arc<AtomicBool>,
    /// The format of the kept runs' time histories (CSV unless set).
    pub kept_format: TableFormat,
    /// How many runs to evaluate side by side ([`super::lanes`]; by default the widest that pays,
    /// [`PreparedSweep::widest_that_pays`]).
    pub lanes: LaneWidth,
    /// Why the runs cannot share lanes, if they cannot ([`super::lanes`]).
    pub packing: Option<String>,
    /// A part of the base spec written for `f64` alone (in lanes it runs one lane at a time,
    /// which costs more than lanes save), if any.
    pub part_without_lanes: Option<String>,
    /// With the sweep file's `sensitivity`: its metric and each parameter's path (`[*]`
    /// expanded), one column `d(metric)/d(path)` each after the metrics.
    pub sensitivity: Option<(SensitivityMetric, Vec<SpecPath>)>,
}

/// What one run gave.
#[derive(Clone, Debug)]
pub struct RunRow {
    /// The run's index.
    pub index: usize,
    /// Its cells, in the table's column order.
    pub cells: Vec<Cell>,
    /// Its wall-clock time (spec editing, assembly, simulation, metrics), s.
    pub wall_time: f64,
    /// Of which the simulation (the run loop with its summary), s.
    pub simulate_time: f64,
    /// How it ended.
    pub status: Status,
}

impl PreparedSweep {
    /// Plans every run of a sweep file. Paths are checked here: each must name a value the
    /// base spec writes, or a field its types know (which is then inserted). The first run's
    /// spec is loaded (for the metric columns); if it is invalid, every run is checked and
    /// the invalid ones are returned ([`SweepError::Invalid`]).
    pub fn new(sweep: SweepFile) -> Result<PreparedSweep, SweepError> {
        let mut base = match SpecTexts::read(&sweep.base) {
            Err(SpecError::Io { path, source }) => {
                return Err(SweepError::BaseUnreadable {
                    file: sweep.file.clone(),
                    location: sweep.locate_field("base"),
                    base: path,
                    message: source.to_string(),
                });
            }
            other => other?,
        };
        let path_error = |error: PathError| SweepError::Path {
            file: sweep.file.clone(),
            location: sweep.locate_path(&error.path),
            error,
        };
        for (p, v) in &sweep.plan.set {
            for q in base.expand(p).map_err(path_error)? {
                base.check_known(&q).map_err(path_error)?;
                base.set(&q, v).map_err(path_error)?;
            }
        }
        let runs: Vec<PlannedRun> = (0..sweep.plan.len())
            .into_par_iter()
            .map(|k| sweep.plan.run(k, &base))
            .collect::<Result<_, _>>()
            .map_err(path_error)?;
        // every run writes every path (a point of each block), so the first run's are all
        if let Some(first) = runs.first() {
            for (p, _) in &first.writes {
                base.check_known(p).map_err(path_error)?;
            }
            edited(&base, first).map_err(path_error)?;
        }
        let mut varied: Vec<Column> = Vec::new();
        for r in &runs {
            let mut cells = Vec::new();
            for (name, v) in &r.varied {
                v.columns(name, &mut cells);
            }
            // a varied seed is the `seed` column itself
            for (name, cell) in cells.into_iter().filter(|(n, _)| n != "seed") {
                let Some(kind) = cell.kind() else { continue };
                match varied.iter_mut().find(|c| c.name == name) {
                    Some(c) => c.kind = c.kind.unify(kind),
                    None => varied.push(Column { name, kind }),
                }
            }
        }
        // the metric columns come from the base spec with the first run's values
        let (loaded, model) = match runs.first() {
            Some(first) => match checked(&sweep, &base, first) {
                Ok(both) => both,
                Err(_) => {
                    let mut bad: Vec<InvalidRun> =
                        runs.par_iter().filter_map(|r| checked(&sweep, &base, r).err()).collect();
                    bad.sort_by_key(|r| r.index);
                    return Err(SweepError::Invalid { runs: bad });
                }
            },
            None => {
                let loaded = base.load()?;
                let model = Model::assemble(&loaded)?;
                (loaded, model)
            }
        };
        let sensitivity = sweep.sensitivity_paths(&base).map_err(path_error)?;
        let packing = super::packing::packing(&runs, sweep.plan.set.len(), &loaded, &model);
        let part_without_lanes = model.part_without_lanes();
        let sim = Simulation::new(model, loaded.spec.time.clone());
        let mut recorder = SummaryRecorder::new("base", loaded.spec.report.clone());
        recorder.start(&sim.view()).map_err(|e| SpecError::Invalid {
            file: sweep.base.clone(),
            field: "report".into(),
            message: e.to_string(),
            location: None,
        })?;
        let empty = recorder.summary().cloned().ok_or_else(|| SpecError::Invalid {
            file: sweep.base.clone(),
            field: "report".into(),
            message: "no summary".into(),
            location: None,
        })?;
        let report = &loaded.spec.report;
        let metrics = MetricColumns::from_summary(&empty, &report.formation_tolerances, report.range_tolerance);
        Ok(PreparedSweep {
            sweep,
            base,
            runs,
            varied,
            metrics,
            stop: Arc::new(AtomicBool::new(false)),
            kept_format: TableFormat::Csv,
            lanes: LaneWidth::One,
            packing,
            part_without_lanes,
            sensitivity,
        }
        .with_widest_lanes_that_pay())
    }

    /// The table's columns: `index`, `seed`, the varied values, the metrics.
    pub fn columns(&self) -> Vec<Column> {
        let mut out = vec![
            Column { name: "index".into(), kind: ColumnKind::Int },
            Column { name: "seed".into(), kind: ColumnKind::Int },
        ];
        out.extend(self.varied.iter().cloned());
        out.extend(self.metrics.columns().into_iter().map(|(name, kind)| Column { name, kind }));
        out.extend(self.sensitivity_columns());
        out
    }

    /// The spec of run k, loaded (its text edited, then read by the ordinary loader).
    pub fn load(&self, run: &PlannedRun) -> Result<LoadedSpec, String> {
        edited(&self.base, run).map_err(|e| e.to_string())?.load().map_err(|e| e.to_string())
    }

    /// The edited spec text of a run (to keep with its outputs).
    pub fn text(&self, run: &PlannedRun) -> Result<String, PathError> {
        edited(&self.base, run).map(|t| t.text)
    }

    /// `path = value, ...` of a run.
    pub fn describe(run: &PlannedRun) -> String {
        let v: Vec<String> = run.varied.iter().map(|(p, v)| format!("{p} = {}", v.describe())).collect();
        if v.is_empty() { "no varied value".into() } else { v.join(", ") }
    }

    /// Loads and assembles the spec of every run `select` accepts, in parallel, and checks its
    /// estimate against the default [`Limits`]; the invalid ones are returned, by index.
    pub fn validate(&self, select: impl Fn(usize) -> bool + Sync) -> Vec<InvalidRun> {
        let mut bad: Vec<InvalidRun> = self
            .runs
            .par_iter()
            .filter(|r| select(r.index))
            .filter_map(|r| checked(&self.sweep, &self.base, r).err())
            .collect();
        bad.sort_by_key(|r| r.index);
        bad
    }

    /// The names of the varied columns, with `seed` first when the sweep varies it (the
    /// `seed` column is then a varied value too).
    pub fn varied_names(&self) -> Vec<String> {
        let seed = self.runs.first().is_some_and(|r| r.varied.iter().any(|(n, _)| n == "seed"));
        seed.then(|| "seed".to_string()).into_iter().chain(self.varied.iter().map(|c| c.name.clone())).collect()
    }

    /// Runs one run; with `keep`, its full outputs (time histories in `kept_format`, summary,
    /// spec) go to that folder.
    pub fn run_one(&self, run: &PlannedRun, keep: Option<&Path>) -> RunRow {
        let started = Instant::now();
        let mut simulate_time = 0.0;
        let ended = self.simulate(run, keep, &mut simulate_time);
        self.row(run, ended, started.elapsed().as_secs_f64(), simulate_time)
    }

    /// The row of a run that ended so, in `wall_time` s of which `simulate_time` simulating.
    pub(crate) fn row(&self, run: &PlannedRun, ended: RunEnd, wall_time: f64, simulate_time: f64) -> RunRow {
        let (summary, status, mut message, t_end) = match ended {
            Ok((summary, t)) => (summary, Status::Ok, String::new(), t),
            Err(stopped) => (stopped.0, stopped.1, stopped.2, stopped.3),
        };
        let derivatives_started = Instant::now();
        let derivatives = self.sensitivity_cells(run, status == Status::Ok, &mut message);
        let wall_time = wall_time + derivatives_started.elapsed().as_secs_f64();
        let mut cells = vec![Cell::Int(run.index as i64), Cell::Int(run.seed.0 as i64)];
        let mut varied = Vec::new();
        for (name, v) in &run.varied {
            v.columns(name, &mut varied);
        }
        for c in &self.varied {
            let cell = varied.iter().find(|(n, _)| *n == c.name).map(|(_, x)| x.clone()).unwrap_or(Cell::Null);
            cells.push(match (c.kind, cell) {
                (ColumnKind::Float, Cell::Int(i)) => Cell::Float(i as f64),
                (ColumnKind::Text, Cell::Null) => Cell::Null,
                (ColumnKind::Text, x) if x.kind() != Some(ColumnKind::Text) => Cell::Text(super::table::cell_text(&x)),
                (_, x) => x,
            });
        }
        cells.extend(self.metrics.cells(summary.as_ref(), status, &message, t_end));
        cells.extend(derivatives);
        RunRow { index: run.index, cells, wall_time, simulate_time, status }
    }

    /// The run's spec loaded and assembled, or why not.
    pub(crate) fn assemble(&self, run: &PlannedRun) -> Result<(LoadedSpec, Model), String> {
        let loaded = self.load(run)?;
        let model = Model::assemble(&loaded).map_err(|e| e.to_string())?;
        Ok((loaded, model))
    }

    /// The run's summary and final time, or, if it stopped, what it has of its summary, how it
    /// ended, why, and when.
    fn simulate(&self, run: &PlannedRun, keep: Option<&Path>, simulate_time: &mut f64) -> RunEnd {
        let failed = |m: String| Box::new((None, Status::Failed, m, 0.0));
        let (loaded, model) = self.assemble(run).map_err(failed)?;
        let time = loaded.spec.time.clone();
        let mut sim = Simulation::new(model, time);
        sim.stop_when(self.stop.clone());
        let mut summary = SummaryRecorder::new(loaded.name(), loaded.spec.report.clone());
        let result = match keep {
            Some(dir) => {
                std::fs::create_dir_all(dir).map_err(|e| failed(format!("cannot create {}: {e}", dir.display())))?;
                if let Ok(text) = self.text(run) {
                    let _ = std::fs::write(dir.join("spec.ron"), text);
                }
                let mut tables = TableRecorder::with_format(dir, self.kept_format);
                let mut recorders: Vec<&mut dyn Recorder> = vec![&mut tables, &mut summary];
                sim.run(&mut recorders, |_| {})
            }
            None => sim.run(&mut [&mut summary], |_| {}),
        };
        // the run loop's own time, also for a run that stopped
        let stats = sim.last_run().clone();
        *simulate_time = stats.wall_time.as_secs_f64();
        let mut s = summary.into_summary();
        let t_end = s.as_ref().map(|s| s.duration).unwrap_or(0.0);
        if let Some(dir) = keep {
            // a kept run's summary.json, whatever happened: how it ended and what it recorded
            if let Some(s) = s.as_mut() {
                s.wall_time_s = stats.wall_time.as_secs_f64();
                s.set_integrator(&stats);
            }
            let status = Status::of(&result);
            let file = SweepRunSummaryFile {
                run: run.index,
                seed: run.seed.0,
                status,
                error: result.as_ref().err().map(|e| e.to_string()),
                t_reached: stats.t_final,
                steps: stats.steps,
                summary: s.as_ref(),
            };
            let _ = std::fs::write(dir.join("summary.json"), file.to_json().unwrap_or_default());
        }
        run_end(s, result.map(|stats| stats.t_final), t_end)
    }

    /// Runs every run `select` accepts on `threads` threads (each run on one thread), in
    /// index order; `done` is called after each run. Rows come back by index; once
    /// [`stop`](PreparedSweep::stop) is set, the runs not started yet give no row.
    pub fn run_all(
        &self,
        threads: usize,
        select: impl Fn(usize) -> bool + Sync,
        keep_dir: &Path,
        done: impl Fn() + Sync,
    ) -> Result<Vec<RunRow>, SweepError> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads.max(1))
            .thread_name(|k| format!("sweep-{k}"))
            .build()
            .map_err(|e| SweepError::Threads(threads, e.to_string()))?;
        let keep_listed = |k: usize| matches!(&self.sweep.keep, Keep::Runs(list) if list.contains(&k));
        if self.lanes == LaneWidth::Four && self.packing.is_none() {
            let (select, keep_listed, done) = (&select, &keep_listed, &done);
            return Ok(pool.install(|| self.run_all_in_lanes(select, keep_dir, keep_listed, done)));
        }
        let rows: Vec<RunRow> = pool.install(|| {
            self.runs
                .par_iter()
                .with_max_len(1)
                .filter(|r| select(r.index))
                .filter_map(|r| {
                    if self.stop.load(Ordering::Relaxed) {
                        return None;
                    }
                    let dir = keep_listed(r.index).then(|| keep_dir.join(r.index.to_string()));
                    let row = self.run_one(r, dir.as_deref());
                    done();
                    Some(row)
                })
                .collect()
        });
        Ok(rows)
    }

    /// [`run_all`](Self::run_all) with four runs side by side: the selected runs in groups of
    /// four by index, the kept ones alone.
    fn run_all_in_lanes(
        &self,
        select: &(impl Fn(usize) -> bool + Sync),
        keep_dir: &Path,
        keep_listed: &(impl Fn(usize) -> bool + Sync),
        done: &(impl Fn() + Sync),
    ) -> Vec<RunRow> {
        let (kept, packed): (Vec<&PlannedRun>, Vec<&PlannedRun>) =
            self.runs.iter().filter(|r| select(r.index)).partition(|r| keep_listed(r.index));
        let groups: Vec<Vec<&PlannedRun>> =
            kept.into_iter().map(|r| vec![r]).chain(packed.chunks(crate::run::LANES).map(|c| c.to_vec())).collect();
        let mut rows: Vec<RunRow> = groups
            .par_iter()
            .with_max_len(1)
            .flat_map_iter(|group| {
                if self.stop.load(Ordering::Relaxed) {
                    return Vec::new();
                }
                let rows = match group.as_slice() {
                    [one] if keep_listed(one.index) => {
                        vec![self.run_one(one, Some(&keep_dir.join(one.index.to_string())))]
                    }
                    runs => self.run_in_lanes(runs),
                };
                rows.iter().for_each(|_| done());
                rows
            })
            .collect();
        rows.sort_by_key(|r| r.index);
        rows
    }

    /// The runs that `Worst(metric, k)` keeps among these rows: the k largest values of the
    /// metric (a run without it, failed or never settled, counts as the worst), ties by index.
    pub fn worst(&self, rows: &[RunRow]) -> Vec<usize> {
        let Keep::Worst(metric, k) = &self.sweep.keep else { return Vec::new() };
        let Some(col) = self.columns().iter().position(|c| c.name == *metric) else { return Vec::new() };
        let mut scored: Vec<(f64, usize)> = rows
            .iter()
            .map(|r| (r.cells[col].as_f64().filter(|v| !v.is_nan()).unwrap_or(f64::INFINITY), r.index))
            .collect();
        scored.sort_by(|a, b| b.0.total_cmp(&a.0).then(a.1.cmp(&b.1)));
        scored.into_iter().take(*k).map(|(_, i)| i).collect()
    }

    /// Whether a metric named in `keep` is a column.
    pub fn check_keep(&self) -> Result<(), String> {
        if let Keep::Worst(metric, _) = &self.sweep.keep {
            let cols = self.columns();
            if !cols.iter().any(|c| c.name == *metric && c.kind == ColumnKind::Float) {
                let names: Vec<String> =
                    cols.iter().filter(|c| c.kind == ColumnKind::Float).map(|c| format!("`{}`", c.name)).collect();
                return Err(format!("keep: `{metric}` is not a metric; the numeric columns are {}", names.join(", ")));
            }
        }
        if let Keep::Runs(list) = &self.sweep.keep
            && let Some(k) = list.iter().find(|&&k| k >= self.runs.len())
        {
            return Err(format!("keep: run {k} does not exist; the sweep has {} runs", self.runs.len()));
        }
        Ok(())
    }

    /// The table of these rows.
    pub fn table(&self, rows: &[RunRow]) -> Table {
        Table { columns: self.columns(), rows: rows.iter().map(|r| r.cells.clone()).collect() }
    }
}

/// How a run ended, for its row: its summary and final time, or, if it stopped, what it has of
/// its summary, how it ended, why, and when.
pub(crate) type RunEnd = Result<(Option<Summary>, f64), Box<(Option<Summary>, Status, String, f64)>>;

/// The end of a run whose result is `result` (its final time, or its error) and whose summary
/// is `summary`, recorded up to `t_recorded`.
pub(crate) fn run_end(summary: Option<Summary>, result: Result<f64, RunError>, t_recorded: f64) -> RunEnd {
    match result {
        Ok(t) => Ok((summary, t)),
        Err(e @ (RunError::NonFinite { t, .. } | RunError::OutOfBounds { t, .. })) => {
            Err(Box::new((summary, Status::Diverged, e.to_string(), t)))
        }
        Err(e @ RunError::Interrupted { t }) => Err(Box::new((summary, Status::Interrupted, e.to_string(), t))),
        Err(e) => Err(Box::new((summary, Status::Failed, e.to_string(), t_recorded))),
    }
}

/// The base's texts with a run's values written, and its seed unless it writes one itself.
pub(crate) fn edited(base: &SpecTexts, run: &PlannedRun) -> Result<SpecTexts, PathError> {
    let mut t = base.clone();
    for (p, v) in &run.writes {
        t.set(p, v)?;
    }
    if !run.writes.iter().any(|(p, _)| p.is_seed()) {
        t.set(&SpecPath::parse("seed")?, &Value::Int(run.seed.0 as i64))?;
    }
    Ok(t)
}

/// A run's spec loaded and assembled, its estimate within the default [`Limits`]; or the run
/// as invalid, with where in the sweep file the value the error points into is written.
fn checked(sweep: &SweepFile, base: &SpecTexts, run: &PlannedRun) -> Result<(LoadedSpec, Model), InvalidRun> {
    let invalid = |error: String, at: Option<(PathBuf, Location)>, texts: Option<&SpecTexts>| {
        let culprit = at.zip(texts).and_then(|((file, l), t)| t.written_at(&run.writes, &file, l));
        let location = culprit
            .and_then(|p| sweep.locate_path(&p.to_string()))
            .or_else(|| sweep.locate_field("vary"))
            .or_else(|| sweep.locate_field("set"));
        InvalidRun {
            index: run.index,
            values: PreparedSweep::describe(run),
            sweep_file: sweep.file.clone(),
            location,
            error,
        }
    };
    let texts = edited(base, run).map_err(|e| invalid(e.to_string(), None, None))?;
    let located = |e: &SpecError| match e {
        SpecError::Parse { file, location, .. } => Some((file.clone(), location.clone())),
        SpecError::Invalid { file, location: Some(l), .. } => Some((file.clone(), l.clone())),
        _ => None,
    };
    let loaded = texts.load().map_err(|e| invalid(e.to_string(), located(&e), Some(&texts)))?;
    let model = Model::assemble(&loaded).map_err(|e| invalid(e.to_string(), located(&e), Some(&texts)))?;
    let estimate = RunEstimate::new(&loaded.spec, &model, false);
    Limits::default().check(&estimate, &loaded).map_err(|e| invalid(e.to_string(), located(&e), Some(&texts)))?;
    Ok((loaded, model))
}

//! `cohort.run` and `Run`: a spec run whole, as `cohort run` runs it (the same recorders, the
//! same `summary.json`), with its tables kept in memory as the Arrow batches that
//! `agents.parquet` and `edges.parquet` are written from, and, with `out`, its files written.

use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;

use cohort::budget::{Limits, RunEstimate};
use cohort::model::Model;
use cohort::record::{ArrowTable, Recorder, RunFolder, Status, SummaryRecorder, TableFormat, TableRecorder};
use cohort::run::Threads;
use cohort::run_outcome::RunOutcome;
use cohort::simulate::Simulation;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

use crate::errors::{RunError, run_error, spec_error};
use crate::interrupt::{Report, run_interruptible};
use crate::python_law::{attach_laws, take_raised};
use crate::spec::Spec;
use crate::table::Table;

/// A finished run.
#[pyclass(module = "cohort", frozen)]
pub struct Run {
    status: Status,
    error: Option<String>,
    summary_json: String,
    out: Option<PathBuf>,
    agents: Py<Table>,
    edges: Py<Table>,
}

fn format_of(format: Option<&str>) -> PyResult<TableFormat> {
    match format {
        None | Some("parquet") => Ok(TableFormat::Parquet),
        Some("csv") => Ok(TableFormat::Csv),
        Some(other) => Err(PyValueError::new_err(format!("format `{other}`: write `csv` or `parquet`"))),
    }
}

fn table(py: Python<'_>, t: Option<ArrowTable>) -> PyResult<Py<Table>> {
    let t = t.unwrap_or_else(|| ArrowTable { schema: Arc::new(arrow_schema::Schema::empty()), batches: Vec::new() });
    Py::new(py, Table::new(t.schema, t.batches))
}

/// Runs a spec (a `Spec`, or a path to one) to its end. The GIL is released while it runs;
/// Ctrl-C stops it at the end of a step, the recorders finish (the summary says
/// `interrupted`) and `KeyboardInterrupt` is raised. A run that diverges raises nothing: its
/// `status` says so. With `out` the run's files are written there as `cohort run` writes them
/// (`format` `parquet`, the default here, or `csv`; no figures, no recording), and without it
/// nothing is written. `threads` as `cohort run --threads`; `progress=True` shows the
/// simulated time on stderr, a callable is called with it.
#[pyfunction]
#[pyo3(signature = (spec, out=None, format=None, threads=None, progress=None, *, force=false, no_limits=false))]
#[allow(clippy::too_many_arguments)]
pub fn run(
    py: Python<'_>,
    spec: &Bound<'_, PyAny>,
    out: Option<PathBuf>,
    format: Option<&str>,
    threads: Option<usize>,
    progress: Option<&Bound<'_, PyAny>>,
    force: bool,
    no_limits: bool,
) -> PyResult<Run> {
    let spec: Spec = match spec.extract::<Spec>() {
        Ok(s) => s,
        Err(_) => crate::spec::load(py, Some(spec.extract::<PathBuf>()?), None, None)?,
    };
    if out.is_none() && format.is_some() {
        return Err(PyValueError::new_err("format names the files written in `out`: give `out` too"));
    }
    let format = format_of(format)?;
    let loaded = spec.loaded(py)?;
    let name = loaded.name();
    let model = Model::assemble(&loaded).map_err(|e| spec_error(py, &e))?;
    let estimate = RunEstimate::new(&loaded.spec, &model, false);
    let limits = if no_limits { Limits::none() } else { Limits::default() };
    limits.check(&estimate, &loaded).map_err(|e| spec_error(py, &e))?;
    if let Some(dir) = &out {
        RunFolder::prepare(dir, spec.file(), force).map_err(|e| run_error(e.to_string()))?;
    }
    let time = loaded.spec.time.clone();
    let mut sim = Simulation::new(model, time.clone());
    let threads = match threads {
        Some(n) => Threads::Exactly(n),
        None => Threads::UpTo(std::thread::available_parallelism().map_or(1, |n| n.get())),
    };
    sim.set_threads(threads).map_err(run_error)?;
    let stop = Arc::new(AtomicBool::new(false));
    sim.stop_when(stop.clone());
    let raised = attach_laws(py, &mut sim)?;
    let report = Report::from_arg(progress, "simulated", time.duration)?;
    let report_name = name.clone();
    let report_spec = loaded.spec.report.clone();
    let files_dir = out.clone();
    let (outcome, memory, pending) = {
        let ((outcome, memory), pending) = run_interruptible(py, &stop, report, move |progress| {
            let (mut memory, slot) = TableRecorder::in_memory();
            let mut files = files_dir.as_ref().map(|dir| TableRecorder::with_format(dir, format));
            let mut summary = SummaryRecorder::new(&report_name, report_spec);
            let mut recorders: Vec<&mut dyn Recorder> = vec![&mut memory, &mut summary];
            if let Some(f) = files.as_mut() {
                recorders.push(f);
            }
            let result = sim.run(&mut recorders, |t| progress.set(t));
            drop(recorders);
            let outcome = RunOutcome::new(result, sim.last_run().clone(), summary.into_summary());
            (outcome, slot.take())
        });
        (outcome, memory, pending)
    };
    let summary_json = outcome.summary_file(spec.file(), time.step, &estimate).to_json().unwrap_or_default();
    if let Some(dir) = &out {
        let path = dir.join("summary.json");
        std::fs::write(&path, &summary_json).map_err(|e| run_error(format!("cannot write {}: {e}", path.display())))?;
    }
    if let Some(e) = take_raised(&raised) {
        return Err(e);
    }
    if let Some(e) = pending {
        return Err(e);
    }
    let (agents, edges) = match memory {
        Some(t) => (Some(t.agents), Some(t.edges)),
        None => (None, None),
    };
    let status = outcome.status();
    let run = Run {
        status,
        error: outcome.result.as_ref().err().map(|e| e.to_string()),
        summary_json,
        out,
        agents: table(py, agents)?,
        edges: table(py, edges)?,
    };
    if status == Status::Failed {
        let err = RunError::new_err(run.error.clone().unwrap_or_default());
        err.value(py).setattr("run", Py::new(py, run)?)?;
        return Err(err);
    }
    Ok(run)
}

#[pymethods]
impl Run {
    /// How the run ended: `ok`, `diverged` or `interrupted` (a failed run raises `RunError`).
    #[getter]
    fn status(&self) -> &'static str {
        self.status.as_str()
    }

    /// Why it stopped early, if it did.
    #[getter]
    fn error(&self) -> Option<String> {
        self.error.clone()
    }

    /// `summary.json` as a dict.
    #[getter]
    fn summary<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        py.import("json")?.call_method1("loads", (self.summary_json.as_str(),))
    }

    /// The folder the run's files were written to (`None` without `out`).
    #[getter]
    fn out(&self) -> Option<PathBuf> {
        self.out.clone()
    }

    /// One row per sample per agent: the columns of `agents.parquet`.
    #[getter]
    fn agents(&self, py: Python<'_>) -> Py<Table> {
        self.agents.clone_ref(py)
    }

    /// One row per sample per observed edge: the columns of `edges.parquet`.
    #[getter]
    fn edges(&self, py: Python<'_>) -> Py<Table> {
        self.edges.clone_ref(py)
    }

    fn __repr__(&self) -> String {
        format!(
            "cohort.Run(status={:?}, out={:?})",
            self.status.as_str(),
            self.out.as_ref().map(|p| p.display().to_string())
        )
    }
}

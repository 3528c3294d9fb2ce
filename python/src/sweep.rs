//! `cohort.sweep`: a sweep file (or its text) run as `cohort sweep` runs it, returning the rows
//! of `runs.parquet` as a table (the same record batch that file is written from); with a shard,
//! that shard's rows, those of `cohort sweep --shard K/N`'s `shard-K-of-N.parquet`.

use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
use std::time::Instant;

use cohort::sweep::{PreparedSweep, Shard, SweepError, SweepFile, output};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyString, PyTuple};

use crate::errors::{SpecError, located, run_error, spec_error};
use crate::interrupt::{Report, run_interruptible};
use crate::table::Table;

/// The sweep's file and, when it was given as text, its text.
fn source(sweep: &Bound<'_, PyAny>) -> PyResult<(PathBuf, Option<String>)> {
    if let Ok(s) = sweep.cast::<PyString>() {
        let s = s.to_str()?;
        if !Path::new(s).is_file() && s.contains('(') {
            let file = std::env::current_dir().unwrap_or_default().join("sweep.ron");
            return Ok((file, Some(s.to_string())));
        }
    }
    Ok((sweep.extract::<PathBuf>()?, None))
}

/// The shard of `shard=`: `(k, n)` or `"k/n"`, k counted from 1 as `--shard K/N` counts; a
/// shard that does not exist is a ValueError with the command line's message.
fn shard_of(shard: Option<&Bound<'_, PyAny>>) -> PyResult<Option<Shard>> {
    let Some(shard) = shard.filter(|s| !s.is_none()) else { return Ok(None) };
    let text = if let Ok(s) = shard.cast::<PyString>() {
        s.to_str()?.to_string()
    } else if let Ok(t) = shard.cast::<PyTuple>()
        && t.len() == 2
    {
        let (k, n): (i64, i64) = t.extract()?;
        format!("{k}/{n}")
    } else {
        return Err(PyValueError::new_err(format!(
            "shard: expected (k, n) or \"k/n\" with 1 <= k <= n (`(1, 3)` is the first of three shards), got {}",
            shard.repr()?
        )));
    };
    Shard::parse(&text, "shard").map(Some).map_err(PyValueError::new_err)
}

/// The Python error of a sweep that cannot start.
fn sweep_error(py: Python<'_>, e: SweepError) -> PyErr {
    match &e {
        SweepError::Base(s) => spec_error(py, s),
        SweepError::BaseUnreadable { file, location, .. } | SweepError::Path { file, location, .. } => {
            located::<SpecError>(py, e.to_string(), Some(file), location.as_ref())
        }
        SweepError::Invalid { runs } => {
            let first = runs.first();
            located::<SpecError>(
                py,
                e.to_string(),
                first.map(|r| r.sweep_file.as_path()),
                first.and_then(|r| r.location.as_ref()),
            )
        }
        SweepError::Threads(..) => run_error(e.to_string()),
    }
}

/// Runs a sweep (a sweep file's path, or its text: a str that names no file and holds RON;
/// its `base` is then relative to the working folder) on `threads` threads (default: every
/// core) and returns its rows, those of `runs.parquet`. With `out` the sweep folder is written
/// as `cohort sweep --out` writes it (the kept runs' time histories in `format`, `csv` by
/// default); without it nothing is kept. With `shard=(k, n)` (k from 1 to n) only the runs
/// whose index modulo n is k − 1 run, as with `cohort sweep --shard k/n`: the rows are that
/// shard's, and `out` gets `shard-k-of-n.*` (`merge_shards` joins the shards' tables, `cohort
/// sweep merge` their folder). `lanes` is 1 or 4 runs side by side on each thread, as `cohort
/// sweep --lanes`; by default the widest that pays (4 when the runs differ only in initial
/// conditions and seeds and every part has a lane form). Ctrl-C stops it: no new run starts, the running ones
/// stop at their next step, and `KeyboardInterrupt` is raised after the rows are written.
#[pyfunction]
#[pyo3(signature = (sweep, threads=None, out=None, format=None, progress=None, shard=None, lanes=None))]
pub fn sweep(
    py: Python<'_>,
    sweep: &Bound<'_, PyAny>,
    threads: Option<usize>,
    out: Option<PathBuf>,
    format: Option<&str>,
    progress: Option<&Bound<'_, PyAny>>,
    shard: Option<&Bound<'_, PyAny>>,
    lanes: Option<usize>,
) -> PyResult<Table> {
    let started = Instant::now();
    let shard = shard_of(shard)?;
    let select = |k: usize| shard.is_none_or(|s| s.holds(k));
    let (file, text) = source(sweep)?;
    let read = match text {
        Some(text) => SweepFile::parse(text, &file),
        None => SweepFile::read(&file),
    };
    let parsed = read.map_err(|e| located::<SpecError>(py, e.to_string(), Some(&e.file), Some(&e.location)))?;
    let mut prepared = PreparedSweep::new(parsed).map_err(|e| sweep_error(py, e))?;
    prepared
        .check_keep()
        .map_err(|m| located::<SpecError>(py, m, Some(&file), prepared.sweep.locate_field("keep").as_ref()))?;
    let invalid = prepared.validate(select);
    if !invalid.is_empty() {
        return Err(sweep_error(py, SweepError::Invalid { runs: invalid }));
    }
    prepared.kept_format = match format {
        None | Some("csv") => cohort::record::TableFormat::Csv,
        Some("parquet") => cohort::record::TableFormat::Parquet,
        Some(other) => return Err(PyValueError::new_err(format!("format `{other}`: write `csv` or `parquet`"))),
    };
    if let Some(width) = lanes {
        prepared.lanes = match width {
            1 => cohort::sweep::LaneWidth::One,
            4 => cohort::sweep::LaneWidth::Four,
            other => {
                return Err(PyValueError::new_err(format!(
                    "lanes={other}: 1 (one run at a time) or 4 (four runs side by side)"
                )));
            }
        };
    }
    let stop = Arc::new(AtomicBool::new(false));
    prepared.stop = stop.clone();
    let threads = threads.unwrap_or_else(|| std::thread::available_parallelism().map_or(1, |n| n.get())).max(1);
    let scratch = out.is_none().then(|| {
        std::env::temp_dir().join(format!("cohort-sweep-{}-{}", std::process::id(), started.elapsed().as_nanos()))
    });
    let runs_dir = match (&out, &scratch) {
        (Some(dir), _) => dir.join("runs"),
        (None, Some(s)) => s.clone(),
        (None, None) => unreachable!("a folder for the kept runs"),
    };
    let chosen = (0..prepared.runs.len()).filter(|&k| select(k)).count();
    let report = Report::from_arg(progress, "runs", chosen as f64)?;
    let done = AtomicUsize::new(0);
    let (outcome, pending) = run_interruptible(py, &stop, report, |progress| {
        prepared.run_whole(&file, threads, shard, &runs_dir, started, || {
            progress.set((done.fetch_add(1, Ordering::Relaxed) + 1) as f64);
        })
    });
    if let Some(s) = &scratch {
        let _ = std::fs::remove_dir_all(s);
    }
    let outcome = outcome.map_err(|e| sweep_error(py, e))?;
    if let Some(dir) = &out {
        output::write(dir, shard, &outcome.table, &outcome.rows, &outcome.record)
            .map_err(|e| run_error(e.to_string()))?;
    }
    if let Some(e) = pending {
        return Err(e);
    }
    let batch = outcome.table.to_record_batch().map_err(|e| run_error(e.to_string()))?;
    Ok(Table::new(batch.schema(), vec![batch]))
}

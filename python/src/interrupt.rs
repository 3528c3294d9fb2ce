//! A long call (a run, a sweep) that releases the GIL and stays interruptible: the work runs on
//! a thread of its own while the calling thread, every [`POLL`], takes the GIL back for a
//! moment to let Python handle its signals (`py.check_signals()`: Ctrl-C raises
//! `KeyboardInterrupt` there) and to report progress. A Python error there sets the stop flag,
//! which the run polls after every step (as the command line's Ctrl-C handler does,
//! `src/cli/interrupt.rs`), so that the recorders finish and the summary says `interrupted`
//! before the error reaches the caller.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc::{RecvTimeoutError, channel};
use std::time::Duration;

use pyo3::prelude::*;

/// How often the calling thread looks at Python's signals.
const POLL: Duration = Duration::from_millis(20);

/// Where the work says how far it got (a float, read by the calling thread).
#[derive(Default)]
pub struct Progress(AtomicU64);

impl Progress {
    pub fn set(&self, value: f64) {
        self.0.store(value.to_bits(), Ordering::Relaxed);
    }

    fn get(&self) -> f64 {
        f64::from_bits(self.0.load(Ordering::Relaxed))
    }
}

/// How progress is shown: not at all, on `sys.stderr` (`label value / total`), or by calling a
/// Python function with the value.
pub enum Report {
    Quiet,
    Stderr { label: &'static str, total: f64 },
    Call(Py<PyAny>),
}

impl Report {
    /// `False`/`None` quiet, `True` on stderr, a callable called.
    pub fn from_arg(progress: Option<&Bound<'_, PyAny>>, label: &'static str, total: f64) -> PyResult<Report> {
        Ok(match progress {
            None => Report::Quiet,
            Some(p) if p.is_callable() => Report::Call(p.clone().unbind()),
            Some(p) if p.is_truthy()? => Report::Stderr { label, total },
            Some(_) => Report::Quiet,
        })
    }

    fn show(&self, py: Python<'_>, value: f64, last: bool) -> PyResult<()> {
        match self {
            Report::Quiet => Ok(()),
            Report::Call(f) => f.call1(py, (value,)).map(|_| ()),
            Report::Stderr { label, total } => {
                let end = if last { "\n" } else { "" };
                let line = format!("\r{label} {value:.3} / {total}{end}");
                py.import("sys")?.getattr("stderr")?.call_method1("write", (line,)).map(|_| ())
            }
        }
    }
}

/// Runs `work` without the GIL on a thread of its own; returns what it returned and the first
/// Python error raised while it ran (a `KeyboardInterrupt`, or an error of the progress
/// callable), after which `stop` was set.
pub fn run_interruptible<T: Send>(
    py: Python<'_>,
    stop: &Arc<AtomicBool>,
    report: Report,
    work: impl FnOnce(&Progress) -> T + Send,
) -> (T, Option<PyErr>) {
    let progress = Progress::default();
    py.detach(|| {
        std::thread::scope(|s| {
            let (tx, rx) = channel();
            let progress = &progress;
            std::thread::Builder::new()
                .name("cohort-run".into())
                .spawn_scoped(s, move || {
                    let _ = tx.send(work(progress));
                })
                .expect("a thread for the run");
            let mut pending: Option<PyErr> = None;
            loop {
                match rx.recv_timeout(POLL) {
                    Ok(out) => {
                        if pending.is_none() {
                            pending = Python::attach(|py| report.show(py, progress.get(), true).err());
                        }
                        return (out, pending);
                    }
                    Err(RecvTimeoutError::Timeout) if pending.is_none() => {
                        pending = Python::attach(|py| {
                            py.check_signals().and_then(|()| report.show(py, progress.get(), false)).err()
                        });
                        if pending.is_some() {
                            stop.store(true, Ordering::SeqCst);
                        }
                    }
                    Err(RecvTimeoutError::Timeout) => {}
                    // the work panicked (the scope passes its panic on)
                    Err(RecvTimeoutError::Disconnected) => panic!("the run's thread stopped without an answer"),
                }
            }
        })
    })
}

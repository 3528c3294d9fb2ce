//! `cohort.Simulation`: a run stepped from Python. `advance(until)` integrates to a time and
//! stops there, `observe()` shows the run there, `set_input` changes an external input, and
//! `snapshot()` / `restore()` copy the run state out and back. The steps are those of one whole
//! run (`cohort::simulate::Simulation::advance`): stepping in chunks that end on the run's grid
//! gives the bits of one run.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use cohort::error::RunError as CohortRunError;
use cohort::model::Model;
use cohort::run::{RunState, RunView, Threads};
use cohort::simulate::Simulation as Inner;
use numpy::{PyArray1, PyArrayMethods};
use pyo3::exceptions::{PyKeyError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{run_error, spec_error};
use crate::interrupt::{Report, run_interruptible};
use crate::python_law::{Raised, attach_laws, take_raised};
use crate::spec::Spec;

/// A run stepped from Python.
#[pyclass(module = "cohort")]
pub struct Simulation {
    sim: Inner,
    stop: Arc<AtomicBool>,
    raised: Raised,
    /// Why the run cannot go on (it diverged), once it cannot.
    ended: Option<String>,
}

/// A copy of a run's state (`Simulation.snapshot()`), to `restore` into a run of the same spec.
#[pyclass(module = "cohort", frozen)]
pub struct Snapshot {
    state: RunState,
}

#[pymethods]
impl Snapshot {
    /// The run's time when the snapshot was taken, s.
    #[getter]
    fn t(&self) -> f64 {
        self.state.t()
    }

    fn __repr__(&self) -> String {
        format!("cohort.Snapshot(t={})", self.state.t())
    }
}

/// Rows of `dim` numbers, one per agent, as an (n, dim) array.
fn rows<'py>(py: Python<'py>, data: Vec<f64>, n: usize, dim: usize) -> PyResult<Bound<'py, PyAny>> {
    Ok(PyArray1::from_vec(py, data).reshape([n, dim])?.into_any())
}

/// The body's numbers of one agent: position, velocity, Euler angles, angular velocity (each
/// three) and the rotation body → inertial (nine, row by row).
fn body_fields(view: &RunView<'_>, a: usize) -> [(&'static str, Vec<f64>); 5] {
    let b = view.body(a);
    let r = b.rotation;
    [
        ("body.position", b.position.as_slice().to_vec()),
        ("body.velocity", b.velocity.as_slice().to_vec()),
        ("body.euler", b.euler.as_slice().to_vec()),
        ("body.angular_velocity", b.angular_velocity.as_slice().to_vec()),
        ("body.rotation", (0..3).flat_map(|i| (0..3).map(move |j| r[(i, j)])).collect()),
    ]
}

impl Simulation {
    fn agent_index(&self, agent: &str) -> PyResult<usize> {
        let names = self.sim.model().agent_names();
        names.iter().position(|n| n == agent).ok_or_else(|| {
            let known = names.iter().map(|n| format!("`{n}`")).collect::<Vec<_>>().join(", ");
            PyKeyError::new_err(format!("no agent is named `{agent}`; the agents are {known}"))
        })
    }
}

#[pymethods]
impl Simulation {
    /// Assembles `spec` (a `Spec`, or a path to one) and computes x(0). Python laws its
    /// `PythonLaw` parts name (`@cohort.protocol`) are attached. `threads` as `cohort run
    /// --threads` (default 1: a stepped run is often small, and stepped often).
    #[new]
    #[pyo3(signature = (spec, threads=None))]
    fn new(py: Python<'_>, spec: &Bound<'_, PyAny>, threads: Option<usize>) -> PyResult<Self> {
        let spec: Spec = match spec.extract::<Spec>() {
            Ok(s) => s,
            Err(_) => crate::spec::load(py, Some(spec.extract::<std::path::PathBuf>()?), None, None)?,
        };
        let loaded = spec.loaded(py)?;
        let model = Model::assemble(&loaded).map_err(|e| spec_error(py, &e))?;
        let mut sim = Inner::new(model, loaded.spec.time.clone());
        sim.set_threads(Threads::Exactly(threads.unwrap_or(1).max(1))).map_err(run_error)?;
        let stop = Arc::new(AtomicBool::new(false));
        sim.stop_when(stop.clone());
        let raised = attach_laws(py, &mut sim)?;
        Ok(Simulation { sim, stop, raised, ended: None })
    }

    /// The run's time, s.
    #[getter]
    fn t(&self) -> f64 {
        self.sim.t()
    }

    /// The spec's duration, s: the run advances no further.
    #[getter]
    fn duration(&self) -> f64 {
        self.sim.time().duration
    }

    /// The spec's time step, s.
    #[getter]
    fn step(&self) -> f64 {
        self.sim.time().step
    }

    /// The agents' names, in the spec's order (the rows of `observe()`).
    #[getter]
    fn agents(&self) -> Vec<String> {
        self.sim.model().agent_names().to_vec()
    }

    /// The external inputs of `agent`: their names and lengths.
    fn inputs(&self, agent: &str) -> PyResult<Vec<(String, usize)>> {
        let a = self.agent_index(agent)?;
        Ok(self.sim.model().external_inputs(a).map(|e| (e.name.to_string(), e.initial.len())).collect())
    }

    /// The edges, as (receiver, sender) names, in the order of `observe_edges()`' rows.
    #[getter]
    fn edges(&self) -> Vec<(String, String)> {
        let model = self.sim.model();
        model
            .edges()
            .iter()
            .map(|e| (model.agent_names()[e.receiver].clone(), model.node_name(e.sender).to_string()))
            .collect()
    }

    /// Starts again from x(0), with the spec's seed or `seed`; external inputs return to their
    /// initial values.
    #[pyo3(signature = (seed=None))]
    fn reset(&mut self, seed: Option<u64>) {
        self.sim.reset(seed);
        self.ended = None;
    }

    /// Integrates to `until` s (at most the duration), calling the Python laws at their times,
    /// and returns how the run stands: `ok`, or `diverged` when a number became NaN or left the
    /// spec's bounds (the run then stays where it stopped; `error` says why). The GIL is
    /// released while it integrates; Ctrl-C stops it at the end of a step and raises
    /// `KeyboardInterrupt` (the run stays where it stopped, and may go on). An exception a Python
    /// law raised reaches the caller as it was raised.
    fn advance(&mut self, py: Python<'_>, until: f64) -> PyResult<&'static str> {
        if let Some(why) = &self.ended {
            return Err(run_error(format!("the run cannot go on: {why}; reset() starts it again")));
        }
        if !until.is_finite() {
            return Err(PyValueError::new_err(format!("until must be a time in seconds, got {until}")));
        }
        self.stop.store(false, Ordering::SeqCst);
        let sim = &mut self.sim;
        let (result, pending) = run_interruptible(py, &self.stop, Report::Quiet, move |_| sim.advance(until));
        self.stop.store(false, Ordering::SeqCst);
        if let Some(e) = take_raised(&self.raised) {
            return Err(e);
        }
        if let Some(e) = pending {
            return Err(e);
        }
        match result {
            Ok(_) => Ok("ok"),
            Err(CohortRunError::Interrupted { .. }) => Ok("ok"),
            Err(e @ (CohortRunError::NonFinite { .. } | CohortRunError::OutOfBounds { .. })) => {
                self.ended = Some(e.to_string());
                Ok("diverged")
            }
            Err(e) => Err(run_error(e.to_string())),
        }
    }

    /// Why the run cannot go on (`None` while it can).
    #[getter]
    fn error(&self) -> Option<String> {
        self.ended.clone()
    }

    /// The run at its time. Without `agent`: each agent-bus signal by name (what the agents'
    /// sensors, observers and laws computed) and the true body state, `body.position`,
    /// `body.velocity`, `body.euler`, `body.angular_velocity` (each (n, 3)) and `body.rotation`
    /// ((n, 3, 3), body to inertial), one row per agent in `agents`' order; a row of NaN is an
    /// agent that has no such signal (as a null is in `run.agents`). With `agent`: that agent's
    /// own, 1-D (`body.rotation` 3 × 3).
    #[pyo3(signature = (agent=None))]
    fn observe<'py>(&self, py: Python<'py>, agent: Option<&str>) -> PyResult<Bound<'py, PyDict>> {
        let view = self.sim.view();
        let model = self.sim.model();
        let out = PyDict::new(py);
        let chosen: Vec<usize> = match agent {
            Some(name) => vec![self.agent_index(name)?],
            None => (0..model.agent_count()).collect(),
        };
        let n = chosen.len();
        let shape = |dim: usize| if agent.is_some() { vec![dim] } else { vec![n, dim] };
        // the body's fields, each gathered over the chosen agents (one pass over them)
        let mut fields: Vec<(&str, Vec<f64>)> = Vec::new();
        for &a in &chosen {
            for (k, (name, values)) in body_fields(&view, a).into_iter().enumerate() {
                match fields.get_mut(k) {
                    Some((_, data)) => data.extend(values),
                    None => fields.push((name, values)),
                }
            }
        }
        for (name, data) in fields {
            let mut dims = shape(if name == "body.rotation" { 9 } else { 3 });
            if name == "body.rotation" {
                dims.pop();
                dims.extend([3, 3]);
            }
            out.set_item(name, PyArray1::from_vec(py, data).reshape(dims)?)?;
        }
        for e in model.layouts().agent.entries() {
            if agent.is_some() && !model.agent_writes(chosen[0], &e.name) {
                continue;
            }
            let mut data = Vec::with_capacity(n * e.dim);
            for &a in &chosen {
                if model.agent_writes(a, &e.name) {
                    data.extend_from_slice(&view.agent_bus(a)[e.offset..e.offset + e.dim]);
                } else {
                    data.extend(std::iter::repeat_n(f64::NAN, e.dim));
                }
            }
            out.set_item(&e.name, PyArray1::from_vec(py, data).reshape(shape(e.dim))?)?;
        }
        Ok(out)
    }

    /// Each agent's formation error e_i at the run's time (m, (n, 3), the spec's formation
    /// measured from its neighbours or its reference); a row of NaN for an agent without one
    /// (no neighbour at t).
    fn formation_errors<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let view = self.sim.view();
        let n = self.sim.model().agent_count();
        let data: Vec<f64> = (0..n)
            .flat_map(|a| match view.formation_error(a, view.t()) {
                Some(e) => [e.x, e.y, e.z],
                None => [f64::NAN; 3],
            })
            .collect();
        rows(py, data, n, 3)
    }

    /// The edges at the run's time, one row per edge in `edges`' order: `active` (whether the
    /// graph at t has it) and each edge-bus signal (a range estimate, a bearing), (E, dim); an
    /// edge on which no part writes a signal (an edge from a reference without an observer, for
    /// `range_estimate`) holds 0 there.
    fn observe_edges<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let view = self.sim.view();
        let model = self.sim.model();
        let out = PyDict::new(py);
        let count = model.edge_count();
        let active: Vec<bool> = (0..count).map(|k| view.edge_active(k)).collect();
        out.set_item("active", PyArray1::from_vec(py, active))?;
        for e in model.layouts().edge.entries() {
            let mut data = Vec::with_capacity(count * e.dim);
            for k in 0..count {
                data.extend_from_slice(&view.edge_bus(k)[e.offset..e.offset + e.dim]);
            }
            out.set_item(&e.name, rows(py, data, count, e.dim)?)?;
        }
        Ok(out)
    }

    /// Sets `agent`'s external input `signal` (an `External` part's, say) to `value` from the
    /// run's time on; the engine holds it until it is set again.
    fn set_input(&mut self, agent: &str, signal: &str, value: Vec<f64>) -> PyResult<()> {
        self.sim.set_input(agent, signal, &value).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The state vector x at the run's time.
    fn state<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, self.sim.state())
    }

    /// A copy of the run's state (its time, x, inputs, buffers and clocks).
    fn snapshot(&self) -> Snapshot {
        Snapshot { state: self.sim.snapshot() }
    }

    /// Makes `snapshot` (of a run of this spec) the run's state.
    fn restore(&mut self, snapshot: &Snapshot) -> PyResult<()> {
        self.sim.restore(snapshot.state.clone()).map_err(|e| run_error(e.to_string()))?;
        self.ended = None;
        Ok(())
    }

    fn __repr__(&self) -> String {
        format!("cohort.Simulation(t={}, agents={})", self.sim.t(), self.sim.model().agent_count())
    }
}

//! A Python law run as a [`SampledLaw`]: every `period` seconds the run calls the decorated
//! function once, with every agent of the law at once,
//!
//! ```text
//! f(t, signals) -> {write: array (n, dim)}      (or the array itself for a law of one write)
//! ```
//!
//! `signals` holds each signal the law `reads` as an array of shape (n, dim), one row per agent
//! of the spec in its order (a row of NaN for an agent that does not write it), and
//! `adjacency`, the (n, n) weights a_ij of the graph active at t (row i receives from column
//! j). It returns one row per agent too; the rows of the agents whose `protocol` is
//! `PythonLaw` with this law (`f.agents`) are held until its next call (a zero-order hold), the
//! others are not read. The
//! function runs with the GIL, which the run takes for the call; an exception raised there stops
//! the run (its recorders finish) and reaches the caller as it was raised, its traceback kept.

use std::sync::{Arc, Mutex};

use cohort::run::RunView;
use cohort::simulate::{HeldInputs, SampledLaw, Simulation};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::run_error;
use crate::law_plugin::LAWS;

/// Where a law's Python exception waits for the caller of the run.
pub type Raised = Arc<Mutex<Option<PyErr>>>;

/// The first Python exception a law raised, taken.
pub fn take_raised(raised: &Raised) -> Option<PyErr> {
    raised.lock().unwrap_or_else(|p| p.into_inner()).take()
}

/// One Python law, with the agents it drives.
struct PythonSampledLaw {
    name: String,
    function: Py<PyAny>,
    period: f64,
    /// The agents it drives, in the spec's order (their rows are read from what it returns).
    agents: Vec<usize>,
    /// (name, offset on the agent bus, length) of each signal it reads.
    reads: Vec<(String, usize, usize)>,
    /// The names of the signals it writes.
    writes: Vec<String>,
    raised: Raised,
}

/// Why a call failed.
enum Failure {
    Raised(PyErr),
    Wrong(String),
}

impl From<PyErr> for Failure {
    fn from(e: PyErr) -> Self {
        Failure::Raised(e)
    }
}

impl PythonSampledLaw {
    fn call(&self, py: Python<'_>, t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), Failure> {
        let model = run.model();
        let n = model.agent_count();
        let signals = PyDict::new(py);
        for (name, offset, dim) in &self.reads {
            let mut rows = Vec::with_capacity(n * dim);
            for a in 0..n {
                if model.agent_writes(a, name) {
                    rows.extend_from_slice(&run.agent_bus(a)[*offset..offset + dim]);
                } else {
                    rows.extend(std::iter::repeat_n(f64::NAN, *dim));
                }
            }
            signals.set_item(name, PyArray1::from_vec(py, rows).reshape([n, *dim])?)?;
        }
        let mut adjacency = vec![0.0; n * n];
        let topology = run.active_topology();
        for i in 0..n {
            for e in topology.in_edges(i).iter().filter(|e| !e.reference) {
                adjacency[i * n + e.sender as usize] = e.weight;
            }
        }
        signals.set_item("adjacency", PyArray1::from_vec(py, adjacency).reshape([n, n])?)?;
        let out = self.function.bind(py).call1((t, signals))?;
        let numpy = py.import("numpy")?;
        for write in &self.writes {
            let value = match out.cast::<PyDict>() {
                Ok(d) => d.get_item(write)?.ok_or_else(|| {
                    let given: Vec<String> = d.keys().iter().map(|k| format!("`{k}`")).collect();
                    Failure::Wrong(format!(
                        "returned no `{write}` (it returned {}); return a dict with every signal of `writes`",
                        if given.is_empty() { "an empty dict".to_string() } else { given.join(", ") }
                    ))
                })?,
                Err(_) if self.writes.len() == 1 => out.clone(),
                Err(_) => {
                    return Err(Failure::Wrong(format!(
                        "returned a {}; a law of several writes returns a dict of them",
                        out.get_type().name()?
                    )));
                }
            };
            let array = numpy.call_method1("ascontiguousarray", (value, "float64"))?;
            let array: PyReadonlyArrayDyn<'_, f64> = array.extract().map_err(PyErr::from)?;
            let shape = array.shape().to_vec();
            let values = array.as_slice().map_err(|e| Failure::Wrong(e.to_string()))?;
            let input = |a: usize| model.external_inputs(a).find(|e| e.name == write.as_str());
            let dim = input(self.agents[0]).map_or(0, |e| e.initial.len());
            let fits = shape == [n, dim] || (dim == 1 && shape == [n]);
            if !fits {
                return Err(Failure::Wrong(format!(
                    "returned `{write}` of shape {shape:?}; it takes one row of {dim} per agent of the spec: shape ({n}, {dim})"
                )));
            }
            for &a in &self.agents {
                let Some(input) = input(a) else { continue };
                inputs
                    .set(a, &input, &values[a * dim..(a + 1) * dim])
                    .map_err(|m| Failure::Wrong(format!("for agent `{}`, {m}", model.agent_names()[a])))?;
            }
        }
        Ok(())
    }
}

impl SampledLaw for PythonSampledLaw {
    fn name(&self) -> &str {
        &self.name
    }

    fn period(&self) -> f64 {
        self.period
    }

    fn update(&mut self, t: f64, run: &RunView<'_>, inputs: &mut HeldInputs) -> Result<(), String> {
        Python::attach(|py| match self.call(py, t, run, inputs) {
            Ok(()) => Ok(()),
            Err(Failure::Wrong(message)) => Err(message),
            Err(Failure::Raised(e)) => {
                let message = format!("it raised {e}");
                let mut slot = self.raised.lock().unwrap_or_else(|p| p.into_inner());
                slot.get_or_insert(e);
                Err(message)
            }
        })
    }
}

/// Attaches to `sim` every Python law its spec's `PythonLaw` parts name (after checking that
/// each agent of a law writes what the law reads), and returns where their exceptions wait.
pub fn attach_laws(py: Python<'_>, sim: &mut Simulation) -> PyResult<Raised> {
    let raised = Raised::default();
    let model = sim.shared_model();
    let mut names: Vec<&str> = (0..model.agent_count())
        .flat_map(|a| model.external_inputs(a).filter_map(|e| e.driver).collect::<Vec<_>>())
        .collect();
    names.sort_unstable();
    names.dedup();
    let laws = LAWS.lock().unwrap_or_else(|p| p.into_inner());
    for name in names {
        let Some(decl) = laws.get(name) else {
            return Err(run_error(format!("the Python law `{name}` is no longer defined")));
        };
        let agents: Vec<usize> =
            (0..model.agent_count()).filter(|&a| model.external_inputs(a).any(|e| e.driver == Some(name))).collect();
        let mut reads = Vec::new();
        for read in &decl.reads {
            let entry = model.layouts().agent.find(read);
            let missing = agents.iter().find(|&&a| entry.is_none() || !model.agent_writes(a, read));
            if let Some(&a) = missing {
                let written: Vec<String> = model
                    .layouts()
                    .agent
                    .entries()
                    .iter()
                    .filter(|e| model.agent_writes(a, &e.name))
                    .map(|e| format!("`{}`", e.name))
                    .collect();
                return Err(run_error(format!(
                    "the Python law `{name}` reads `{read}`, which agent `{}` does not write; it writes {}",
                    model.agent_names()[a],
                    written.join(", ")
                )));
            }
            let entry = entry.expect("checked above");
            reads.push((read.clone(), entry.offset, entry.dim));
        }
        let names_of: Vec<&str> = agents.iter().map(|&a| model.agent_names()[a].as_str()).collect();
        let function = decl.function.clone_ref(py);
        function.bind(py).setattr("agents", PyList::new(py, &names_of)?).ok();
        sim.add_sampled_law(Box::new(PythonSampledLaw {
            name: name.to_string(),
            function,
            period: decl.period,
            agents,
            reads,
            writes: decl.writes.iter().map(|(w, _)| w.clone()).collect(),
            raised: raised.clone(),
        }))
        .map_err(|e| run_error(e.to_string()))?;
    }
    Ok(raised)
}

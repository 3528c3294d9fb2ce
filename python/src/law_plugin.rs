//! The Python laws a program has defined (`@cohort.protocol`), and the `PythonLaw` protocol
//! that puts one in an agent's `protocol` slot of a spec:
//!
//! ```text
//! protocol: {"PythonLaw": (law: "consensus")}
//! ```
//!
//! The part computes nothing in the engine: it declares the law's outputs (`writes`) as
//! external inputs driven by the law ([`BuildContext::write_driven`]), which the law sets every
//! `period` seconds from outside the engine and the engine holds in between
//! ([`crate::python_law`]). A spec that names a law no program has defined is refused where it
//! names it.

use std::collections::BTreeMap;
use std::sync::Mutex;

use pyo3::prelude::*;
use serde::{Deserialize, Serialize};

use cohort::prelude::*;

/// A law defined with `@cohort.protocol`.
pub struct LawDecl {
    /// The decorated function: `f(t, signals) -> dict[str, array] | array`.
    pub function: Py<PyAny>,
    /// The agent-bus signals it reads, for each of its agents.
    pub reads: Vec<String>,
    /// The signals it writes, with their length when it was given.
    pub writes: Vec<(String, Option<usize>)>,
    /// T, s.
    pub period: f64,
}

/// The laws defined so far, by name (a later definition of a name replaces the earlier one).
pub static LAWS: Mutex<BTreeMap<String, LawDecl>> = Mutex::new(BTreeMap::new());

/// An agent's formation law, written in Python.
#[derive(Clone, Debug, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct PythonLawSpec {
    /// The name the law was defined with (`@cohort.protocol(name=...)`).
    pub law: String,
}

/// The built part: the law runs outside the engine.
pub struct PythonLaw;

#[cohort::plugin("PythonLaw", contract = PYTHON_LAW_SIGNALS)]
impl ProtocolSpec for PythonLawSpec {
    fn build(&self, ctx: &mut BuildContext<'_>) -> Result<Box<dyn Protocol>, BuildError> {
        let laws = LAWS.lock().unwrap_or_else(|p| p.into_inner());
        let Some(decl) = laws.get(&self.law) else {
            let known = if laws.is_empty() {
                "none is defined".to_string()
            } else {
                format!("those defined are {}", laws.keys().map(|k| format!("`{k}`")).collect::<Vec<_>>().join(", "))
            };
            return Err(BuildError::field(
                "law",
                format!(
                    "no Python law is named `{}` ({known}): define it with `@cohort.protocol(name=\"{}\", ...)` before the spec is run",
                    self.law, self.law
                ),
            ));
        };
        for (name, dim) in &decl.writes {
            let Some(dim) = dim.or_else(|| ctx.declared_dim(Bus::Agent, name)) else {
                return Err(BuildError::field(
                    "law",
                    format!(
                        "`{}` writes `{name}`, which no part of the agent reads and whose length the law does not give: write `writes={{\"{name}\": n}}`",
                        self.law
                    ),
                ));
            };
            ctx.write_driven(name, &vec![0.0; dim], &self.law)?;
        }
        Ok(Box::new(PythonLaw))
    }
}

/// What a `PythonLaw` writes: the signals its law's `writes` name.
const PYTHON_LAW_SIGNALS: &[SignalUse] = &[SignalUse::wrapped(
    Bus::Agent,
    Access::Write,
    "the signals the law's `writes` name (0 at t = 0), set by the law every `period` seconds and held in between",
)];

impl Protocol for PythonLaw {
    fn state_dim(&self) -> usize {
        0
    }

    fn init(&self, _t: f64, _agent_bus: &AgentBus, _z: &mut [f64]) {}

    fn evaluate(&self, _io: &mut ProtocolIo<'_>, _z: &[f64], _dz: &mut [f64]) {}
}

/// Defines (or redefines) the Python law `name`: what `@cohort.protocol` calls. `writes` is a
/// list of names (each takes the length of the part that reads it) or a dict of names and
/// lengths.
#[pyfunction]
pub fn define_law(
    name: String,
    function: &Bound<'_, PyAny>,
    reads: Vec<String>,
    writes: &Bound<'_, PyAny>,
    period: f64,
) -> PyResult<()> {
    use pyo3::exceptions::{PyTypeError, PyValueError};
    use pyo3::types::{PyDict, PyString};
    if name.trim().is_empty() {
        return Err(PyValueError::new_err(
            "a law needs a name, which specs give as `{\"PythonLaw\": (law: \"name\")}`",
        ));
    }
    if !function.is_callable() {
        return Err(PyTypeError::new_err("@cohort.protocol decorates a function f(t, signals)"));
    }
    if !(period.is_finite() && period > 0.0) {
        return Err(PyValueError::new_err(format!(
            "law `{name}`: period must be a positive number of seconds, got {period}"
        )));
    }
    if reads.iter().any(|r| r == "adjacency") {
        return Err(PyValueError::new_err(format!(
            "law `{name}`: `adjacency` is always given (the weights a_ij of the graph at t); leave it out of `reads`"
        )));
    }
    let writes: Vec<(String, Option<usize>)> = if let Ok(d) = writes.cast::<PyDict>() {
        d.iter().map(|(k, v)| Ok((k.extract::<String>()?, Some(v.extract::<usize>()?)))).collect::<PyResult<_>>()?
    } else if writes.is_instance_of::<PyString>() {
        return Err(PyTypeError::new_err(format!(
            "law `{name}`: writes is a list of names, or a dict of names and lengths"
        )));
    } else {
        writes.try_iter()?.map(|w| Ok((w?.extract::<String>()?, None))).collect::<PyResult<_>>()?
    };
    if writes.is_empty() || writes.iter().any(|(w, dim)| w.trim().is_empty() || *dim == Some(0)) {
        return Err(PyValueError::new_err(format!(
            "law `{name}`: writes names the signals the law sets (at least one, each of at least one number)"
        )));
    }
    let decl = LawDecl { function: function.clone().unbind(), reads, writes, period };
    LAWS.lock().unwrap_or_else(|p| p.into_inner()).insert(name, decl);
    Ok(())
}

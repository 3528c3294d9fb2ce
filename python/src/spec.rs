//! `cohort.load` and `Spec`: a spec's text (and its included files' texts), edited by the paths
//! of sweep files (`Spec.set`), checked as `cohort check` checks it, and read by the ordinary
//! loader when it runs.

use std::path::{Path, PathBuf};

use cohort::budget::{Limits, RunEstimate};
use cohort::error::Location;
use cohort::model::Model;
use cohort::spec::{LoadedSpec, Locator};
use cohort::sweep::path::{PathError as CohortPathError, SpecPath, span_of};
use cohort::sweep::texts::SpecTexts;
use cohort::sweep::value::Value;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{PathError, SpecError, located, run_error, spec_error};
use crate::value::to_value;

/// A spec: its text and the texts of the files it includes.
#[pyclass(module = "cohort", from_py_object)]
#[derive(Clone)]
pub struct Spec {
    pub texts: SpecTexts,
}

/// Reads a spec from a file, or from `text` (whose includes are then read relative to the
/// working folder, and whose errors name the file `NAME.ron` there, `name` defaulting to
/// `spec`). `name` sets the spec's `name` (the run's name in its summary). The spec is parsed
/// at once: a wrong one raises `SpecError` with its file, line and column.
#[pyfunction]
#[pyo3(signature = (path=None, *, text=None, name=None))]
pub fn load(py: Python<'_>, path: Option<PathBuf>, text: Option<String>, name: Option<String>) -> PyResult<Spec> {
    let mut texts = match (path, text) {
        (Some(path), None) => SpecTexts::read(&path).map_err(|e| spec_error(py, &e))?,
        (None, Some(text)) => {
            let dir = std::env::current_dir().unwrap_or_default();
            let file = dir.join(format!("{}.ron", name.as_deref().unwrap_or("spec")));
            SpecTexts::from_text(text, &file)
        }
        _ => return Err(PyTypeError::new_err("load takes a path or text=..., not both")),
    };
    if let Some(name) = name {
        let spec = Spec { texts: texts.clone() };
        spec.write(py, "name", &Value::Str(name))?;
        texts = spec.texts;
    }
    let spec = Spec { texts };
    spec.loaded(py)?;
    Ok(spec)
}

impl Spec {
    /// The spec as the loader reads it.
    pub fn loaded(&self, py: Python<'_>) -> PyResult<LoadedSpec> {
        self.texts.load().map_err(|e| spec_error(py, &e))
    }

    /// The spec file (as named, or standing for a text).
    pub fn file(&self) -> &Path {
        &self.texts.file
    }

    /// Writes a value at a path, as a sweep's `set:` does (`[*]` and `.*` write every match).
    fn write(&self, py: Python<'_>, path: &str, value: &Value) -> PyResult<Spec> {
        let mut texts = self.texts.clone();
        let error = |e: CohortPathError| self.path_error(py, e);
        let parsed = SpecPath::parse(path).map_err(error)?;
        for q in texts.expand(&parsed).map_err(error)? {
            texts.check_known(&q).map_err(error)?;
            texts.set(&q, value).map_err(error)?;
        }
        Ok(Spec { texts })
    }

    /// A path error located where the path stops matching the spec: at the deepest value it
    /// names that the spec (or an included file) writes.
    fn path_error(&self, py: Python<'_>, e: CohortPathError) -> PyErr {
        let path = SpecPath::parse(&e.path).ok();
        let place = path.and_then(|p| self.deepest_written(&p));
        let (file, location) = match &place {
            Some((file, location)) => (Some(file.as_path()), Some(location)),
            None => (Some(self.file()), None),
        };
        let message = match location {
            Some(l) => format!("{}:{}:{}: {e}", self.shown(file), l.line, l.column),
            None => format!("{}: {e}", self.shown(file)),
        };
        let err = located::<PathError>(py, message, file, location);
        let _ = err.value(py).setattr("path", e.path.clone());
        err
    }

    fn shown(&self, file: Option<&Path>) -> String {
        file.unwrap_or(self.file()).display().to_string()
    }

    fn deepest_written(&self, path: &SpecPath) -> Option<(PathBuf, Location)> {
        let texts = std::iter::once((&self.texts.file, &self.texts.text))
            .chain(self.texts.included.iter().map(|(_, p, t)| (p, t)));
        for (file, text) in texts {
            for n in (1..=path.segments.len()).rev() {
                let prefix = SpecPath { segments: path.segments[..n].to_vec() };
                if let Some(span) = span_of(&prefix, text) {
                    return Some((file.clone(), Locator::new(text).location(span.start)));
                }
            }
        }
        None
    }
}

#[pymethods]
impl Spec {
    /// The spec's text (RON), with every value written by `set`.
    #[getter]
    fn text(&self) -> String {
        self.texts.text.clone()
    }

    /// The spec file (or, for a spec given as text, the file its errors name).
    #[getter(file)]
    fn py_file(&self) -> PathBuf {
        self.texts.file.clone()
    }

    /// The spec's name: its `name`, else its file's stem.
    #[getter]
    fn name(&self, py: Python<'_>) -> PyResult<String> {
        Ok(self.loaded(py)?.name())
    }

    /// Writes `value` at `path` (the paths of sweep files:
    /// `templates.quadrotor.observer.RangeObserver.gamma`, `agents[uav2].initial.position`,
    /// `time.duration`); `raw=True` writes a str as RON text (`"Tanh(500.0)"`). A path that
    /// names no value the spec writes, nor a field its types know, raises `PathError` (a
    /// `SpecError`) located where the path stops matching, with the valid names.
    #[pyo3(signature = (path, value, *, raw=false))]
    fn set(&mut self, py: Python<'_>, path: &str, value: &Bound<'_, PyAny>, raw: bool) -> PyResult<()> {
        let value = to_value(value, raw)?;
        *self = self.write(py, path, &value)?;
        Ok(())
    }

    /// What `cohort check` validates: the spec parses and assembles, and its run is within the
    /// limits. Returns what it found (agents, edges, state size, steps, the estimate, and the
    /// preflight's warnings); raises `SpecError` otherwise.
    #[pyo3(signature = (*, no_limits=false))]
    fn check<'py>(&self, py: Python<'py>, no_limits: bool) -> PyResult<Bound<'py, PyDict>> {
        let loaded = self.loaded(py)?;
        let model = Model::assemble(&loaded).map_err(|e| spec_error(py, &e))?;
        let estimate = RunEstimate::new(&loaded.spec, &model, false);
        let limits = if no_limits { Limits::none() } else { Limits::default() };
        limits.check(&estimate, &loaded).map_err(|e| spec_error(py, &e))?;
        let t = &loaded.spec.time;
        let warnings = cohort::preflight::run_demand_warnings(&model, t.duration, t.sample_period);
        let out = PyDict::new(py);
        out.set_item("name", loaded.name())?;
        out.set_item("file", loaded.file.display().to_string())?;
        out.set_item("agents", PyList::new(py, model.agent_names())?)?;
        out.set_item("references", PyList::new(py, model.reference_names())?)?;
        out.set_item("edges", model.edges().len())?;
        out.set_item("observed_edges", model.edges().iter().filter(|e| e.has_observer).count())?;
        out.set_item("state_dim", model.state_dim())?;
        out.set_item("duration", t.duration)?;
        out.set_item("step", t.step)?;
        out.set_item("sample_period", t.sample_period)?;
        out.set_item("steps", estimate.steps)?;
        out.set_item("samples", estimate.samples)?;
        out.set_item("estimate", estimate.describe())?;
        let list = PyList::empty(py);
        for w in &warnings {
            let d = PyDict::new(py);
            d.set_item("agent", &model.agent_names()[w.agent])?;
            d.set_item("first", w.first)?;
            d.set_item("duration", w.duration.min(t.duration))?;
            d.set_item("what", w.issue.what.to_string())?;
            d.set_item("remedy", w.issue.remedy.to_string())?;
            list.append(d)?;
        }
        out.set_item("warnings", list)?;
        Ok(out)
    }

    /// The exact derivatives of a smooth metric of the run with respect to spec numbers, from
    /// runs over dual numbers (one per four paths; `cohort sensitivity`). `wrt` are paths as
    /// `set` takes them: gains such as `templates.quadrotor.protocol.SlotineLiFormation.k_1`,
    /// initial conditions such as `agents[uav1].initial.position[0]`. `of` is
    /// `formation_integrated_error` (∫ Σ_i |e_i|² dt) or `formation_final_error` (max_i |e_i(T)|).
    /// Returns `{"metric", "value", "derivatives": {path: ∂m/∂p}}`, and with `check=True` also
    /// `"finite_differences"`: central differences with the relative step `step`. A path that
    /// cannot be differentiated, or a step-like metric, raises `SpecError` saying why; a run that
    /// stops raises `RunError`.
    #[pyo3(signature = (wrt, of="formation_integrated_error", *, check=false, step=1e-4))]
    fn sensitivity<'py>(
        &self,
        py: Python<'py>,
        wrt: Vec<String>,
        of: &str,
        check: bool,
        step: f64,
    ) -> PyResult<Bound<'py, PyDict>> {
        use cohort::sensitivity::{SensitivityError, SensitivityMetric, finite_differences, sensitivity};
        let metric = SensitivityMetric::parse(of).map_err(|e| located::<SpecError>(py, e.to_string(), None, None))?;
        if !(step > 0.0 && step < 1.0) {
            return Err(pyo3::exceptions::PyValueError::new_err(format!("step must be in (0, 1), got {step}")));
        }
        let mut paths = Vec::new();
        for p in &wrt {
            paths.push(SpecPath::parse(p).map_err(|e| self.path_error(py, e))?);
        }
        let error = |py: Python<'_>, e: SensitivityError| match e {
            SensitivityError::Spec(s) => spec_error(py, &s),
            SensitivityError::Path(p) => self.path_error(py, p),
            SensitivityError::Run(r) => run_error(r.to_string()),
            other => located::<SpecError>(py, other.to_string(), Some(&self.texts.file), None),
        };
        let texts = self.texts.clone();
        let exact = py.detach(|| sensitivity(&texts, &paths, metric)).map_err(|e| error(py, e))?;
        let out = PyDict::new(py);
        out.set_item("metric", metric.name())?;
        out.set_item("value", exact.value)?;
        let derivatives = PyDict::new(py);
        for d in &exact.derivatives {
            derivatives.set_item(&d.path, d.derivative)?;
        }
        out.set_item("derivatives", derivatives)?;
        if check {
            let fd = py.detach(|| finite_differences(&texts, &paths, metric, step)).map_err(|e| error(py, e))?;
            let differences = PyDict::new(py);
            for d in &fd {
                differences.set_item(&d.path, d.derivative)?;
            }
            out.set_item("finite_differences", differences)?;
        }
        Ok(out)
    }

    /// A copy to edit on its own.
    fn copy(&self) -> Spec {
        self.clone()
    }

    fn __copy__(&self) -> Spec {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Spec {
        self.clone()
    }

    fn __repr__(&self) -> String {
        format!("cohort.Spec({:?})", self.texts.file.display().to_string())
    }
}

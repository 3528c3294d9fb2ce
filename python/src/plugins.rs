//! `cohort.list_plugins()`: what `cohort list-plugins` knows of every plugin a spec can name
//! (its kind, fields and signal contract), as dicts.

use cohort::registry::plugins;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

/// Every registered plugin, by kind then name: `name`, `kind` (`Plant`, `Observer`, ...),
/// `field` (where a spec names it), `summary`, `crate`, `fields` (each with `name`, `type`,
/// `default`, the default as JSON or None when required, and `description`) and `contract`
/// (None when the plugin declares none; else each signal with `bus`, `access`, `verb`, `name`,
/// `type`, `dim`, `unit` and `notes`).
#[pyfunction]
pub fn list_plugins(py: Python<'_>) -> PyResult<Bound<'_, PyList>> {
    let out = PyList::empty(py);
    for p in plugins() {
        let d = PyDict::new(py);
        d.set_item("name", p.name)?;
        d.set_item("kind", format!("{:?}", p.kind))?;
        d.set_item("field", p.kind.spec_field())?;
        d.set_item("summary", &p.summary)?;
        d.set_item("crate", p.krate)?;
        let fields = PyList::empty(py);
        for f in &p.params {
            let x = PyDict::new(py);
            x.set_item("name", &f.name)?;
            x.set_item("type", &f.ty)?;
            x.set_item("default", f.default.as_deref())?;
            x.set_item("description", &f.description)?;
            fields.append(x)?;
        }
        d.set_item("fields", fields)?;
        match p.contract {
            None => d.set_item("contract", py.None())?,
            Some(contract) => {
                let signals = PyList::empty(py);
                for s in contract {
                    let x = PyDict::new(py);
                    x.set_item("bus", s.bus.to_string())?;
                    x.set_item("access", format!("{:?}", s.access))?;
                    x.set_item("verb", s.verb())?;
                    x.set_item("name", s.name)?;
                    x.set_item("type", s.ty)?;
                    x.set_item("dim", s.dim.to_string())?;
                    x.set_item("unit", s.unit)?;
                    x.set_item("notes", s.notes(p.kind))?;
                    signals.append(x)?;
                }
                d.set_item("contract", signals)?;
            }
        }
        out.append(d)?;
    }
    Ok(out)
}

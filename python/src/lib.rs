//! `cohort._cohort`: the Python extension. The `cohort` package (`python/cohort/`) re-exports
//! it; each idea is a file: the exceptions (`errors.rs`), a spec (`spec.rs`), a run
//! (`run.rs`), its tables as Arrow (`table.rs`), a sweep (`sweep.rs`), the plugins
//! (`plugins.rs`), how a long call stays interruptible (`interrupt.rs`), a run stepped from
//! Python (`simulation.rs`), and laws written in Python: their spec part (`law_plugin.rs`) and
//! how the run calls them (`python_law.rs`).

use pyo3::prelude::*;

// Link the paper's plugins so that their registrations are present.
use cohort_plugins as _;

mod errors;
mod interrupt;
mod law_plugin;
mod plugins;
mod python_law;
mod run;
mod shards;
mod simulation;
mod spec;
mod sweep;
mod table;
mod value;

#[pymodule]
fn _cohort(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("SpecError", py.get_type::<errors::SpecError>())?;
    m.add("PathError", py.get_type::<errors::PathError>())?;
    m.add("RunError", py.get_type::<errors::RunError>())?;
    m.add_class::<spec::Spec>()?;
    m.add_class::<run::Run>()?;
    m.add_class::<table::Table>()?;
    m.add_class::<simulation::Simulation>()?;
    m.add_class::<simulation::Snapshot>()?;
    m.add_function(wrap_pyfunction!(law_plugin::define_law, m)?)?;
    m.add_function(wrap_pyfunction!(spec::load, m)?)?;
    m.add_function(wrap_pyfunction!(run::run, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep, m)?)?;
    m.add_function(wrap_pyfunction!(shards::merge_shards, m)?)?;
    m.add_function(wrap_pyfunction!(plugins::list_plugins, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

//! betr's Python module (`betr._betr`, wrapped by the `betr` package): trees and their
//! formats, node libraries, the study's tasks simulated at native speed (batches on all
//! cores with the GIL released), sessions, and Python optimisers inside them. The Python
//! layer (`python/betr/`) adds numpy arrays and typed frames and events; docs/python.md
//! describes the package.

use pyo3::prelude::*;

mod errors;
mod optimiser;
mod session;
mod task;
mod tree;

/// The native module: every class and exception of the package.
#[pymodule]
fn _betr(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add_class::<tree::Tree>()?;
    m.add_class::<tree::Library>()?;
    m.add_class::<task::Task>()?;
    m.add_class::<task::Score>()?;
    m.add_class::<session::Session>()?;
    m.add_class::<optimiser::Role>()?;
    m.add("BetrError", py.get_type::<errors::BetrError>())?;
    m.add("TreeError", py.get_type::<errors::TreeError>())?;
    m.add("TaskError", py.get_type::<errors::TaskError>())?;
    m.add("SimulationError", py.get_type::<errors::SimulationError>())?;
    Ok(())
}

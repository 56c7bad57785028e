//! betr's errors as Python exceptions: the Rust error's message unchanged (it names the bad
//! value and where it came from), with its position as attributes where it has one.

use bt_core::prelude::CoreError;
use pyo3::prelude::*;

pyo3::create_exception!(
    _betr,
    BetrError,
    pyo3::exceptions::PyException,
    "Every error betr raises."
);
pyo3::create_exception!(
    _betr,
    TreeError,
    BetrError,
    "A tree or node library that cannot be read or breaks a rule; `line`, `column` (1-based) and `node` say where, when known."
);
pyo3::create_exception!(
    _betr,
    TaskError,
    BetrError,
    "A task name or scene file that cannot be loaded."
);
pyo3::create_exception!(
    _betr,
    SimulationError,
    BetrError,
    "An episode that could not be run (a broken world, not a failing tree)."
);

/// `e` as a [`TreeError`] with `line`, `column`, `origin` and `node` set (None where the
/// error has no such part).
pub(crate) fn tree_error(py: Python<'_>, e: &CoreError) -> PyErr {
    let err = TreeError::new_err(e.to_string());
    let (mut line, mut column, mut origin, mut node) = (None, None, None, None);
    match e {
        CoreError::Syntax {
            origin: o,
            line: l,
            column: c,
            ..
        } => {
            (line, column, origin) = (Some(*l), Some(*c), Some(o.to_string()));
        }
        CoreError::Parse { origin: o, .. } | CoreError::Library { origin: o, .. } => {
            origin = Some(o.to_string());
        }
        CoreError::Invalid { path, .. } => node = Some(path.clone()),
        _ => {}
    }
    let value = err.value(py);
    // Setting an attribute on a fresh exception instance cannot fail in practice; if it
    // did, the message still says everything.
    let _ = value.setattr("line", line);
    let _ = value.setattr("column", column);
    let _ = value.setattr("origin", origin);
    let _ = value.setattr("node", node);
    err
}

//! `betr.Tree` and `betr.Library`: a behaviour tree with the node library it was read
//! against, in every format bt-core reads and writes.

use crate::errors::tree_error;
use bt_core::format::{Format, export, import};
use bt_core::prelude::*;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use std::sync::Arc;

/// A node library: the behaviours a tree may use, with their parameters and bounds.
#[pyclass(module = "betr._betr", frozen)]
#[derive(Clone)]
pub struct Library {
    pub(crate) inner: Arc<NodeLibrary>,
}

#[pymethods]
impl Library {
    /// The study's library (the robot of the four benchmark tasks).
    #[staticmethod]
    fn study() -> Library {
        Library {
            inner: Arc::new(NodeLibrary::study()),
        }
    }

    /// A library file (JSON or TOML), checked.
    #[staticmethod]
    fn load(py: Python<'_>, path: &str) -> PyResult<Library> {
        NodeLibrary::from_path(std::path::Path::new(path))
            .map(|l| Library { inner: Arc::new(l) })
            .map_err(|e| tree_error(py, &e))
    }

    /// Every behaviour's name, in the library's order.
    #[getter]
    fn behaviors(&self) -> Vec<String> {
        self.inner
            .behaviors()
            .iter()
            .map(|b| b.name.clone())
            .collect()
    }

    /// The library as JSON (what `Library.load` reads).
    fn to_json(&self) -> String {
        self.inner.to_json()
    }

    fn __contains__(&self, name: &str) -> bool {
        self.inner.get(name).is_some()
    }

    fn __len__(&self) -> usize {
        self.inner.behaviors().len()
    }

    fn __repr__(&self) -> String {
        format!("Library({} behaviours)", self.inner.behaviors().len())
    }
}

/// The format named by `name` (`"string"` or `"bt"`, `"xml"`, `"json"`).
pub(crate) fn format_named(name: &str) -> PyResult<Format> {
    match name.to_ascii_lowercase().as_str() {
        "string" | "bt" | "string_form" => Ok(Format::StringForm),
        "xml" => Ok(Format::Xml),
        "json" => Ok(Format::Json),
        other => Err(PyValueError::new_err(format!(
            "format {other:?}: not one of \"string\", \"xml\", \"json\""
        ))),
    }
}

/// A behaviour tree, validated against its node library. Compare trees with `==`; `str()`
/// gives the string form.
#[pyclass(module = "betr._betr", frozen)]
#[derive(Clone)]
pub struct Tree {
    pub(crate) tree: BehaviorTree,
    pub(crate) library: Arc<NodeLibrary>,
    warnings: Vec<String>,
}

impl Tree {
    pub(crate) fn new(tree: BehaviorTree, library: Arc<NodeLibrary>) -> Tree {
        Tree {
            tree,
            library,
            warnings: Vec::new(),
        }
    }

    /// Reads `text`, which came from `origin`.
    pub(crate) fn read(
        py: Python<'_>,
        text: &str,
        format: Format,
        library: Arc<NodeLibrary>,
        origin: &Origin,
    ) -> PyResult<Tree> {
        let read = import(text, &library, format, origin).map_err(|e| tree_error(py, &e))?;
        Ok(Tree {
            tree: read.tree,
            library,
            warnings: read.warnings,
        })
    }
}

#[pymethods]
impl Tree {
    /// Reads a tree from `text` in `format` ("string", "xml" or "json") against `library`
    /// (the study's by default). Raises `TreeError` naming the line and column of what is
    /// wrong.
    #[staticmethod]
    #[pyo3(signature = (text, format = "string", library = None))]
    fn parse(
        py: Python<'_>,
        text: &str,
        format: &str,
        library: Option<&Library>,
    ) -> PyResult<Tree> {
        let format = format_named(format)?;
        let library = library.map_or_else(|| Arc::new(NodeLibrary::study()), |l| l.inner.clone());
        let what = match format {
            Format::Xml => "tree XML",
            Format::Json => "tree JSON",
            _ => "string form",
        };
        Tree::read(py, text, format, library, &Origin::Text(what.into()))
    }

    /// Reads a tree file (.bt, .xml or .json, by its extension) against `library`.
    #[staticmethod]
    #[pyo3(signature = (path, library = None))]
    fn load(py: Python<'_>, path: &str, library: Option<&Library>) -> PyResult<Tree> {
        let p = std::path::Path::new(path);
        let format = Format::from_path(p).map_err(|e| tree_error(py, &e))?;
        let text = std::fs::read_to_string(p)
            .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("{path}: {e}")))?;
        let library = library.map_or_else(|| Arc::new(NodeLibrary::study()), |l| l.inner.clone());
        Tree::read(py, &text, format, library, &Origin::File(path.into()))
    }

    /// BehaviorTree.CPP v4 XML.
    fn to_xml(&self) -> String {
        export(&self.tree, &self.library, Format::Xml)
    }

    /// The study's string form.
    fn to_string_form(&self) -> String {
        export(&self.tree, &self.library, Format::StringForm)
    }

    /// JSON (keeps ids, locks and names).
    fn to_json(&self) -> String {
        export(&self.tree, &self.library, Format::Json)
    }

    /// A standalone SVG picture of the tree.
    fn to_svg(&self) -> String {
        export(&self.tree, &self.library, Format::Svg)
    }

    /// The number of nodes.
    #[getter]
    fn size(&self) -> usize {
        self.tree.size()
    }

    /// The depth (a lone leaf has depth 0).
    #[getter]
    fn depth(&self) -> usize {
        self.tree.depth()
    }

    /// The node library the tree was read against.
    #[getter]
    fn library(&self) -> Library {
        Library {
            inner: self.library.clone(),
        }
    }

    /// What the reader read but did not keep (BT.CPP attributes betr has no use for), each
    /// naming its place.
    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<Tree>()
            .is_ok_and(|o| o.get().tree == self.tree)
    }

    fn __str__(&self) -> String {
        self.to_string_form()
    }

    fn __repr__(&self) -> String {
        let text = self.to_string_form();
        let short: String = text.chars().take(60).collect();
        let more = if short.len() < text.len() { " ..." } else { "" };
        format!("Tree({} nodes: {short}{more})", self.tree.size())
    }
}

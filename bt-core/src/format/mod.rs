//! Interchange formats (docs/interop.md): JSON, BehaviorTree.CPP v4 XML, the study's string form,
//! and Graphviz DOT / SVG pictures. Every export is deterministic.

pub mod dot;
pub mod json;
mod port_list;
pub mod string;
pub mod svg;
pub mod xml;

use crate::error::{CoreError, Origin};
use crate::library::NodeLibrary;
use crate::tree::BehaviorTree;

/// A tree format, chosen by file extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Format {
    /// `.json`: the serde form (keeps ids, locks and names).
    Json,
    /// `.xml`: BehaviorTree.CPP v4.
    Xml,
    /// `.bt`: the study's string form.
    StringForm,
    /// `.dot`: Graphviz (export only).
    Dot,
    /// `.svg`: standalone picture (export only).
    Svg,
}

impl Format {
    /// The format for a path's extension.
    pub fn from_path(path: &std::path::Path) -> Result<Self, CoreError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        Ok(match ext.to_ascii_lowercase().as_str() {
            "json" => Format::Json,
            "xml" => Format::Xml,
            "bt" => Format::StringForm,
            "dot" => Format::Dot,
            "svg" => Format::Svg,
            _ => {
                return Err(CoreError::Parse {
                    origin: Origin::File(path.display().to_string()),
                    message: format!(
                        "unknown extension {ext:?}: use .json, .xml, .bt, .dot or .svg"
                    ),
                });
            }
        })
    }

    /// Whether trees can be read from this format.
    pub fn can_import(self) -> bool {
        matches!(self, Format::Json | Format::Xml | Format::StringForm)
    }
}

/// Writes `tree` in `format`.
pub fn export(tree: &BehaviorTree, library: &NodeLibrary, format: Format) -> String {
    match format {
        Format::Json => json::to_string(tree),
        Format::Xml => xml::to_string(tree, library, &xml::XmlOptions::default()),
        Format::StringForm => string::to_string(tree, library),
        Format::Dot => dot::to_string(tree, library, None),
        Format::Svg => svg::to_string(tree, library, None),
    }
}

/// A tree read by [`import`], with what the format could not keep.
#[derive(Debug, Clone, PartialEq)]
pub struct Imported {
    /// The tree, validated against the library.
    pub tree: BehaviorTree,
    /// What was read but not kept, each naming its place (BT.CPP's reserved attributes in
    /// XML, with their line); empty for JSON and the string form.
    pub warnings: Vec<String>,
}

/// Reads a tree in `format` and validates it against `library`; nothing is dropped
/// silently: what the tree model cannot hold is in [`Imported::warnings`].
pub fn import(
    text: &str,
    library: &NodeLibrary,
    format: Format,
    origin: &Origin,
) -> Result<Imported, CoreError> {
    let (tree, warnings) = match format {
        Format::Json => (json::from_str(text, origin)?, Vec::new()),
        Format::Xml => {
            let x = xml::from_str(text, library, origin)?;
            (x.tree, x.warnings)
        }
        Format::StringForm => (string::from_str(text, library, origin)?, Vec::new()),
        Format::Dot | Format::Svg => {
            return Err(CoreError::Parse {
                origin: origin.clone(),
                message: "pictures cannot be imported".into(),
            });
        }
    };
    crate::validate::validate(&tree, library)?;
    Ok(Imported { tree, warnings })
}

/// Like [`import`], but a BT.CPP file's own nodes that `library` lacks are inferred first
/// ([`NodeLibrary::infer`]) instead of refused: the tree comes with `library` extended by
/// them and with the inferred library alone (to save and edit); each inferred node is
/// named in the warnings. Other formats have nothing to infer from and read as [`import`].
///
/// ```
/// # use bt_core::prelude::*;
/// use bt_core::format::{Format, import_inferring};
/// let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
///   <RecoveryNode number_of_retries="2"><FollowPath path="{path}"/><Spin/></RecoveryNode>
/// </BehaviorTree></root>"#;
/// let (read, lib) = import_inferring(xml, &NodeLibrary::study(), Format::Xml, &Origin::Code)?;
/// assert_eq!(read.tree.size(), 3);
/// assert!(read.warnings[0].contains("<RecoveryNode> is not in the node library"));
/// assert_eq!(lib.inferred.custom().len(), 1);
/// assert!(lib.extended.get("FollowPath").unwrap().foreign);
/// # Ok::<(), CoreError>(())
/// ```
pub fn import_inferring(
    text: &str,
    library: &NodeLibrary,
    format: Format,
    origin: &Origin,
) -> Result<(Imported, Libraries), CoreError> {
    if format != Format::Xml {
        let read = import(text, library, format, origin)?;
        let none = NodeLibrary::new(Vec::new())?;
        return Ok((
            read,
            Libraries {
                extended: library.clone(),
                inferred: none,
            },
        ));
    }
    let found = library.infer(text, origin)?;
    let extended = library.extended(&found.library)?;
    let mut read = import(text, &extended, format, origin)?;
    let mut warnings = found.warnings;
    warnings.append(&mut read.warnings);
    read.warnings = warnings;
    Ok((
        read,
        Libraries {
            extended,
            inferred: found.library,
        },
    ))
}

/// The libraries of [`import_inferring`].
#[derive(Debug, Clone, PartialEq)]
pub struct Libraries {
    /// The given library with the inferred nodes: what the tree validates against.
    pub extended: NodeLibrary,
    /// The inferred nodes alone.
    pub inferred: NodeLibrary,
}

//! Helpers shared by the examples: reading and writing trees by file extension, and the
//! delivery cart of the `custom_robot` example.

pub mod delivery;

use anyhow::Context;
use bt_core::prelude::*;
use std::path::Path;

/// Reads a tree from `path`, the format chosen by its extension.
pub fn read_tree(path: &Path, library: &NodeLibrary) -> anyhow::Result<BehaviorTree> {
    let format = Format::from_path(path)?;
    anyhow::ensure!(
        format.can_import(),
        "{}: pictures cannot be read back",
        path.display()
    );
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok(import(
        &text,
        library,
        format,
        &Origin::File(path.display().to_string()),
    )?)
}

/// Writes `tree` to `path`, the format chosen by its extension.
pub fn write_tree(path: &Path, tree: &BehaviorTree, library: &NodeLibrary) -> anyhow::Result<()> {
    let format = Format::from_path(path)?;
    std::fs::write(path, export(tree, library, format))
        .with_context(|| format!("cannot write {}", path.display()))
}

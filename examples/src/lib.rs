//! Helpers shared by the examples: reading and writing trees by file extension, the
//! delivery cart of the `custom_robot` example, the (1+1) evolution strategy of the
//! `custom_optimiser` example and the web editor's server (`editor`).

/// Every example allocates through mimalloc: a GP run allocates and frees trees, traces and
/// rapier's contact buffers by the million, and glibc's allocator spent a quarter of `solve`'s
/// time (perf); with mimalloc `solve` makes the same 12,000 evaluations 1.2 times faster
/// (docs/resume.md "Figures").
#[global_allocator]
static ALLOCATOR: mimalloc::MiMalloc = mimalloc::MiMalloc;

pub mod cli;
pub mod delivery;
pub mod dry_run;
pub mod editor;
pub mod editor_guard;
pub mod grid;
pub mod gripper;
pub mod one_plus_one;

use anyhow::Context;
use bt_core::prelude::*;
use std::path::Path;

/// The format of `path` (one trees are read from) and its text.
fn read_text(path: &Path) -> anyhow::Result<(Format, String)> {
    let format = Format::from_path(path)?;
    anyhow::ensure!(
        format.can_import(),
        "{}: pictures cannot be read back",
        path.display()
    );
    let text =
        std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Ok((format, text))
}

/// Reads a tree from `path`, the format chosen by its extension, with the import's
/// warnings (what a BT.CPP file had that betr does not keep, what a BT.CPP 3 file had
/// converted), each prefixed with the path.
pub fn read_tree(
    path: &Path,
    library: &NodeLibrary,
) -> anyhow::Result<(BehaviorTree, Vec<String>)> {
    let (format, text) = read_text(path)?;
    let imported = import(
        &text,
        library,
        format,
        &Origin::File(path.display().to_string()),
    )?;
    let warnings = imported
        .warnings
        .into_iter()
        .map(|w| format!("{}: {w}", path.display()))
        .collect();
    Ok((imported.tree, warnings))
}

/// Like [`read_tree`], but a BT.CPP file's own nodes that `library` lacks are inferred
/// (each named in the warnings) unless `strict`: the tree, `library` with those nodes, and
/// the inferred nodes alone (empty when nothing was inferred).
pub fn read_tree_inferring(
    path: &Path,
    library: &NodeLibrary,
    strict: bool,
) -> anyhow::Result<(BehaviorTree, NodeLibrary, NodeLibrary, Vec<String>)> {
    if strict {
        let (tree, warnings) = read_tree(path, library)?;
        return Ok((
            tree,
            library.clone(),
            NodeLibrary::new(Vec::new())?,
            warnings,
        ));
    }
    let (format, text) = read_text(path)?;
    let origin = Origin::File(path.display().to_string());
    let (read, libs) = bt_core::format::import_inferring(&text, library, format, &origin)?;
    let warnings = read
        .warnings
        .into_iter()
        .map(|w| format!("{}: {w}", path.display()))
        .collect();
    Ok((read.tree, libs.extended, libs.inferred, warnings))
}

/// Writes `tree` to `path`, the format chosen by its extension.
pub fn write_tree(path: &Path, tree: &BehaviorTree, library: &NodeLibrary) -> anyhow::Result<()> {
    let format = Format::from_path(path)?;
    cli::write_atomically(path, export(tree, library, format).as_bytes())
}

/// `tree` with every continuous parameter of every non-goal leaf moved by one Gaussian step
/// of its sigma (the BO repair benchmark; generator seeded with `seed`).
pub fn perturbed(tree: &BehaviorTree, library: &NodeLibrary, seed: u64) -> BehaviorTree {
    let mut rng = <rand_xoshiro::Xoshiro256PlusPlus as rand::SeedableRng>::seed_from_u64(seed);
    let goals = bt_core::goals::goal_conditions(tree);
    let mut t = tree.clone();
    for n in tree.root().preorder() {
        let Some(leaf) = n.as_leaf() else { continue };
        if goals.contains(&n.id()) {
            continue;
        }
        let Some(b) = library.get(&leaf.behavior) else {
            continue;
        };
        for p in &b.params {
            if let Some(new) = leaf
                .params
                .get(&p.name)
                .and_then(|v| bt_gp::mutate_value(&mut rng, &p.ty, v))
            {
                let _ = t.set_param(library, n.id(), &p.name, new);
            }
        }
    }
    t
}

/// Microseconds since the Unix epoch now (a log's start time).
pub fn now_us() -> i64 {
    std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| i64::try_from(d.as_micros()).unwrap_or(i64::MAX))
}

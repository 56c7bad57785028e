//! Converts a behaviour tree between formats, chosen by extension: `.json`, `.xml`
//! (BehaviorTree.CPP v4), `.bt` (the study's string form), `.dot` and `.svg` (output only).
//!
//! `cargo run --example convert -- IN OUT [--library FILE] [--infer LIBRARY_OUT] [--strict]`
//!
//! A BT.CPP file's own nodes (a robot's actions, Nav2's controls) that the library lacks
//! are inferred from its `<TreeNodesModel>` or from their use, each named in a warning;
//! `--infer` saves them as a library file to edit and pass back with `--library`, and
//! `--strict` refuses them instead.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use bt_core::prelude::*;
use bt_examples::cli;
use bt_examples::{read_tree_inferring, write_tree};
use std::path::PathBuf;

/// Converts a behaviour tree between formats, chosen by the files' extensions.
#[derive(Debug, clap::Parser)]
#[command(name = "convert")]
struct Args {
    /// The tree to read (.json, .xml or .bt).
    input: PathBuf,
    /// The file to write (.json, .xml, .bt, .dot or .svg).
    output: PathBuf,
    /// A node library of one's own (.json or .toml; default: the study's).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Where to save the nodes inferred from the file, as a library (.json).
    #[arg(long, value_name = "LIBRARY_OUT")]
    infer: Option<PathBuf>,
    /// Refuse nodes the library lacks instead of inferring them.
    #[arg(long, conflicts_with = "infer")]
    strict: bool,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let (input, output, library) = (&a.input, &a.output, a.library.clone());
    // Optional: a node library of one's own (JSON or TOML); the study's by default.
    let library = match library {
        Some(path) => NodeLibrary::from_path(&path)?,
        None => NodeLibrary::study(),
    };
    let (tree, library, inferred, warnings) = read_tree_inferring(input, &library, a.strict)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    if let Some(path) = &a.infer {
        cli::write_atomically(path, (inferred.to_json() + "\n").as_bytes())?;
        eprintln!(
            "{}: {} behaviours and {} controls or decorators inferred",
            path.display(),
            inferred.behaviors().len(),
            inferred.custom().len()
        );
    }
    write_tree(output, &tree, &library)?;
    println!(
        "{} -> {} ({} nodes, depth {})",
        input.display(),
        output.display(),
        tree.size(),
        tree.depth()
    );
    Ok(())
}

fn main() {
    bt_examples::cli::main("convert", run);
}

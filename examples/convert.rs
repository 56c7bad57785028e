//! Converts a behaviour tree between formats, chosen by extension: `.json`, `.xml`
//! (BehaviorTree.CPP v4), `.bt` (the study's string form), `.dot` and `.svg` (output only).
//!
//! `cargo run --example convert -- IN OUT [--library FILE]`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_core::prelude::*;
use bt_examples::{read_tree, write_tree};
use std::path::PathBuf;

fn run() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut files, mut library) = (Vec::new(), None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--library" => {
                library = Some(PathBuf::from(
                    args.next().context("--library needs a file")?,
                ))
            }
            "-h" | "--help" => {
                bail!(
                    "usage: convert IN OUT [--library FILE]   (formats by extension: .json .xml .bt .dot .svg)"
                )
            }
            _ => files.push(PathBuf::from(a)),
        }
    }
    let [input, output] = files.as_slice() else {
        bail!("usage: convert IN OUT [--library FILE]");
    };
    // Optional: a node library of one's own (JSON or TOML); the study's by default.
    let library = match library {
        Some(path) => NodeLibrary::from_path(&path)?,
        None => NodeLibrary::study(),
    };
    let tree = read_tree(input, &library)?;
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
    if let Err(e) = run() {
        eprintln!("convert: {e:#}");
        std::process::exit(1);
    }
}

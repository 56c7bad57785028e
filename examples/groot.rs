//! Exports the assistant's best tree with its node model for Groot2 (BT.CPP v4 XML with a
//! `<TreeNodesModel>` listing every behaviour and its ports).
//!
//! `cargo run --release --example groot -- [--task NAME] [--evaluations N] OUT.xml`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_assistant::{Event, Session, Settings};
use bt_core::format::xml::{XmlOptions, to_string};
use bt_core::prelude::*;
use std::time::Duration;

fn run() -> anyhow::Result<()> {
    let mut args = std::env::args().skip(1);
    let (mut task, mut evaluations, mut out) = ("cubes_and_bowl".to_string(), 500u64, None);
    while let Some(a) = args.next() {
        match a.as_str() {
            "--task" => task = args.next().context("--task needs a name")?,
            "--evaluations" => {
                evaluations = args
                    .next()
                    .context("--evaluations needs a number")?
                    .parse()?
            }
            path if !path.starts_with("--") => out = Some(path.to_string()),
            other => bail!("unknown argument {other:?}"),
        }
    }
    let out = out.context("usage: groot [--task NAME] [--evaluations N] OUT.xml")?;
    let session = Session::start(
        &task,
        Settings {
            evaluations: Some(evaluations),
            ..Settings::default()
        },
    )?;
    session.set_goals_text(&session.domain().task_simulator().scene().goal_text.clone());
    while !matches!(
        session.next_event(Duration::from_secs(600)),
        Some(Event::Finished { .. }) | None
    ) {}
    let tree = session.best().context("the assistant found no tree")?;
    // Node names make the tree readable in Groot2; ids keep them unique.
    let mut named = tree.clone();
    for n in tree.root().preorder() {
        if let Some(l) = n.as_leaf() {
            named.set_name(
                n.id(),
                Some(&format!("{}_{}", l.behavior.replace(' ', "_"), n.id().0)),
            )?;
        }
    }
    let library = NodeLibrary::study();
    let xml = to_string(
        &named,
        &library,
        &XmlOptions {
            tree_id: task.clone(),
            ..XmlOptions::default()
        },
    );
    std::fs::write(&out, &xml)?;
    // It reads back as the same tree.
    let back = bt_core::format::xml::from_str(&xml, &library, &Origin::File(out.clone()))?;
    anyhow::ensure!(
        back.tree == named.renumbered(),
        "the exported file does not read back as the same tree"
    );
    println!(
        "wrote {out}: {} nodes, {} behaviours in the node model",
        tree.size(),
        library.behaviors().len()
    );
    session.close();
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("groot: {e:#}");
        std::process::exit(1);
    }
}

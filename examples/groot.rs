//! Exports the assistant's best tree with its node model for Groot2 (BT.CPP v4 XML with a
//! `<TreeNodesModel>` listing every behaviour and its ports).
//!
//! `cargo run --release --example groot -- [--task NAME] [--evaluations N] OUT.xml`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::Context;
use bt_assistant::{Event, Session, Settings};
use bt_core::format::xml::{XmlOptions, to_string};
use bt_core::prelude::*;
use bt_examples::cli::{self, TaskArg};
use std::time::Duration;

/// The assistant's best tree with its node model, for Groot2.
#[derive(Debug, clap::Parser)]
#[command(name = "groot")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// Evaluation budget in episodes.
    #[arg(long, default_value_t = 500)]
    evaluations: u64,
    /// The XML file to write.
    out: String,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let (task, evaluations, out) = (a.task.task, a.evaluations, a.out);
    let session = Session::start(
        &task,
        Settings {
            budget: bt_assistant::bt_core::prelude::Budget::default().evaluations(evaluations),
            ..Settings::default()
        },
    )?;
    let text = session.domain().task_simulator().scene().goal_text.clone();
    let run = session.set_goals_text(&text)?.run;
    while !matches!(
        session.next_event(Duration::from_secs(600)),
        Some(Event::Finished { run: r, .. }) if r == run
    ) {}
    let tree = session.best().context("the assistant found no tree")?.tree;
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
    bt_examples::cli::main("groot", run);
}

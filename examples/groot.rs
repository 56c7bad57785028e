//! Exports the assistant's best tree with its node model for Groot2 (BT.CPP v4 XML with a
//! `<TreeNodesModel>` listing every behaviour and its ports); with `--serve`, the session's
//! replay of that tree is served to Groot2's live monitor, with `--btlog`, written for its
//! replay.
//!
//! `cargo run --release --example groot -- [--task NAME] [--evaluations N]
//! [--serve [PORT] [--pace-ms MS]] [--btlog FILE] OUT.xml`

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
use bt_monitor::groot::Groot2Publisher;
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
    /// Then serve the session's replay of the best tree to Groot2 on this port (and the
    /// next; 1667, Groot2's default, without a value).
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "1667")]
    serve: Option<u16>,
    /// With --serve: milliseconds between ticks (200, the world's clock, by default).
    #[arg(long, default_value_t = 200, value_name = "MS")]
    pace_ms: u64,
    /// With --serve: seconds to keep serving after the replay ends.
    #[arg(long, default_value_t = 0, value_name = "S")]
    hold: u64,
    /// Also write the session's replay of the best tree as BT.CPP's FileLogger2 log.
    #[arg(long, value_name = "FILE.btlog")]
    btlog: Option<std::path::PathBuf>,
    /// The XML file to write.
    out: String,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let (task, evaluations, out) = (a.task.task.clone(), a.evaluations, a.out.clone());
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
    if let Some(path) = &a.btlog {
        let replay = session.replay_to_file(&named, 1, path)?;
        println!(
            "wrote {}: {} ticks, {:?}",
            path.display(),
            replay.frames.len(),
            replay.end
        );
    }
    if let Some(port) = a.serve {
        let publisher = Groot2Publisher::bind(&named, &library, port, 1)?;
        println!(
            "serving the replay to Groot2: connect to 127.0.0.1, server port {port}, publisher port {}",
            port + 1
        );
        let replay =
            session.replay_to_groot(&named, 1, &publisher, Duration::from_millis(a.pace_ms))?;
        println!(
            "replay ended after {} ticks: {:?}",
            replay.frames.len(),
            replay.end
        );
        std::thread::sleep(Duration::from_secs(a.hold));
    }
    session.close();
    Ok(())
}

fn main() {
    bt_examples::cli::main("groot", run);
}

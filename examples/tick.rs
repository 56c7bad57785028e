//! A dry run of any tree betr reads: ticks it with scripted leaf outcomes instead of a
//! robot and prints, per tick, the root status, the leaf calls in order and the blackboard
//! entries that changed (BT.CPP's scripts and pre- and post-conditions run for real).
//!
//! `cargo run --example tick -- TREE [--leaves LEAVES.json] [--set KEY=VALUE]... [--ticks N]
//! [--conditions SUCCESS|FAILURE] [--json] [--library FILE] [--btlog OUT.btlog] [--db3 OUT.db3]
//! [--groot [PORT] [--hold SECONDS] [--step]]`
//!
//! `LEAVES.json` maps a leaf, by its `name`, its id (`#3`) or its model ID (`Grasp`), to the
//! statuses its calls return in turn, the last repeating: `{"Grasp": ["RUNNING",
//! "SUCCESS"], "#5": ["FAILURE"]}`, or to a script over the blackboard that answers each
//! call (`{"GoTo": {"script": "tries += 1; tries < 3 ? 'RUNNING' : 'SUCCESS'"}}`; its value
//! `true` / `false` or a status's name). Unscripted actions succeed; unscripted conditions
//! return `--conditions` (default FAILURE). The run stops when the root succeeds or fails,
//! or after `--ticks` ticks.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::Context;
use bt_core::prelude::*;
use bt_examples::dry_run::{
    LeafScript, TickLine, Watch, dry_run_watched, entry, parse_status, scripted_world,
};
use bt_examples::{cli, read_tree_inferring};
use std::collections::BTreeMap;
use std::io::{BufRead, Write};
use std::path::PathBuf;

/// Ticks a tree with scripted leaf outcomes and prints what happened at each tick.
#[derive(Debug, clap::Parser)]
#[command(name = "tick")]
struct Args {
    /// The tree (.xml, .json or .bt).
    tree: PathBuf,
    /// Leaf outcomes: a JSON object from a leaf's name, `#id` or model ID to its statuses,
    /// or to `{"status": [...], "outputs": {"port": value}}` (what it writes to its ports),
    /// or to `{"script": "..."}` (a script over the blackboard that answers each call).
    #[arg(long)]
    leaves: Option<PathBuf>,
    /// A blackboard entry before the first tick, e.g. `--set tries=0 --set mode=fast`
    /// (an integer, a double or else a string).
    #[arg(long, value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// What a condition the leaves file does not script returns (actions succeed).
    #[arg(long, default_value = "FAILURE")]
    conditions: String,
    /// The most ticks to run.
    #[arg(long, default_value_t = 20)]
    ticks: u64,
    /// One JSON object per tick instead of text.
    #[arg(long)]
    json: bool,
    /// A node library of one's own (.json or .toml; default: the study's).
    #[arg(long)]
    library: Option<PathBuf>,
    /// Refuse nodes the library lacks instead of inferring them from the file.
    #[arg(long)]
    strict: bool,
    #[command(flatten)]
    logs: cli::LogArgs,
    /// Serve the run to Groot2's live monitor on this port (and the next), as BT.CPP's
    /// Groot2Publisher does (1667 is Groot2's default).
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "1667")]
    groot: Option<u16>,
    /// With --groot: keep serving this many seconds after the last tick.
    #[arg(long, default_value_t = 0, value_name = "SECONDS")]
    hold: u64,
    /// Tick once per line read from standard input (press Enter), so a monitor can set
    /// breakpoints between ticks; the end of the input ends the run.
    #[arg(long)]
    step: bool,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let library = match &a.library {
        Some(path) => NodeLibrary::from_path(path)?,
        None => NodeLibrary::study(),
    };
    let (tree, library, _, warnings) = read_tree_inferring(&a.tree, &library, a.strict)?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let leaves: BTreeMap<String, LeafScript> = match &a.leaves {
        Some(path) => {
            let text = std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?;
            let origin = Origin::File(path.display().to_string());
            bt_core::text::json_from_str(&text, &origin)?
        }
        None => BTreeMap::new(),
    };
    let conditions = parse_status(&a.conditions, "--conditions")?;
    anyhow::ensure!(
        conditions != Status::Running,
        "--conditions: a condition cannot return RUNNING"
    );
    let mut world = scripted_world(&tree, &library, &leaves, conditions)?;
    let entries = a
        .set
        .iter()
        .map(|t| entry(t))
        .collect::<Result<Vec<_>, _>>()?;
    let start = a.logs.any().then(bt_examples::now_us);
    let groot = a
        .groot
        .map(|port| bt_monitor::groot::Groot2Publisher::bind(&tree, &library, port, 1))
        .transpose()?;
    let json = a.json;
    let mut print = |line: &TickLine| {
        if let Err(e) = print_line(line, json) {
            eprintln!("cannot print tick {}: {e}", line.tick);
        }
    };
    let stdin = std::io::stdin();
    let mut step = |_tick: u64| {
        stdin
            .lock()
            .read_line(&mut String::new())
            .is_ok_and(|n| n > 0)
    };
    let watch = Watch {
        log_start: start,
        groot: groot.as_ref(),
        before_tick: if a.step { Some(&mut step) } else { None },
        after_tick: Some(&mut print),
    };
    let (_, log) = dry_run_watched(&tree, &library, &mut world, &entries, a.ticks, watch)?;
    if let Some(log) = log {
        a.logs.write(&log, &tree, &library)?;
    }
    if groot.is_some() {
        std::thread::sleep(std::time::Duration::from_secs(a.hold));
    }
    Ok(())
}

/// One tick's line on standard output, flushed (a stepping driver waits for it).
fn print_line(line: &TickLine, json: bool) -> anyhow::Result<()> {
    let mut out = std::io::stdout().lock();
    if json {
        writeln!(out, "{}", serde_json::to_string(line)?)?;
    } else {
        writeln!(out, "tick {}: {}", line.tick, line.root)?;
        for c in &line.calls {
            writeln!(out, "  {:<6} {}", c.call, c.label)?;
        }
        for (k, v) in &line.changed {
            writeln!(out, "  {k} = {v}")?;
        }
        for k in &line.removed {
            writeln!(out, "  {k} removed")?;
        }
    }
    out.flush()?;
    Ok(())
}

fn main() {
    bt_examples::cli::main("tick", run);
}

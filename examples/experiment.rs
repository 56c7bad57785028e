//! The study's AI-only baseline and ablations: tasks x variants x seeds, each a fresh
//! assistant session under a time or evaluation budget, written as a Markdown table
//! (normalised true score, mean and sd per task and variant) and a CSV of every run.
//!
//! `cargo run --release --example experiment -- [--tasks a,b] [--variants FULL,NO_GP,...]
//! [--seeds N] [--seconds S] [--evaluations N] [--then-parameters] [--config FILE] [--out DIR]`
//!
//! `--config FILE` gives every run the methods' parameters of a session config (JSON or
//! TOML, `bt_assistant::Config`; e.g. `[together] enabled = false`); the grid sets each run's
//! variant, seed, budget and threads. It is kept in `grid.json`, so `--resume` and every
//! shard run with it.
//!
//! `--then-parameters` runs a second phase of the same budget with structure changes off
//! (the user's switch: BO, or GP on parameters for NO_BO), from the best tree so far.
//!
//! Beyond one machine: `--shard I/N` runs every N-th cell from the I-th and
//! writes its own rows; `--merge DIR... --out DIR` makes the table of one run from shard
//! directories; `--resume DIR` continues a killed run, skipping the cells already in its
//! `runs.csv` (every file is written to a temporary name and renamed, so a kill leaves
//! whole rows). `experiments/slurm/grid.sbatch` runs the shards as a Slurm job array.
//! An `--out` that holds another grid's `grid.json`, or rows and a table without one, is
//! refused, so no earlier results are written over.
//!
//! Each run's best tree goes to `trees/<task>.<variant>.<seed>.bt` in the output directory
//! (written before its row, so every row has its tree; a merge copies them), to be replayed
//! with `simulate --task <task> --tree <file>` (`--scenes` where the task samples scenes).

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_assistant::bt_core::prelude::Budget;
use bt_assistant::{Config, Event, Session, Settings, StudyTask, Variant};
use bt_examples::cli::{self, BudgetArgs, ModelArg, OutArg, OutDir, ThreadsArg};
use bt_examples::grid::{Cell, Grid, Job, Row, Shard, merge, read_rows, rows_csv, table};
use std::collections::BTreeSet;
use std::path::PathBuf;
use std::time::{Duration, Instant};

fn one(
    task: &str,
    variant: Variant,
    seed: u64,
    base: &Config,
    parameters_phase: bool,
    model: &ModelArg,
) -> anyhow::Result<(Row, String)> {
    let settings = Settings {
        variant,
        seed,
        ..base.settings.clone()
    };
    let config = Config {
        settings,
        ..base.clone()
    };
    let session = model
        .apply(Session::builder(StudyTask::load(task)?).config(config))?
        .start()?;
    let scene = session.domain().task_simulator().scene().clone();
    // NO_HUMAN: the goals fixed from the task's sentence; NO_LLM and MANUAL_ONLY get them as
    // conditions.
    let mut run = if !variant.translates() {
        session.set_goals(&scene.goal_tree()?)?
    } else {
        session.set_goals_text(&scene.goal_text)?.run
    };
    let start = Instant::now();
    // best: (score the optimiser maximises, normalised, true score, success, size, tree).
    type Best = (f64, f64, f64, bool, usize, String);
    let (mut best, mut evaluations) = (None::<Best>, 0);
    for phase in 0..if parameters_phase { 2 } else { 1 } {
        if phase == 1 {
            // The user's switch: structure changes off, the optimiser restarts on the best.
            run = session.allow_structure_changes(false);
        }
        let mut phase_evaluations = 0;
        loop {
            match session.next_event(Duration::from_millis(200)) {
                Some(Event::Improved {
                    score,
                    benchmark: Some(b),
                    size,
                    evaluations: e,
                    text,
                    ..
                }) => {
                    phase_evaluations = e;
                    // The study's figures: the tree on the task's benchmark goals.
                    let (true_score, success) = (b.score, b.success);
                    if best.as_ref().is_none_or(|b| score > b.0) {
                        let n = b.normalised.unwrap_or(f64::NAN);
                        best = Some((score, n, true_score, success, size, text));
                    }
                }
                Some(Event::Finished {
                    run: r,
                    evaluations: e,
                    ..
                }) if r == run => {
                    evaluations += phase_evaluations.max(e);
                    break;
                }
                Some(Event::Warning {
                    source, message, ..
                }) => {
                    eprintln!("{task} {variant} {seed}: warning: {source}: {message}")
                }
                Some(Event::Error {
                    source, message, ..
                }) => {
                    eprintln!("{task} {variant} {seed}: error: {source}: {message}")
                }
                Some(_) => {}
                None if start.elapsed() > Duration::from_secs(7200) => {
                    bail!("{task} {variant} {seed}: no end")
                }
                None => {}
            }
        }
    }
    session.close();
    let (_, normalised, true_score, success, size, text) = best.context("no tree")?;
    let row = Row {
        task: task.into(),
        variant,
        seed,
        normalised,
        true_score,
        success,
        size,
        evaluations,
        seconds: start.elapsed().as_secs_f64(),
    };
    Ok((row, text))
}

/// Tasks x variants x seeds, each a fresh assistant session.
#[derive(Debug, clap::Parser)]
#[command(name = "experiment")]
struct Args {
    /// Tasks, comma-separated.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "cubes_and_bowl,tableware,trashpicking"
    )]
    tasks: Vec<String>,
    /// Variants, comma-separated (default: all six).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "FULL,NO_BO,NO_GP,NO_LLM,NO_PLANNER,MANUAL_ONLY"
    )]
    variants: Vec<Variant>,
    /// Seeds per task and variant (0 to N-1).
    #[arg(long, default_value_t = 5)]
    seeds: u64,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    threads: ThreadsArg,
    /// A second phase of the same budget with structure changes off.
    #[arg(long)]
    then_parameters: bool,
    /// The methods' parameters of every run, from a session config (JSON or TOML); the
    /// grid sets variant, seed, budget and threads.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["merge", "resume"])]
    config: Option<PathBuf>,
    /// Give it again with --resume and to every shard.
    #[command(flatten)]
    model: ModelArg,
    /// Run shard I of N (0-based): every N-th cell of the grid from the I-th.
    #[arg(long, value_name = "I/N", conflicts_with_all = ["merge", "resume"])]
    shard: Option<Shard>,
    /// Continue the run in DIR (its grid.json says what it runs): cells already in its
    /// runs.csv are skipped, the rest run.
    #[arg(long, value_name = "DIR", conflicts_with_all = ["merge", "out"])]
    resume: Option<PathBuf>,
    /// Stop after N runs; the rest stay for --resume (a session or a batch job with a
    /// time limit: N runs of the budget fit in it).
    #[arg(long, value_name = "N", conflicts_with = "merge")]
    max_runs: Option<usize>,
    /// Merge the rows of these shard directories into one table (written to --out).
    #[arg(long, value_name = "DIR", num_args = 1..)]
    merge: Vec<PathBuf>,
    #[command(flatten)]
    out: OutArg,
}

fn run() -> anyhow::Result<()> {
    // 60 s per run unless an evaluation budget is given alone.
    let (a, matches) = cli::parse::<Args>(&[("seconds", "60"), ("out", "experiment")]);
    let command = std::env::args().collect::<Vec<_>>().join(" ");
    let out_dir = a
        .out
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from("experiment"));
    if !a.merge.is_empty() {
        let (grid, merged) = merge(&a.merge)?;
        let out = OutDir::prepare(&out_dir)?;
        Job {
            grid: grid.clone(),
            shard: Shard { index: 0, count: 1 },
        }
        .claim(&out)?;
        // Rows from before trees were kept have none to copy; any other read error fails.
        for (row, dir) in &merged {
            let file = row.cell().tree_file();
            let path = dir.join(&file);
            match std::fs::read(&path) {
                Ok(tree) => out.write(&file, tree)?,
                Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
                Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
            }
        }
        let rows: Vec<Row> = merged.into_iter().map(|(r, _)| r).collect();
        return finish(&out, &grid, &rows, &command);
    }
    let (job, out) = match &a.resume {
        Some(dir) => (Job::read(dir)?, OutDir::prepare(dir)?),
        None => {
            let (seconds, evaluations) = a.budget.resolve(&matches);
            let grid = Grid {
                tasks: a.tasks,
                variants: a.variants,
                seeds: a.seeds,
                seconds,
                evaluations,
                then_parameters: a.then_parameters,
                config: a.config.as_deref().map(Config::load).transpose()?,
            };
            let shard = a.shard.unwrap_or(Shard { index: 0, count: 1 });
            (Job { grid, shard }, OutDir::prepare(&out_dir)?)
        }
    };
    job.claim(&out)?;
    let grid = &job.grid;
    let mut base = grid.config.clone().unwrap_or_default();
    base.settings = Settings {
        budget: Budget {
            wall_time: grid.seconds.map(Duration::from_secs_f64),
            evaluations: grid.evaluations,
            ..Budget::default()
        },
        threads: a.threads.threads,
        ..base.settings
    };
    // A resumed run keeps its finished rows; a run killed half-way left none, so it runs
    // again from the start.
    let mut rows = read_rows(out.path())?;
    let done: BTreeSet<Cell> = rows.iter().map(Row::cell).collect();
    let todo: Vec<Cell> = job
        .cells()
        .into_iter()
        .filter(|c| !done.contains(c))
        .take(a.max_runs.unwrap_or(usize::MAX))
        .collect();
    if !done.is_empty() {
        eprintln!("resuming: {} runs done, {} to run", done.len(), todo.len());
    }
    for c in todo {
        let (r, tree) = one(
            &c.task,
            c.variant,
            c.seed,
            &base,
            grid.then_parameters,
            &a.model,
        )?;
        out.write(&c.tree_file(), tree + "\n")?;
        eprintln!(
            "{} {} seed {}: normalised {:.1} ({} evaluations, {:.1} s)",
            c.task, c.variant, c.seed, r.normalised, r.evaluations, r.seconds
        );
        rows.push(r);
        out.write("runs.csv", rows_csv(&rows)?)?;
    }
    finish(&out, grid, &rows, &command)
}

/// Writes runs.csv and table.md and prints the table.
fn finish(out: &OutDir, grid: &Grid, rows: &[Row], command: &str) -> anyhow::Result<()> {
    out.write("runs.csv", rows_csv(rows)?)?;
    let md = table(grid, rows, command);
    out.write("table.md", &md)?;
    println!("{md}");
    Ok(())
}

fn main() {
    bt_examples::cli::main("experiment", run);
}

//! The study's AI-only baseline and ablations: tasks x variants x seeds, each a fresh
//! assistant session under a time or evaluation budget, written as a Markdown table
//! (normalised true score, mean and sd per task and variant) and a CSV of every run.
//!
//! `cargo run --release --example experiment -- [--tasks a,b] [--variants FULL,NO_GP,...]
//! [--seeds N] [--seconds S] [--evaluations N] [--then-parameters] [--out DIR]`
//!
//! `--then-parameters` runs a second phase of the same budget with structure changes off
//! (the user's switch: BO, or GP on parameters for NO_BO), from the best tree so far.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_assistant::bt_core::prelude::Budget;
use bt_assistant::{Event, Session, Settings, Variant};
use bt_examples::cli::{self, BudgetArgs, OutArg, OutDir, ThreadsArg};
use statrs::statistics::Statistics;
use std::fmt::Write as _;
use std::path::PathBuf;
use std::time::{Duration, Instant};

struct Run {
    task: String,
    variant: Variant,
    seed: u64,
    normalised: f64,
    true_score: f64,
    success: bool,
    size: usize,
    evaluations: u64,
    seconds: f64,
}

fn one(
    task: &str,
    variant: Variant,
    seed: u64,
    budget: &Settings,
    parameters_phase: bool,
) -> anyhow::Result<Run> {
    let settings = Settings {
        variant,
        seed,
        ..budget.clone()
    };
    let session = Session::start(task, settings)?;
    let scene = session.domain().task_simulator().scene().clone();
    // NO_HUMAN: the goals fixed from the task's sentence; NO_LLM and MANUAL_ONLY get them as
    // conditions.
    let mut run = if !variant.translates() {
        session.set_goals(&scene.goal_tree()?)?
    } else {
        session.set_goals_text(&scene.goal_text)?.run
    };
    let start = Instant::now();
    // best: (score the optimiser maximises, normalised, true score, success, size).
    let (mut best, mut evaluations) = (None::<(f64, f64, f64, bool, usize)>, 0);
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
                    normalised,
                    true_score,
                    success,
                    size,
                    evaluations: e,
                    ..
                }) => {
                    phase_evaluations = e;
                    if best.is_none_or(|b| score > b.0) {
                        let n = normalised.unwrap_or(f64::NAN);
                        best = Some((score, n, true_score, success, size));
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
                Some(Event::Error {
                    source, message, ..
                }) => {
                    eprintln!("{task} {variant} {seed}: {source}: {message}")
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
    let (_, normalised, true_score, success, size) = best.context("no tree")?;
    Ok(Run {
        task: task.into(),
        variant,
        seed,
        normalised,
        true_score,
        success,
        size,
        evaluations,
        seconds: start.elapsed().as_secs_f64(),
    })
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
    #[command(flatten)]
    out: OutArg,
}

fn run() -> anyhow::Result<()> {
    // 60 s per run unless an evaluation budget is given alone.
    let (a, matches) = cli::parse::<Args>(&[("seconds", "60"), ("out", "experiment")]);
    let (seconds, evaluations) = a.budget.resolve(&matches);
    let budget = Settings {
        budget: Budget {
            wall_time: seconds.map(Duration::from_secs_f64),
            evaluations,
            ..Budget::default()
        },
        threads: a.threads.threads,
        ..Settings::default()
    };
    let (tasks, variants, seeds, parameters_phase) =
        (a.tasks, a.variants, a.seeds, a.then_parameters);
    let out = a.out.out.unwrap_or_else(|| PathBuf::from("experiment"));
    let out = OutDir::prepare(&out)?;
    let mut runs = Vec::new();
    let mut csv =
        String::from("task,variant,seed,normalised,true_score,success,size,evaluations,seconds\n");
    for task in &tasks {
        for &variant in &variants {
            for seed in 0..seeds {
                let r = one(task, variant, seed, &budget, parameters_phase)?;
                eprintln!(
                    "{task} {variant} seed {seed}: normalised {:.1} ({} evaluations, {:.1} s)",
                    r.normalised, r.evaluations, r.seconds
                );
                let _ = writeln!(
                    csv,
                    "{},{},{},{:.3},{:.3},{},{},{},{:.2}",
                    r.task,
                    r.variant,
                    r.seed,
                    r.normalised,
                    r.true_score,
                    r.success,
                    r.size,
                    r.evaluations,
                    r.seconds
                );
                out.write("runs.csv", &csv)?;
                runs.push(r);
            }
        }
    }
    let mut budget_text = match (budget.budget.wall_time, budget.budget.evaluations) {
        (Some(s), _) => format!("{} s", s.as_secs_f64()),
        (_, Some(n)) => format!("{n} evaluations"),
        _ => "no budget".into(),
    };
    if parameters_phase {
        budget_text = format!("{budget_text} with structure changes, then {budget_text} without");
    }
    let mut md = format!(
        "Normalised true score, mean (sd) over {seeds} seeds, {budget_text} per run, `{}`\n\n| variant |",
        std::env::args().collect::<Vec<_>>().join(" ")
    );
    for t in &tasks {
        let _ = write!(md, " {t} |");
    }
    md.push_str("\n|---|");
    md.push_str(&"---|".repeat(tasks.len()));
    md.push('\n');
    for &v in &variants {
        let _ = write!(md, "| {v} |");
        for t in &tasks {
            let xs: Vec<f64> = runs
                .iter()
                .filter(|r| &r.task == t && r.variant == v)
                .map(|r| r.normalised)
                .collect();
            // Sample standard deviation; one run has none (0).
            let mean = if xs.is_empty() {
                f64::NAN
            } else {
                xs.iter().mean()
            };
            let sd = if xs.len() < 2 {
                0.0
            } else {
                xs.iter().std_dev()
            };
            let _ = write!(md, " {mean:.1} ({sd:.1}) |");
        }
        md.push('\n');
    }
    out.write("table.md", &md)?;
    println!("{md}");
    Ok(())
}

fn main() {
    if let Err(e) = run() {
        eprintln!("experiment: {e:#}");
        std::process::exit(1);
    }
}

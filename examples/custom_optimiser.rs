//! A researcher's own optimiser inside an assistant session: a (1+1) evolution strategy
//! over the tree's parameters (`bt_examples::one_plus_one`), registered for both roles, so
//! that it runs where GP and BO would, on the planned tree, with the session's events,
//! locks, budget and cancellation.
//!
//! `cargo run --release --example custom_optimiser -- [--task NAME] [--evaluations N] [--seed S]`

#![allow(
    clippy::print_stdout,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_assistant::{Event, Role, Session, Settings, StudyTask};
use bt_core::prelude::*;
use bt_examples::cli::{self, SeedArg, TaskArg};
use bt_examples::one_plus_one::OnePlusOne;
use std::time::Duration;

/// A (1+1) evolution strategy plugged into a session in place of GP and BO.
#[derive(Debug, clap::Parser)]
#[command(name = "custom_optimiser")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// Evaluation budget of the run (the planned seed's evaluation included).
    #[arg(long, default_value_t = 150)]
    evaluations: u64,
    #[command(flatten)]
    seed: SeedArg,
}

fn main() -> anyhow::Result<()> {
    sigpipe::reset();
    let (a, _) = cli::parse::<Args>(&[]);
    let settings = Settings {
        budget: Budget::default().evaluations(a.evaluations),
        seed: a.seed.seed,
        ..Settings::default()
    };
    let session = Session::builder(StudyTask::load(&a.task.task)?)
        .settings(settings)
        .optimiser("es", Role::Both, |context| {
            Ok(Box::new(OnePlusOne::new(context)))
        })
        .start()?;
    let text = session.domain().scene().goal_text.clone();
    let run = session.set_goals_text(&text)?.run;
    let (mut planned, mut last) = (None, None);
    loop {
        match session.next_event(Duration::from_secs(120)) {
            Some(Event::Improved {
                method,
                score,
                benchmark,
                evaluations,
                ..
            }) => {
                let normalised = benchmark.and_then(|b| b.normalised);
                println!(
                    "{method}: score {score:.2} (normalised {}) after {evaluations} evaluations",
                    normalised.map_or("-".into(), |n| format!("{n:.1}"))
                );
                if method == "seed" {
                    planned = Some(score);
                }
                last = Some(score);
            }
            Some(Event::Warning {
                source, message, ..
            }) => println!("warning: {source}: {message}"),
            Some(Event::Error {
                source, message, ..
            }) => println!("error: {source}: {message}"),
            Some(Event::Finished {
                run: r,
                reason,
                evaluations,
                ..
            }) if r == run => {
                println!("finished ({reason:?}) after {evaluations} evaluations");
                break;
            }
            Some(_) => {}
            None => bail!("the session went quiet"),
        }
    }
    let (planned, last) = (
        planned.context("no planned seed")?,
        last.context("no tree")?,
    );
    println!(
        "the strategy improved the planned tree by {:.2} (score {planned:.2} -> {last:.2})",
        last - planned
    );
    session.close();
    Ok(())
}

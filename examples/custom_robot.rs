//! Plugging in one's own robot: the delivery cart of `bt_examples::delivery` (its library
//! and its `Robot` are in examples/src/delivery.rs; `SimpleDomain` makes the simulator,
//! the scorer and the planning world of them) handed to an assistant session, which plans
//! from the goals and optimises with GP, then BO.
//!
//! ```text
//! cargo run --release --example custom_robot -- [--evaluations N] [--seed S]
//! cargo run --release --example custom_robot -- --goals "red box on shelf a, blue box onto shelf b"
//! ```
//!
//! With `--goals` the sentence is read against the cart's condition templates
//! (`{parcel} on {shelf}`, `holding {parcel}`, `near {place}`, `unwrapped {parcel}`).

use anyhow::Context;
use bt_assistant::{Event, Session, Settings};
use bt_core::prelude::*;
use bt_examples::cli::{self, SeedArg};
use bt_examples::delivery::{Rail, delivery, goal_tree};
use std::time::Duration;

/// A delivery cart of one's own, planned and optimised by an assistant session.
#[derive(Debug, clap::Parser)]
#[command(name = "custom_robot")]
struct Args {
    /// Evaluation budget in episodes of each run (GP, then BO).
    #[arg(long, default_value_t = 600)]
    evaluations: u64,
    #[command(flatten)]
    seed: SeedArg,
    /// The goals in words, instead of the rail's own.
    #[arg(long)]
    goals: Option<String>,
}

#[allow(clippy::print_stdout, reason = "an example prints its results")]
fn main() -> anyhow::Result<()> {
    sigpipe::reset();
    let (a, _) = cli::parse::<Args>(&[]);
    let settings = Settings {
        budget: bt_assistant::bt_core::prelude::Budget::default().evaluations(a.evaluations),
        seed: a.seed.seed,
        ..Settings::default()
    };
    let rail = Rail::default();
    let domain = delivery(&rail)?;
    let goals = goal_tree(&rail)?;
    let library = bt_assistant::Domain::library(&domain).clone();
    let session = Session::with_domain(domain, settings)?;
    let text = |t: &BehaviorTree| export(t, &library, Format::StringForm);
    // GP with structure changes, then BO on the best tree's parameters.
    let mut run = match &a.goals {
        Some(words) => {
            let t = session.set_goals_text(words)?;
            println!("goals ({}): {}", t.translator, t.goals.join(", "));
            for u in &t.unparsed {
                println!("not understood {:?}: {}", u.line, u.reason);
            }
            t.run
        }
        None => {
            println!("goals: {}", text(&goals));
            session.set_goals(&goals)?
        }
    };
    for phase in ["GP", "BO"] {
        if phase == "BO" {
            run = session.allow_structure_changes(false);
        }
        while let Some(e) = session.next_event(Duration::from_secs(60)) {
            match e {
                Event::Planned { text, .. } => println!("planned: {text}"),
                Event::Improved {
                    score,
                    success,
                    evaluations,
                    ..
                } => println!(
                    "{phase}: score {score:.1} after {evaluations} evaluations{}",
                    if success { ", goals reached" } else { "" }
                ),
                Event::Warning {
                    source, message, ..
                } => println!("warning: {source}: {message}"),
                Event::Error {
                    source, message, ..
                } => println!("error: {source}: {message}"),
                Event::Finished { run: r, reason, .. } if r == run => {
                    println!("{phase} finished ({reason:?})");
                    break;
                }
                _ => {}
            }
        }
    }
    let best = session.best().context("the assistant found no tree")?.tree;
    let score = session.simulate(&best)?;
    println!("best tree ({} nodes): {}", best.size(), text(&best));
    println!(
        "score {:.1} in {} ticks; {}",
        score.value,
        score.ticks,
        score
            .goals
            .iter()
            .map(|g| format!("{}: {}", g.goal, if g.holds { "yes" } else { "no" }))
            .collect::<Vec<_>>()
            .join(", ")
    );
    session.close();
    Ok(())
}

//! The smallest robot of one's own: a gripper on a line that takes an apple to a shelf
//! (`examples/src/gripper.rs`: a TOML library and one `Robot`), planned from the library
//! alone and tuned by GP. The goal is the domain's own, or a sentence read against the
//! library's condition templates (`{item} on {place}`, `holding {item}`, `at {place}`):
//!
//! ```text
//! cargo run --release --example gripper
//! cargo run --release --example gripper -- --goals "put the apple on the shelf"
//! ```

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use anyhow::Context;
use bt_assistant::{Event, Session, Settings};

/// A gripper on a line, planned and tuned by an assistant session (300 evaluations).
#[derive(Debug, clap::Parser)]
struct Args {
    /// The goal in words, instead of the domain's own.
    #[arg(long)]
    goals: Option<String>,
}

fn main() -> anyhow::Result<()> {
    let (a, _) = bt_examples::cli::parse::<Args>(&[]);
    let domain = bt_examples::gripper::domain()?;
    let goals = domain.own_goals().cloned().context("no goals")?;
    let session = Session::with_domain(domain, Settings::default().evaluations(300))?;
    let run = match &a.goals {
        Some(text) => {
            let t = session.set_goals_text(text)?;
            println!("goals ({}): {}", t.translator, t.goals.join(", "));
            for u in &t.unparsed {
                println!("not understood {:?}: {}", u.line, u.reason);
            }
            for r in &t.ambiguous {
                println!("ambiguous {:?}: read {}", r.line, r.chosen);
            }
            t.run
        }
        None => session.set_goals(&goals)?,
    };
    let mut reached = false;
    for e in session.wait(run, std::time::Duration::from_secs(60)) {
        match e {
            Event::Planned { text, .. } => println!("planned: {text}"),
            Event::Improved {
                score,
                text,
                success,
                ..
            } => {
                reached |= success;
                println!("improved {score:.1}: {text}");
            }
            _ => {}
        }
    }
    println!("goals reached: {}", if reached { "yes" } else { "no" });
    Ok(())
}

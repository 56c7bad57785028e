//! The smallest robot of one's own: a gripper on a line that takes an apple to a shelf
//! (`examples/src/gripper.rs`: a TOML library and one `Robot`), planned from the library
//! alone and tuned by GP. `cargo run --release --example gripper`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use anyhow::Context;
use bt_assistant::{Event, Session, Settings};

/// A gripper on a line, planned and tuned by an assistant session (300 evaluations).
#[derive(Debug, clap::Parser)]
struct Args {}

fn main() -> anyhow::Result<()> {
    let _ = bt_examples::cli::parse::<Args>(&[]);
    let domain = bt_examples::gripper::domain()?;
    let goals = domain.own_goals().cloned().context("no goals")?;
    let session = Session::with_domain(domain, Settings::default().evaluations(300))?;
    let run = session.set_goals(&goals)?;
    for e in session.wait(run, std::time::Duration::from_secs(60)) {
        match e {
            Event::Planned { text, .. } => println!("planned: {text}"),
            Event::Improved { score, text, .. } => println!("improved {score:.1}: {text}"),
            _ => {}
        }
    }
    Ok(())
}

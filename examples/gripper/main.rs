//! The smallest robot of one's own: a gripper on a line that takes an apple to a shelf
//! (`examples/src/gripper.rs`: a TOML library and one `Robot`), planned from the library
//! alone and tuned by GP. `cargo run --release --example gripper`

#![allow(clippy::print_stdout, reason = "an example prints its results")]

use bt_assistant::{Event, Session, Settings};
use bt_core::prelude::*;

/// A gripper on a line, planned and tuned by an assistant session (300 evaluations).
#[derive(Debug, clap::Parser)]
struct Args {}

fn main() -> anyhow::Result<()> {
    let _ = bt_examples::cli::parse::<Args>(&[]);
    let domain = bt_examples::gripper::domain()?;
    let goals = domain
        .own_goals()
        .cloned()
        .ok_or(anyhow::anyhow!("no goals"))?;
    let budget = Budget::default().evaluations(300);
    let settings = Settings {
        budget,
        ..Settings::default()
    };
    let session = Session::with_domain(domain, settings)?;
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

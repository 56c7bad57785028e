//! Writes script cases for the check against BehaviorTree.CPP itself
//! (`.ci/btcpp_scripts.py`): random scripts, each with our outcome (whether it ran, and the
//! blackboard after it, printed as BT.CPP prints values).
//!
//! `cargo run --example btcpp_scripts -- OUT.json [--scripts N] [--seed S]`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use bt_core::blackboard::Blackboard;
use bt_core::script::Script;
use bt_core::testing::random_script;
use bt_examples::cli::{self, SeedArg};
use rand::SeedableRng;
use serde_json::json;

/// Script cases for the check against BehaviorTree.CPP.
#[derive(Debug, clap::Parser)]
#[command(name = "btcpp_scripts")]
struct Args {
    /// The JSON file to write.
    out: String,
    /// Random scripts to write.
    #[arg(long, default_value_t = 400)]
    scripts: usize,
    #[command(flatten)]
    seed: SeedArg,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[("seed", "7")]);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(a.seed.seed);
    let mut cases = Vec::new();
    let mut ran = 0;
    for _ in 0..a.scripts {
        let code = random_script(&mut rng);
        let script = Script::parse(&code)?;
        let mut bb = Blackboard::new();
        let outcome = script.run(&mut bb);
        ran += usize::from(outcome.is_ok());
        let entries: serde_json::Map<String, serde_json::Value> = bb
            .entries()
            .map(|(k, v)| (k.to_string(), v.to_string().into()))
            .collect();
        cases.push(json!({
            "code": code,
            "ok": outcome.is_ok(),
            "error": outcome.err().map(|e| e.to_string()),
            "entries": entries,
        }));
    }
    std::fs::write(
        &a.out,
        serde_json::to_string_pretty(&json!({ "cases": cases }))?,
    )?;
    println!(
        "{}: {} scripts ({ran} run, {} refused at run time)",
        a.out,
        cases.len(),
        cases.len() - ran
    );
    Ok(())
}

fn main() {
    bt_examples::cli::main("btcpp_scripts", run);
}

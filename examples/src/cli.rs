//! The flags the examples share, defined once (clap derive), and one parser that sets each
//! example's own defaults so that `--help` shows them.

use clap::parser::ValueSource;
use clap::{ArgMatches, Parser};
use std::path::PathBuf;

/// `--task`.
#[derive(Debug, Clone, clap::Args)]
pub struct TaskArg {
    /// A shipped task (cubes_and_bowl, tableware, trashpicking, demo) or a scene file (.json
    /// or .toml).
    #[arg(long, default_value = "cubes_and_bowl")]
    pub task: String,
}

/// `--seed`.
#[derive(Debug, Clone, clap::Args)]
pub struct SeedArg {
    /// Seed of every random generator: the same seed gives the same result.
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
}

/// `--seconds` and `--evaluations`.
#[derive(Debug, Clone, clap::Args)]
pub struct BudgetArgs {
    /// Wall-clock budget in seconds (none when --evaluations is given alone).
    #[arg(long)]
    pub seconds: Option<f64>,
    /// Evaluation budget in episodes (deterministic with --seed).
    #[arg(long)]
    pub evaluations: Option<u64>,
}

impl BudgetArgs {
    /// The (seconds, evaluations) to run with: an evaluation budget given alone drops the
    /// time limit (so that the run is deterministic), whatever default `--seconds` has.
    pub fn resolve(&self, matches: &ArgMatches) -> (Option<f64>, Option<u64>) {
        let seconds_given = matches.value_source("seconds") == Some(ValueSource::CommandLine);
        match (self.evaluations, seconds_given) {
            (Some(n), false) => (None, Some(n)),
            (evaluations, _) => (self.seconds, evaluations),
        }
    }
}

/// `--out`.
#[derive(Debug, Clone, clap::Args)]
pub struct OutArg {
    /// Directory the results are written to.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

/// `--json`.
#[derive(Debug, Clone, clap::Args)]
pub struct JsonArg {
    /// Print one JSON report on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Parses the command line into `T`, first giving the flags named in `defaults` the
/// example's own default (shown by `--help`). Exits with clap's message on bad flags.
pub fn parse<T: Parser>(defaults: &[(&'static str, &'static str)]) -> (T, ArgMatches) {
    let mut command = T::command();
    for &(id, value) in defaults {
        command = command.mut_arg(id, |a| a.default_value(value));
    }
    let matches = command.get_matches();
    match T::from_arg_matches(&matches) {
        Ok(args) => (args, matches),
        Err(e) => e.exit(),
    }
}

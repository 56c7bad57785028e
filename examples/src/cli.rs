//! The flags the examples share, defined once (clap derive), and one parser that sets each
//! example's own defaults so that `--help` shows them.

use anyhow::{Context, bail};
use clap::parser::ValueSource;
use clap::{ArgMatches, Parser};
use std::path::{Path, PathBuf};

/// `--task`.
#[derive(Debug, Clone, clap::Args)]
pub struct TaskArg {
    /// A shipped task (cubes_and_bowl, tableware, trashpicking, demo, robust_cubes, tower, lidded_bin, two_settings) or a scene file (.json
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

    /// Sets a config's `budget` from the flags (as [`BudgetArgs::resolve`] reads them) when
    /// a budget flag is on the command line, when there is no config file (`from_file`
    /// false), or when the file sets no limit at all: a run without one would never end.
    pub fn apply(
        &self,
        matches: &ArgMatches,
        budget: &mut bt_core::prelude::Budget,
        from_file: bool,
    ) {
        let given = |id: &str| matches.value_source(id) == Some(ValueSource::CommandLine);
        let unlimited = *budget == bt_core::prelude::Budget::default();
        if !from_file || unlimited || given("seconds") || given("evaluations") {
            let (seconds, evaluations) = self.resolve(matches);
            budget.wall_time = seconds.map(std::time::Duration::from_secs_f64);
            budget.evaluations = evaluations;
        }
    }
}

/// `--threads`.
#[derive(Debug, Clone, clap::Args)]
pub struct ThreadsArg {
    /// Threads that run episodes (results do not depend on it); without the flag,
    /// RAYON_NUM_THREADS.
    #[arg(
        long,
        env = "RAYON_NUM_THREADS",
        default_value_t = 2,
        value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024)
    )]
    pub threads: usize,
}

/// What a protocol server (`serve`, `editor`) opens for its clients; nothing beyond the
/// shipped tasks and the offline methods unless its operator says so here.
#[derive(Debug, Clone, clap::Args)]
pub struct ServerArgs {
    /// A directory whose scene files (NAME.json, NAME.toml) clients may open by NAME
    /// (repeatable). A client never names a path.
    #[arg(long = "scenes", value_name = "DIR")]
    pub scenes: Vec<PathBuf>,
    /// Attach the language model named by BETR_LLM_BASE_URL and BETR_LLM_MODEL (key from
    /// OPENAI_API_KEY) to every session; without it, sessions use the offline methods.
    #[arg(long)]
    pub llm: bool,
}

impl ServerArgs {
    /// The options of the study's dispatcher; each directory must exist.
    pub fn study_options(&self) -> anyhow::Result<bt_assistant::protocol::StudyOptions> {
        for dir in &self.scenes {
            anyhow::ensure!(dir.is_dir(), "--scenes {}: not a directory", dir.display());
        }
        Ok(bt_assistant::protocol::StudyOptions {
            scene_dirs: self.scenes.clone(),
            language_model: self.llm,
        })
    }
}

/// `--out`.
#[derive(Debug, Clone, clap::Args)]
pub struct OutArg {
    /// Directory the results are written to.
    #[arg(long)]
    pub out: Option<PathBuf>,
}

impl OutArg {
    /// Checks the directory before the run: created if missing, refused when it
    /// is a file or a symbolic link or cannot be written to, each error naming the path.
    pub fn prepare(&self) -> anyhow::Result<Option<OutDir>> {
        self.out.as_deref().map(OutDir::prepare).transpose()
    }
}

/// Writes `contents` to a temporary file beside `path`, flushes it to disk and renames it
/// over `path`, so a kill leaves the old file or the new one, never a torn one.
pub fn write_atomically(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let fail = || format!("cannot write {}", path.display());
    let mut tmp = tempfile::NamedTempFile::new_in(dir).with_context(fail)?;
    std::io::Write::write_all(&mut tmp, contents).with_context(fail)?;
    tmp.as_file().sync_all().with_context(fail)?;
    tmp.persist(path).map_err(|e| e.error).with_context(fail)?;
    Ok(())
}

/// An output directory that was checked to be a writable directory.
#[derive(Debug, Clone)]
pub struct OutDir(PathBuf);

impl OutDir {
    /// Creates `dir` if needed and checks that files can be written into it.
    pub fn prepare(dir: &Path) -> anyhow::Result<Self> {
        if let Ok(meta) = std::fs::symlink_metadata(dir) {
            if meta.file_type().is_symlink() {
                bail!(
                    "--out {}: is a symbolic link; give the directory itself",
                    dir.display()
                );
            }
            if !meta.is_dir() {
                bail!("--out {}: exists and is not a directory", dir.display());
            }
        }
        std::fs::create_dir_all(dir)
            .with_context(|| format!("--out {}: cannot create the directory", dir.display()))?;
        let probe = dir.join(".betr-write-check");
        std::fs::write(&probe, b"")
            .with_context(|| format!("--out {}: cannot write into the directory", dir.display()))?;
        let _ = std::fs::remove_file(&probe);
        Ok(OutDir(dir.to_path_buf()))
    }

    /// The directory.
    pub fn path(&self) -> &Path {
        &self.0
    }

    /// Writes `name` (a relative path; its folders are made) in the directory, refusing to
    /// write through a symbolic link; the error names the file.
    pub fn write(&self, name: &str, contents: impl AsRef<[u8]>) -> anyhow::Result<()> {
        let path = self.0.join(name);
        if let Some(folder) = path.parent() {
            std::fs::create_dir_all(folder)
                .with_context(|| format!("cannot create {}", folder.display()))?;
        }
        if std::fs::symlink_metadata(&path).is_ok_and(|m| m.file_type().is_symlink()) {
            bail!(
                "{}: is a symbolic link; not writing through it",
                path.display()
            );
        }
        write_atomically(&path, contents.as_ref())
    }
}

/// `--json`.
#[derive(Debug, Clone, clap::Args)]
pub struct JsonArg {
    /// Print one JSON report on stdout instead of text.
    #[arg(long)]
    pub json: bool,
}

/// `--btlog FILE` and `--db3 FILE`: a run logged as BT.CPP logs it (docs/monitor.md).
#[derive(Debug, Clone, clap::Args)]
pub struct LogArgs {
    /// Write the run as BT.CPP's FileLogger2 log (.btlog, what Groot2 replays): every
    /// node's status transitions, one tick 200 ms of the world's clock.
    #[arg(long, value_name = "FILE.btlog")]
    pub btlog: Option<std::path::PathBuf>,
    /// Add the run as a session to BT.CPP's SQLite log (.db3 or .btdb; created if missing).
    #[arg(long, value_name = "FILE.db3")]
    pub db3: Option<std::path::PathBuf>,
}

impl LogArgs {
    /// Whether a log is asked for.
    pub fn any(&self) -> bool {
        self.btlog.is_some() || self.db3.is_some()
    }

    /// Writes `log`, a run of `tree`, to the files asked for.
    pub fn write(
        &self,
        log: &bt_monitor::btlog::BtLog,
        tree: &bt_core::prelude::BehaviorTree,
        library: &bt_core::prelude::NodeLibrary,
    ) -> anyhow::Result<()> {
        use anyhow::Context;
        if let Some(path) = &self.btlog {
            std::fs::write(path, log.to_bytes())
                .with_context(|| format!("cannot write {}", path.display()))?;
        }
        if let Some(path) = &self.db3 {
            bt_monitor::db3::write_db3(path, log, tree, library, true)?;
        }
        Ok(())
    }
}

/// An example's `main`: a reader that closes the pipe (`| head`) ends it quietly (SIGPIPE
/// back to its default), and an error is printed once, with its causes, as `NAME: error`,
/// exiting 1.
#[allow(
    clippy::print_stderr,
    reason = "a command-line program reports its error"
)]
pub fn main(name: &str, run: impl FnOnce() -> anyhow::Result<()>) {
    sigpipe::reset();
    if let Err(e) = run() {
        eprintln!("{name}: {e:#}");
        std::process::exit(1);
    }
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

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used, reason = "tests fail by panicking")]
    use super::{BudgetArgs, OutDir};
    use bt_core::prelude::Budget;
    use std::time::Duration;

    /// A config file's budget stands unless a flag is given; a file without one gets the
    /// flags' default (60 s here), so `solve --config FILE` ends.
    #[test]
    fn a_budget_comes_from_the_flags_when_given_or_when_the_file_has_none() {
        #[derive(clap::Parser)]
        struct Args {
            #[command(flatten)]
            budget: BudgetArgs,
        }
        let secs = |s: f64| Some(Duration::from_secs_f64(s));
        let file = Budget {
            evaluations: Some(500),
            ..Budget::default()
        };
        let check = |argv: &[&str],
                     from_file: bool,
                     start: Budget,
                     want: (Option<Duration>, Option<u64>)| {
            use clap::{CommandFactory, FromArgMatches};
            let command = Args::command().mut_arg("seconds", |a| a.default_value("60"));
            let matches = command.try_get_matches_from(argv).unwrap();
            let a = Args::from_arg_matches(&matches).unwrap();
            let mut b = start;
            a.budget.apply(&matches, &mut b, from_file);
            assert_eq!(
                (b.wall_time, b.evaluations),
                want,
                "{argv:?} from_file {from_file}"
            );
        };
        check(&["x"], false, Budget::default(), (secs(60.0), None));
        check(&["x"], true, Budget::default(), (secs(60.0), None));
        check(&["x"], true, file, (None, Some(500)));
        check(&["x", "--seconds", "5"], true, file, (secs(5.0), None));
        check(&["x", "--evaluations", "30"], true, file, (None, Some(30)));
        check(
            &["x", "--evaluations", "30"],
            false,
            Budget::default(),
            (None, Some(30)),
        );
    }

    /// `--out` problems show before the run, with the path.
    #[test]
    fn out_is_checked_before_the_run_and_names_the_path() {
        let root = std::env::temp_dir().join(format!("betr-out-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&root);
        std::fs::create_dir_all(&root).unwrap();
        let file = root.join("a_file");
        std::fs::write(&file, "x").unwrap();
        let e = OutDir::prepare(&file).unwrap_err().to_string();
        assert!(e.contains("a_file") && e.contains("not a directory"), "{e}");
        let real = root.join("real");
        let out = OutDir::prepare(&real).unwrap();
        out.write("tree.bt", "s( )").unwrap();
        assert_eq!(
            std::fs::read_to_string(real.join("tree.bt")).unwrap(),
            "s( )"
        );
        #[cfg(unix)]
        {
            let link = root.join("link");
            std::os::unix::fs::symlink(&real, &link).unwrap();
            let e = OutDir::prepare(&link).unwrap_err().to_string();
            assert!(e.contains("symbolic link"), "{e}");
            std::os::unix::fs::symlink(&file, real.join("tree.xml")).unwrap();
            let e = out.write("tree.xml", "<root/>").unwrap_err().to_string();
            assert!(e.contains("tree.xml") && e.contains("symbolic link"), "{e}");
            assert_eq!(
                std::fs::read_to_string(&file).unwrap(),
                "x",
                "the target is untouched"
            );
        }
        let _ = std::fs::remove_dir_all(&root);
    }
}

/// A language model replayed from a recording, for reproducible runs of tasks that need one.
#[derive(Debug, clap::Args)]
pub struct ModelArg {
    /// Answer the language model's requests from this recording (JSON lines of request and
    /// reply, as bt_llm::Recorder writes them) instead of a server; a request it has no
    /// answer for is an error event and the offline method answers. E.g. lidded_bin's
    /// tests/data/lidded_bin.exchange.jsonl.
    #[arg(long, value_name = "FILE")]
    pub llm_recording: Option<PathBuf>,
}

impl ModelArg {
    /// `builder` with the recording as its language model, or with the model the
    /// environment names (BETR_LLM_BASE_URL, BETR_LLM_MODEL) when no recording is given.
    pub fn apply<D: bt_assistant::Domain>(
        &self,
        builder: bt_assistant::SessionBuilder<D>,
    ) -> anyhow::Result<bt_assistant::SessionBuilder<D>> {
        Ok(match &self.llm_recording {
            Some(path) => builder.language_model(bt_llm::Replayer::from_path(path)?),
            None => builder.language_model_from_env(),
        })
    }
}

//! The main job: the assistant solving a task from a goal as a person would type it.
//!
//! `cargo run --release --example solve -- [--task NAME] [--goals "TEXT"] [--variant V]
//! [--seconds S] [--evaluations N] [--seed S] [--config FILE] [--out DIR] [--json]`
//!
//! Defaults: cubes_and_bowl, the task's own goal sentence (translated offline), FULL, 60 s.
//! With `--out DIR` the run's state is checkpointed to `DIR/checkpoint.json` every
//! `--checkpoint-every` seconds (10); `solve --resume DIR` continues a run that was killed,
//! its evaluations counting on from the checkpoint's, its best never worse.
//! `--config` reads settings and method parameters (JSON or TOML, `bt_assistant::Config`);
//! flags given on the command line override its settings, and a file that sets no budget
//! runs on the flags' (60 s unless given).

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_assistant::{Checkpoint, Config, Event, RunId, Session, Settings, StudyTask, Variant};
use bt_core::prelude::*;
use bt_examples::cli::{
    self, BudgetArgs, JsonArg, ModelArg, OutArg, OutDir, SeedArg, TaskArg, ThreadsArg,
};
use bt_sim::Scene;
use bt_sim::scene_svg;
use indicatif::{ProgressBar, ProgressStyle};
use serde_json::json;
use std::time::{Duration, Instant};

/// The assistant solving a task from a goal as a person would type it.
#[derive(Debug, clap::Parser)]
#[command(name = "solve")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// The goal in words (default: the task's own sentence), translated offline or by the
    /// model named by BETR_LLM_BASE_URL / BETR_LLM_MODEL.
    #[arg(long)]
    goals: Option<String>,
    /// The assistant's variant: FULL, NO_BO, NO_GP, NO_LLM, NO_PLANNER or MANUAL_ONLY
    /// (default FULL, or the config's).
    #[arg(long)]
    variant: Option<Variant>,
    /// Settings and method parameters (JSON or TOML; see bt_assistant::Config).
    #[arg(long)]
    config: Option<std::path::PathBuf>,
    #[command(flatten)]
    budget: BudgetArgs,
    #[command(flatten)]
    seed: SeedArg,
    #[command(flatten)]
    threads: ThreadsArg,
    #[command(flatten)]
    out: OutArg,
    #[command(flatten)]
    json: JsonArg,
    #[command(flatten)]
    model: ModelArg,
    /// Seconds between checkpoints of the run to --out's checkpoint.json.
    #[arg(long, default_value_t = 10.0, value_name = "SECONDS")]
    checkpoint_every: f64,
    /// Continue the run whose --out directory is DIR from its checkpoint.json (its task,
    /// goals, settings and budget; --threads and --json still apply).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["goals", "variant", "config", "out", "task"])]
    resume: Option<std::path::PathBuf>,
}

/// What `solve --resume` needs besides the checkpoint: the task as it was given.
#[derive(Debug, serde::Serialize, serde::Deserialize)]
struct Resumable {
    task: String,
    /// The recording the model's answers came from, if any.
    #[serde(default)]
    llm_recording: Option<std::path::PathBuf>,
}

fn args() -> (Args, clap::ArgMatches) {
    // 60 s unless an evaluation budget is given alone.
    let (mut a, matches) = cli::parse::<Args>(&[("seconds", "60")]);
    (a.budget.seconds, a.budget.evaluations) = a.budget.resolve(&matches);
    (a, matches)
}

/// The config file's, with the flags given on the command line (or without a file, all
/// flags) over it; a file without any budget takes the flags' budget (60 s by default).
fn config(a: &Args, matches: &clap::ArgMatches) -> anyhow::Result<Config> {
    let given = |id: &str| matches.value_source(id) == Some(clap::parser::ValueSource::CommandLine);
    let (mut c, all) = match &a.config {
        Some(path) => (Config::load(path)?, false),
        None => (Config::default(), true),
    };
    let s = &mut c.settings;
    if let Some(v) = a.variant {
        s.variant = v;
    }
    if all || given("seed") {
        s.seed = a.seed.seed;
    }
    if all || given("threads") {
        s.threads = a.threads.threads;
    }
    a.budget.apply(matches, &mut s.budget, !all);
    Ok(c)
}

/// A started session, where it writes, and the checkpoint it resumes from.
struct Opened {
    session: Session<StudyTask>,
    out: Option<OutDir>,
    checkpoint: Option<Checkpoint>,
    settings: Settings,
}

/// The session of a new run, or of the run in `--resume DIR`, with its log and checkpoints
/// when there is a directory to write to.
fn open(a: &Args, matches: &clap::ArgMatches) -> anyhow::Result<Opened> {
    let resumed = match &a.resume {
        Some(dir) => {
            let checkpoint = Checkpoint::load(&dir.join("checkpoint.json"))?;
            let text = std::fs::read_to_string(dir.join("resume.json"))
                .with_context(|| format!("cannot read {}", dir.join("resume.json").display()))?;
            let r: Resumable = serde_json::from_str(&text)?;
            Some((checkpoint, r, OutDir::prepare(dir)?))
        }
        None => None,
    };
    let (out, mut config, task, model) = match resumed {
        Some((c, r, dir)) => (
            Some(dir),
            c.config.clone(),
            (r.task, Some(c)),
            ModelArg {
                llm_recording: r.llm_recording,
            },
        ),
        None => (
            a.out.prepare()?,
            config(a, matches)?,
            (a.task.task.clone(), None),
            ModelArg {
                llm_recording: a.model.llm_recording.clone(),
            },
        ),
    };
    let (task, checkpoint) = task;
    if a.resume.is_some()
        && matches.value_source("threads") == Some(clap::parser::ValueSource::CommandLine)
    {
        config.settings.threads = a.threads.threads;
    }
    let settings = config.settings.clone();
    let mut builder = model.apply(Session::builder(StudyTask::load(&task)?).config(config))?;
    if let Some(dir) = &out {
        let log = if checkpoint.is_some() {
            "session.resumed.jsonl"
        } else {
            "session.jsonl"
        };
        let every = Duration::try_from_secs_f64(a.checkpoint_every)
            .context("--checkpoint-every: a number of seconds >= 0")?;
        builder = builder
            .log_file(&dir.path().join(log))?
            .checkpoint_to(&dir.path().join("checkpoint.json"), every);
        dir.write(
            "resume.json",
            serde_json::to_string(&Resumable {
                task: task.clone(),
                llm_recording: model.llm_recording.clone(),
            })?,
        )?;
    }
    Ok(Opened {
        session: builder.start()?,
        out,
        checkpoint,
        settings,
    })
}

/// The run's goals: text for the variants that translate, the task's conditions
/// otherwise, the checkpoint's when resuming. A goal nobody understands ends the job at
/// once, with the translators' reasons. Returns the run and the goals known so far.
fn set_goals(
    o: &Opened,
    text: &str,
    scene: &Scene,
    library: &NodeLibrary,
) -> anyhow::Result<(RunId, Vec<String>)> {
    Ok(if let Some(c) = &o.checkpoint {
        let goals = c
            .goals
            .as_ref()
            .map(|g| bt_core::goals::goal_texts(g, library));
        eprintln!(
            "resuming after {} evaluations ({})",
            c.run.evaluations, c.run.method
        );
        (o.session.resume(c)?, goals.unwrap_or_default())
    } else if !o.settings.variant.translates() {
        (o.session.set_goals(&scene.goal_tree()?)?, Vec::new())
    } else {
        (o.session.set_goals_text(text)?.run, Vec::new())
    })
}

/// The best tree a run reported: tree, score and success on the user's goals, and the
/// task's benchmark.
type Best = (BehaviorTree, f64, bool, Option<bt_assistant::Benchmark>);

/// What the goal translator made of the text: the goals, and the parts it did not
/// understand or refused (for `--json`, as on stderr).
#[derive(Default)]
struct Translated {
    goals: Vec<String>,
    unparsed: Vec<bt_core::goals::Rejected>,
    rejected: Vec<bt_core::goals::Rejected>,
    ambiguous: Vec<bt_core::goals::Ambiguity>,
}

/// Follows `run` to its end, with a progress line (hidden with `--json`); every error
/// event goes to stderr. Returns the best tree and the evaluations; `translated` takes the
/// translated goals and what was not understood.
fn follow(
    session: &Session<StudyTask>,
    run: RunId,
    json: bool,
    translated: &mut Translated,
) -> anyhow::Result<(Option<Best>, u64)> {
    let bar = if json {
        ProgressBar::hidden()
    } else {
        ProgressBar::new_spinner()
    };
    bar.set_style(
        ProgressStyle::with_template("{spinner} {elapsed} {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_spinner()),
    );
    let start = Instant::now();
    let (mut best, mut evaluations) = (None, 0u64);
    let mut errors = Vec::new();
    loop {
        let Some(event) = session.next_event(Duration::from_millis(100)) else {
            bar.tick();
            if start.elapsed() > Duration::from_secs(3600) {
                bail!("no progress for an hour");
            }
            continue;
        };
        match event {
            Event::GoalsTranslated {
                goals: g,
                rejected,
                unparsed,
                ambiguous,
                ..
            } => {
                for r in &unparsed {
                    bar.suspend(|| eprintln!("not understood {:?}: {}", r.line, r.reason));
                }
                for r in &rejected {
                    bar.suspend(|| eprintln!("refused {:?}: {}", r.line, r.reason));
                }
                for r in &ambiguous {
                    let others = r.alternatives.join(" or ");
                    bar.suspend(|| {
                        eprintln!("ambiguous {:?}: read {}, not {others}", r.line, r.chosen)
                    });
                }
                *translated = Translated {
                    goals: g,
                    unparsed,
                    rejected,
                    ambiguous,
                };
            }
            Event::Planned { rounds, .. } => {
                for r in rounds {
                    bar.println(format!(
                        "resolved {} ({}): added {:?}",
                        r.action, r.failure, r.added
                    ));
                }
            }
            Event::Improved {
                tree,
                score,
                benchmark,
                size,
                success,
                evaluations: e,
                ..
            } => {
                evaluations = e;
                let normalised = benchmark.as_ref().and_then(|b| b.normalised);
                bar.set_message(format!(
                    "best score {score:.1}, normalised {}, {size} nodes, {} evaluations",
                    normalised.map_or("-".into(), |n| format!("{n:.1}")),
                    e
                ));
                best = Some((tree, score, success, benchmark));
            }
            // Every warning and error on stderr, one line each, whether or not a terminal
            // shows the bar (indicatif's `println` is silent when the bar is hidden).
            Event::Warning {
                source, message, ..
            } => {
                let line = format!("warning: {source}: {}", message.replace('\n', " "));
                bar.suspend(|| eprintln!("{line}"));
            }
            Event::Error {
                source, message, ..
            } => {
                let line = format!("error: {source}: {}", message.replace('\n', " "));
                bar.suspend(|| eprintln!("{line}"));
                errors.push(line);
            }
            Event::Finished {
                run: r,
                reason,
                evaluations: e,
                ..
            } if r == run => {
                evaluations = evaluations.max(e);
                if reason == StopReason::Failed {
                    bar.finish_and_clear();
                    bail!("the run failed: {}", errors.join("; "));
                }
                break;
            }
            _ => {}
        }
    }
    bar.finish_and_clear();
    Ok((best, evaluations))
}

/// The best tree in every format and the scene at the end of its episode, into `dir`.
fn write_tree_and_scene(
    dir: &OutDir,
    session: &Session<StudyTask>,
    scene: &Scene,
    tree: &BehaviorTree,
    library: &NodeLibrary,
) -> anyhow::Result<()> {
    for (name, format) in [
        ("tree.xml", Format::Xml),
        ("tree.json", Format::Json),
        ("tree.svg", Format::Svg),
        ("tree.bt", Format::StringForm),
    ] {
        dir.write(name, export(tree, library, format))?;
    }
    let mut episode = session.domain().task_simulator().start(tree)?;
    while episode.end().is_none() {
        episode.tick()?;
    }
    let goals_now = session.domain().task_simulator().true_goals();
    dir.write(
        "scene_end.svg",
        scene_svg(
            scene,
            episode.world().sim_state(),
            &goals_now,
            "end of the episode",
        ),
    )?;
    Ok(())
}

fn run() -> anyhow::Result<()> {
    let (a, matches) = args();
    let o = open(&a, &matches)?;
    let session = &o.session;
    let scene = session.domain().task_simulator().scene().clone();
    let library = NodeLibrary::study();
    let text = a.goals.clone().unwrap_or_else(|| scene.goal_text.clone());
    let (run, goals) = set_goals(&o, &text, &scene, &library)?;
    let mut translated = Translated {
        goals,
        ..Translated::default()
    };
    let start = Instant::now();
    let (best, evaluations) = follow(session, run, a.json.json, &mut translated)?;
    let (tree, score, success, benchmark) = best.context("the assistant found no tree")?;
    let report = session.simulate(&tree)?;
    let reached = report.goals.iter().filter(|g| g.holds).count();
    if let Some(dir) = &o.out {
        write_tree_and_scene(dir, session, &scene, &tree, &library)?;
    }
    let seconds = start.elapsed().as_secs_f64();
    let settings = &o.settings;
    if a.json.json {
        let out = json!({
            "task": scene.name, "variant": settings.variant.to_string(), "seed": settings.seed,
            "goals": translated.goals, "unparsed": translated.unparsed,
            "ambiguous": translated.ambiguous, "rejected": translated.rejected, "score": score, "success": success, "goals_reached": reached,
            "benchmark": benchmark, "size": tree.size(), "evaluations": evaluations,
            "seconds": seconds, "tree": export(&tree, &library, Format::StringForm),
            "config": session.config(),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} ({}), {evaluations} evaluations in {seconds:.1} s",
            scene.name, settings.variant
        );
        println!("goals: {}", translated.goals.join(" "));
        println!(
            "best tree ({} nodes):\n  {}",
            tree.size(),
            export(&tree, &library, Format::StringForm)
        );
        println!(
            "your goals: score {score:.2}, goals reached {reached} of {}",
            report.goals.len()
        );
        if let Some(b) = &benchmark {
            println!(
                "the task's benchmark: true score {:.2}, normalised {}, goals reached {} of {}",
                b.score,
                b.normalised.map_or("-".into(), |n| format!("{n:.1}")),
                b.goals_reached,
                b.goals.len()
            );
        }
        if let Some(dir) = o.out.as_ref().map(OutDir::path) {
            println!(
                "wrote tree.xml, tree.json, tree.svg, tree.bt, scene_end.svg and session.jsonl to {}",
                dir.display()
            );
        }
    }
    o.session.close();
    Ok(())
}

fn main() {
    bt_examples::cli::main("solve", run);
}

//! Runs one episode of a tree in a task's physics world and reports the study's scores.
//!
//! `cargo run --release --example simulate -- [--task NAME|SCENE_FILE] --tree FILE [--json]
//! [--svg OUT.svg] [--btlog OUT.btlog] [--db3 OUT.db3] [--groot [PORT] [--step]] [--trace] [--scenes]`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use bt_core::format::xml::MSEC_PER_TICK;
use bt_core::prelude::*;
use bt_examples::cli::{self, JsonArg, TaskArg};
use bt_examples::{now_us, read_tree};
use bt_monitor::btlog::Recorder;
use bt_monitor::groot::Groot2Publisher;
use bt_sim::TaskSimulator;
use bt_sim::strip_svg;
use serde_json::json;
use std::io::BufRead;
use std::path::PathBuf;

/// One episode of a tree in a task's physics world, with the study's scores.
#[derive(Debug, clap::Parser)]
#[command(name = "simulate")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// The tree (.bt, .json or .xml).
    #[arg(long)]
    tree: PathBuf,
    #[command(flatten)]
    json: JsonArg,
    /// Write a strip of key frames (start, each grasp and release, end) as SVG here.
    #[arg(long)]
    svg: Option<PathBuf>,
    #[command(flatten)]
    logs: cli::LogArgs,
    /// Serve the episode to Groot2's live monitor on this port (and the next; 1667, Groot2's
    /// default, without a value), in real time (one tick each 200 ms) or `--step`ped; its
    /// breakpoints pause the episode and its replace hooks force a node's status.
    #[arg(long, value_name = "PORT", num_args = 0..=1, default_missing_value = "1667")]
    groot: Option<u16>,
    /// With --groot: tick once per line read from standard input (press Enter) instead of
    /// in real time; the end of the input ends the episode.
    #[arg(long)]
    step: bool,
    /// Print every tick on stderr.
    #[arg(long)]
    trace: bool,
    /// Also run the tree in each scene the task is scored over (its `sampling`: seeded
    /// variations of the start poses), one line each, and report their aggregate.
    #[arg(long)]
    scenes: bool,
}

/// One line of `--scenes`: a sampled scene's episode.
#[derive(Debug, serde::Serialize)]
struct SceneRow {
    scene: String,
    true_score: f64,
    goals_reached: usize,
    ticks: u64,
    /// The first failed action's message, if one failed.
    first_failure: Option<String>,
}

/// The tree's episode in each of the task's sampled scenes, and their aggregate true score.
fn sampled_rows(sim: &TaskSimulator, tree: &BehaviorTree) -> anyhow::Result<(Vec<SceneRow>, f64)> {
    let mut rows = Vec::new();
    let mut scores = Vec::new();
    for scene in sim.scene().samples()? {
        let one = TaskSimulator::new(scene);
        let score = one.episode(tree, &mut one.scorer(None))?;
        rows.push(SceneRow {
            scene: one.scene().name.clone(),
            true_score: score.true_score(),
            goals_reached: score
                .truth
                .as_ref()
                .map_or(&score.goals, |t| &t.goals)
                .iter()
                .filter(|g| g.holds)
                .count(),
            ticks: score.ticks,
            first_failure: score.first_failure.as_ref().map(|f| f.message.clone()),
        });
        scores.push(score);
    }
    // The figure the assistant optimises: these episodes combined as the scored scenes do.
    let aggregate = TaskSimulator::sampled(sim.scene())?
        .combine(scores)
        .true_score();
    Ok((rows, aggregate))
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let sim = TaskSimulator::load(&a.task.task)?;
    let (tree, warnings) = read_tree(&a.tree, sim.library())?;
    for w in warnings {
        eprintln!("warning: {w}");
    }
    let mut scorer = sim.scorer(None);
    let mut episode = sim.start(&tree)?;
    let mut log = a
        .logs
        .any()
        .then(|| Recorder::new(&tree, sim.library(), episode.executor_mut(), now_us()));
    let groot = a
        .groot
        .map(|port| Groot2Publisher::bind(&tree, sim.library(), port, 1))
        .transpose()?;
    if let Some(groot) = &groot {
        episode.executor_mut().observe(Some(groot.observer()));
    }
    let stdin = std::io::stdin();
    let mut frames = vec![("start".to_string(), episode.world().sim_state().clone())];
    let mut last_held = None;
    while episode.end().is_none() {
        if groot.is_some() && a.step && stdin.lock().read_line(&mut String::new())? == 0 {
            break;
        }
        episode.tick()?;
        if let Some(log) = &mut log {
            let transitions = episode.executor_mut().take_transitions();
            let time = (episode.ticks() - 1) * u64::from(MSEC_PER_TICK) * 1000;
            log.add(&transitions, time);
        }
        if groot.is_some() && !a.step {
            // In real time, so Groot2 shows each tick: 200 ms of the world's clock.
            std::thread::sleep(std::time::Duration::from_millis(MSEC_PER_TICK.into()));
        }
        scorer.observe(&episode.observation());
        let state = episode.world().sim_state();
        if a.trace {
            let r = episode.report();
            let running = r.running_action.and_then(|i| {
                tree.root()
                    .preorder()
                    .get(i)
                    .and_then(|n| n.as_leaf())
                    .map(|l| l.behavior.clone())
            });
            let failures: Vec<&str> = r.failures.iter().map(|f| f.message.as_str()).collect();
            let b = state.world.base.to_array();
            eprintln!(
                "tick {:3} root {:7} running {:10} base ({:5.2}, {:5.2}, {:5.2}) held {:12} {}",
                r.tick,
                r.root.map_or("-".into(), |s| s.to_string()),
                running.unwrap_or_default(),
                b[0],
                b[1],
                b[2],
                state.world.held.clone().unwrap_or_default(),
                failures.join("; ")
            );
        }
        // Key frames: every grasp and release, and the end.
        if state.world.held != last_held {
            last_held = state.world.held.clone();
            frames.push((format!("tick {}", episode.ticks()), state.clone()));
        }
    }
    frames.push((
        format!("end, tick {}", episode.ticks()),
        episode.world().sim_state().clone(),
    ));
    let physics_steps = episode.world().physics_steps();
    let report = scorer.finish_report();
    let normalised = sim
        .normaliser()
        .and_then(|n| n.normalise(report.true_score));
    let reached = report.true_goals.iter().filter(|g| g.holds).count();
    if let Some(log) = log {
        a.logs.write(&log.finish(), &tree, sim.library())?;
    }
    if let Some(path) = &a.svg {
        std::fs::write(path, strip_svg(sim.scene(), &frames, &sim.true_goals()))?;
    }
    let sampled = if a.scenes {
        Some(sampled_rows(&sim, &tree)?)
    } else {
        None
    };
    let sampled_normalised = sampled
        .as_ref()
        .and_then(|(_, t)| sim.normaliser().and_then(|n| n.normalise(*t)));
    if a.json.json {
        let mut out = json!({
            "task": sim.scene().name,
            "score": report.score,
            "true_score": report.true_score,
            "net_score": report.net_score,
            "normalised": normalised,
            "success": report.success(),
            "goals_reached": reached,
            "goals": report.true_goals.len(),
            "ticks": report.ticks,
            "end": report.end,
            "size": tree.size(),
            "depth": tree.depth(),
            "breakdown": report.breakdown,
            "physics_steps": physics_steps,
        });
        if let Some((rows, true_score)) = &sampled {
            out["scenes"] = json!({
                "rows": rows,
                "true_score": true_score,
                "normalised": sampled_normalised,
            });
        }
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "task {}: {} ticks, ended by {:?}",
            sim.scene().name,
            report.ticks,
            report.end
        );
        println!(
            "score {:.2}   true score {:.2}   net score {:.2}",
            report.score, report.true_score, report.net_score
        );
        match normalised {
            Some(n) => println!(
                "normalised {n:.1} (0 = a two-node tree failing at once here, 100 = the study's best)"
            ),
            None => println!("normalised: no study figure for this task"),
        }
        println!("goals reached {reached} of {}:", report.true_goals.len());
        for g in &report.true_goals {
            println!("  [{}] {}", if g.holds { "x" } else { " " }, g.goal);
        }
        println!("breakdown:");
        for (k, v) in &report.breakdown {
            println!("  {k:15} {v:10.2}");
        }
        if let Some((rows, true_score)) = &sampled {
            println!("sampled scenes ({}):", rows.len());
            for r in rows {
                println!(
                    "  {:24} true score {:10.2}  goals {}  ticks {:3}  {}",
                    r.scene,
                    r.true_score,
                    r.goals_reached,
                    r.ticks,
                    r.first_failure.as_deref().unwrap_or("")
                );
            }
            let n = sampled_normalised.map_or(String::new(), |n| format!(", normalised {n:.1}"));
            println!("over the sampled scenes: true score {true_score:.2}{n}");
        }
    }
    Ok(())
}

fn main() {
    bt_examples::cli::main("simulate", run);
}

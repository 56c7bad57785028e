//! GP, fixed-structure GP, BO or random search under an evaluation budget, printing the
//! curve of the best normalised true score against evaluations.
//!
//! `cargo run --release --example optimise -- [--task NAME] [--method gp|gp-fixed|bo|bo-study|random]
//! [--start planned|perturbed] [--evaluations N] [--seed S] [--perturbed K]
//! [--fewest-moved K] [--json]`
//!
//! `planned`: the task's goal sentence, parsed and planned. `perturbed`: the task's reference
//! solution with every continuous parameter moved by one Gaussian step of its sigma
//! (generator seeded with 1000 + S), to measure how much of the lost score a method recovers.
//! `bo` is bt-bo's defaults (trust region, ARD kernel); `bo-study` the study's design
//! (uniform candidates, isotropic kernel); `--perturbed K` sets how many coordinates a
//! trust-region candidate moves on average, `--fewest-moved K` the low end of a log-uniform
//! draw of that count per candidate.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_core::goals::GoalTranslator;
use bt_core::prelude::*;
use bt_core::suggester::DriverEvent;
use bt_examples::cli::{self, JsonArg, SeedArg, TaskArg, ThreadsArg};
use bt_gp::{Gp, GpParams, leaves_for};
use bt_llm::OfflineGoalParser;
use bt_planner::{Planner, PlannerParams, expansion};
use bt_sim::{PlanningWorld, TaskSimulator};
use bt_sim::{planned_defaults, scene_info};
use serde_json::json;
use std::sync::Arc;

/// GP, fixed-structure GP, BO or random search, with the curve of the best score.
#[derive(Debug, clap::Parser)]
#[command(name = "optimise")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// The optimiser.
    #[arg(long, default_value = "gp", value_parser = ["gp", "gp-fixed", "bo", "bo-study", "random"])]
    method: String,
    /// Where it starts: the planned tree or the perturbed reference solution.
    #[arg(long, default_value = "planned", value_parser = ["planned", "perturbed"])]
    start: String,
    /// Evaluation budget in episodes.
    #[arg(long, default_value_t = 2000)]
    evaluations: u64,
    #[command(flatten)]
    seed: SeedArg,
    #[command(flatten)]
    threads: ThreadsArg,
    /// BO's expected number of coordinates a trust-region candidate moves.
    #[arg(long, default_value_t = 20.0)]
    perturbed: f64,
    /// BO's fewest expected moved coordinates: each candidate draws its count
    /// log-uniformly between this and --perturbed (default: --perturbed).
    #[arg(long)]
    fewest_moved: Option<f64>,
    #[command(flatten)]
    json: JsonArg,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let (method, start_from, budget, seed, as_json, perturbed) = (
        a.method.clone(),
        a.start.clone(),
        a.evaluations,
        a.seed.seed,
        a.json.json,
        a.perturbed,
    );
    let sim = TaskSimulator::load(&a.task.task)?;
    let scene = Arc::new(sim.scene().clone());
    let library = NodeLibrary::study();
    let goals = OfflineGoalParser.translate(&scene.goal_text, &scene_info(&scene))?;
    let goal_tree = BehaviorTree::new(Node::sequence(goals.conditions))?;
    let defaults = planned_defaults(&scene);
    let (start, reference) = match start_from.as_str() {
        "planned" => {
            let planner = Planner::new(&library, PlannerParams::default().check()?, &defaults);
            (
                planner
                    .plan(&goal_tree, &mut || PlanningWorld::new(scene.clone()))?
                    .tree,
                None,
            )
        }
        "perturbed" => {
            let path = format!(
                "{}/../bt-sim/tasks/solutions/{}.bt",
                env!("CARGO_MANIFEST_DIR"),
                scene.name
            );
            let reference = import(
                &std::fs::read_to_string(&path)?,
                &library,
                Format::StringForm,
                &Origin::File(path),
            )?
            .tree;
            (
                bt_examples::perturbed(&reference, &library, 1000 + seed),
                Some(reference),
            )
        }
        other => bail!("--start must be planned or perturbed, not {other:?}"),
    };
    let normaliser = sim.normaliser();
    let norm = |s: &Score| {
        s.metrics
            .get("true_score")
            .and_then(|t| normaliser.and_then(|n| n.normalise(*t)))
    };
    let score_of = |t: &BehaviorTree| sim.episode(t, &mut sim.scorer(Some(&goal_tree)));
    let start_score = score_of(&start)?;
    let reference_score = reference.as_ref().map(score_of).transpose()?;
    let make_scorer = || sim.scorer(Some(&goal_tree));
    let mut suggester: Box<dyn Suggester + '_> = match method.as_str() {
        "gp" | "gp-fixed" => {
            let params = GpParams::study()
                .seed(seed)
                .threads(a.threads.threads)
                .fixed_structure(method == "gp-fixed")
                .check()?;
            let lib2 = library.clone();
            let defaults2 = planned_defaults(&scene);
            Box::new(
                Gp::new(
                    params,
                    library.clone(),
                    &sim,
                    make_scorer,
                    leaves_for(&library, &start),
                )
                .with_planned_subtrees(Box::new(move |leaf: &Leaf| {
                    expansion(&lib2, leaf, &defaults2)
                })),
            )
        }
        "bo" | "bo-study" => Box::new(bt_bo::Bo::new(
            bt_bo::BoParams::default()
                .seed(seed)
                .trust_region(method == "bo")
                .ard(method == "bo")
                .perturbed(perturbed)
                .fewest_moved(a.fewest_moved.unwrap_or(perturbed))
                .check()?,
            library.clone(),
            &sim,
            make_scorer,
        )),
        "random" => Box::new(bt_bo::Bo::random_search(
            bt_bo::BoParams::default().seed(seed).check()?,
            library.clone(),
            &sim,
            make_scorer,
        )),
        other => bail!("--method must be gp, gp-fixed, bo, bo-study or random, not {other:?}"),
    };
    // The curve: after every step, the best so far.
    let mut curve: Vec<(u64, f64, Option<f64>)> = Vec::new();
    let mut best_now: Option<(f64, Option<f64>)> = None;
    let clock = std::time::Instant::now();
    let run = {
        let mut observer = |e: &DriverEvent<'_>| match e {
            DriverEvent::Improved { candidate, .. } => {
                best_now = Some((candidate.score.value, norm(&candidate.score)))
            }
            DriverEvent::Step { evaluations, .. } => {
                if let Some((s, n)) = best_now
                    && curve.last().is_none_or(|c| c.1 != s)
                {
                    curve.push((*evaluations, s, n));
                }
            }
            _ => {}
        };
        Driver::new(Budget::default().evaluations(budget))
            .observe(&mut observer)
            .run(&mut *suggester, &start)?
    };
    let best = run.best.context("no tree")?;
    let recovered = reference_score
        .as_ref()
        .map(|r| (best.score.value - start_score.value) / (r.value - start_score.value));
    if as_json {
        let out = json!({
            "task": scene.name, "method": method, "start": start_from, "seed": seed,
            "evaluations": run.evaluations, "seconds": clock.elapsed().as_secs_f64(),
            "start_score": start_score.value, "start_normalised": norm(&start_score),
            "reference_score": reference_score.as_ref().map(|r| r.value),
            "best_score": best.score.value, "best_normalised": norm(&best.score), "recovered": recovered,
            "size": best.tree.size(),
            "curve": curve.iter().map(|(e, s, n)| json!({"evaluations": e, "score": s, "normalised": n})).collect::<Vec<_>>(),
            "tree": export(&best.tree, &library, Format::StringForm),
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!(
            "{} {method} from {start_from}, seed {seed}: {} evaluations in {:.1} s",
            scene.name,
            run.evaluations,
            clock.elapsed().as_secs_f64()
        );
        println!(
            "  start: score {:.2}, normalised {}",
            start_score.value,
            norm(&start_score).map_or("-".into(), |n| format!("{n:.1}"))
        );
        for (e, s, n) in &curve {
            println!(
                "  {e:6} evaluations: best score {s:10.2}, normalised {}",
                n.map_or("-".into(), |n| format!("{n:.1}"))
            );
        }
        if let (Some(r), Some(f)) = (&reference_score, recovered) {
            println!(
                "  reference score {:.2}; recovered {:.0} % of the lost score",
                r.value,
                100.0 * f
            );
        }
        println!(
            "best tree ({} nodes): {}",
            best.tree.size(),
            export(&best.tree, &library, Format::StringForm)
        );
    }
    Ok(())
}

fn main() {
    bt_examples::cli::main("optimise", run);
}

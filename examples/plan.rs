//! Goals from text, a back-chaining plan, and resolution of failed plans.
//!
//! `cargo run --release --example plan -- [--task NAME] [--goals "TEXT" | --goals-file FILE]
//! [--resolver offline|llm] [--json]`
//!
//! With `--resolver llm` the language model comes from `BETR_LLM_BASE_URL`, `BETR_LLM_MODEL`
//! and `OPENAI_API_KEY`; `BETR_LLM_RECORD=FILE` records its exchanges, `BETR_LLM_REPLAY=FILE`
//! answers from a recording instead.

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use anyhow::{Context, bail};
use bt_core::goals::{GoalTranslator, Resolver};
use bt_core::prelude::*;
use bt_examples::cli::{self, JsonArg, TaskArg};
use bt_llm::{
    LanguageModel, LlmResolver, OfflineGoalParser, OfflineResolver, OpenAiClient, OpenAiConfig,
    Recorder, Replayer,
};
use bt_planner::{Planner, PlannerParams, plan_and_resolve};
use bt_sim::{PlanningWorld, TaskSimulator};
use bt_sim::{planned_defaults, scene_info};
use serde_json::json;
use std::path::PathBuf;
use std::sync::Arc;

fn language_model() -> anyhow::Result<Box<dyn LanguageModel>> {
    if let Ok(path) = std::env::var("BETR_LLM_REPLAY") {
        return Ok(Box::new(Replayer::from_path(std::path::Path::new(&path))?));
    }
    let config = OpenAiConfig::from_env().context(
        "--resolver llm needs BETR_LLM_BASE_URL and BETR_LLM_MODEL (or BETR_LLM_REPLAY)",
    )?;
    let client = OpenAiClient::new(config)?;
    Ok(match std::env::var("BETR_LLM_RECORD") {
        Ok(path) => Box::new(Recorder::new(client, std::path::Path::new(&path))),
        Err(_) => Box::new(client),
    })
}

/// Goals from text, a back-chaining plan, and resolution of failed plans.
#[derive(Debug, clap::Parser)]
#[command(name = "plan")]
struct Args {
    #[command(flatten)]
    task: TaskArg,
    /// The goal in words (default: the task's own sentence).
    #[arg(long, conflicts_with = "goals_file")]
    goals: Option<String>,
    /// A file holding the goal in words.
    #[arg(long)]
    goals_file: Option<PathBuf>,
    /// Who resolves a failed plan: offline (the rule-based resolver) or llm.
    #[arg(long, default_value = "offline", value_parser = ["offline", "llm"])]
    resolver: String,
    #[command(flatten)]
    json: JsonArg,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[]);
    let goals = match &a.goals_file {
        Some(path) => Some(
            std::fs::read_to_string(path)
                .with_context(|| format!("cannot read {}", path.display()))?,
        ),
        None => a.goals.clone(),
    };
    let (resolver, as_json) = (a.resolver.clone(), a.json.json);
    let sim = TaskSimulator::load(&a.task.task)?;
    let scene = Arc::new(sim.scene().clone());
    let info = scene_info(&scene);
    let library = NodeLibrary::study();
    // 1. Goals: the text (or the task's own sentence) through the offline parser.
    let text = goals.unwrap_or_else(|| scene.goal_text.clone());
    let proposal = OfflineGoalParser.translate(&text, &info)?;
    for r in &proposal.unparsed {
        eprintln!("not understood {:?}: {}", r.line, r.reason);
    }
    for r in &proposal.rejected {
        eprintln!("refused {:?}: {}", r.line, r.reason);
    }
    for r in &proposal.ambiguous {
        eprintln!(
            "ambiguous {:?}: read {}, not {}",
            r.line,
            r.chosen,
            r.alternatives.join(" or ")
        );
    }
    anyhow::ensure!(
        !proposal.conditions.is_empty(),
        "no goal conditions in {text:?}"
    );
    let seed = BehaviorTree::new(Node::sequence(proposal.conditions.clone()))?;
    let goal_texts: Vec<String> = seed
        .root()
        .children()
        .iter()
        .map(|c| {
            export(
                &BehaviorTree::new(c.clone()).unwrap_or_else(|_| seed.clone()),
                &library,
                Format::StringForm,
            )
        })
        .collect();
    // 2. Plan, resolving failed actions.
    let defaults = planned_defaults(&scene);
    let planner = Planner::new(&library, PlannerParams::default().check()?, &defaults);
    let mut offline = OfflineResolver;
    let mut llm;
    let resolver: &mut dyn Resolver = match resolver.as_str() {
        "offline" => &mut offline,
        "llm" => {
            llm = LlmResolver::new(language_model()?, library.clone());
            &mut llm
        }
        other => bail!("--resolver must be offline or llm, not {other:?}"),
    };
    let held = |w: &PlanningWorld| w.sim_state().world.held.clone();
    let resolved = plan_and_resolve(
        &planner,
        &seed,
        &mut || PlanningWorld::new(scene.clone()),
        &held,
        Some(resolver),
        &info,
        &goal_texts,
    )?;
    // 3. Score the planned tree in physics, over the scenes the task is scored in (the
    //    scene itself, or its sampled variations: a plan made in one must hold in all).
    let scored =
        TaskSimulator::sampled(&scene)?.episode(&resolved.tree, &mut sim.scorer(Some(&seed)))?;
    let true_score = scored.true_score();
    let true_goals = scored.truth.as_ref().map_or(&scored.goals, |t| &t.goals);
    let normalised = sim.normaliser().and_then(|n| n.normalise(true_score));
    let scenes = scene.sampling.map_or(1, |s| s.scenes);
    let tree_text = export(&resolved.tree, &library, Format::StringForm);
    let reached = true_goals.iter().filter(|g| g.holds).count();
    if as_json {
        let rounds: Vec<_> = resolved
            .rounds
            .iter()
            .map(|r| json!({"round": r.round, "action": r.action, "message": r.message, "inserted": r.inserted, "rejected": r.rejected.iter().map(|x| json!({"line": x.line, "reason": x.reason})).collect::<Vec<_>>()}))
            .collect();
        let out = json!({
            "task": scene.name, "goals": goal_texts, "unparsed": proposal.unparsed,
            "ambiguous": proposal.ambiguous, "rejected": proposal.rejected, "rounds": rounds, "tree": tree_text,
            "planned": resolved.plan.status == Some(Status::Success), "reordered": resolved.plan.reordered,
            "true_score": true_score, "normalised": normalised, "goals_reached": reached,
            "success": scored.reaches_goals(), "kept_seed": resolved.kept_seed, "scenes": scenes,
        });
        println!("{}", serde_json::to_string_pretty(&out)?);
    } else {
        println!("goals:");
        for g in &goal_texts {
            println!("  {g}");
        }
        for r in &resolved.rounds {
            println!(
                "round {}: {} failed ({}); inserted {:?}",
                r.round, r.action, r.message, r.inserted
            );
        }
        for m in &resolved.plan.reordered {
            println!("moved in front of the goal it would undo: {m}");
        }
        println!(
            "planned tree ({} nodes):\n  {tree_text}",
            resolved.tree.size()
        );
        let over = if scenes > 1 {
            format!(" (over the {scenes} sampled scenes; a goal counts where it holds in all)")
        } else {
            String::new()
        };
        println!(
            "in physics{over}: true score {true_score:.2}, normalised {}, goals reached {reached} of {}",
            normalised.map_or("-".into(), |n| format!("{n:.1}")),
            true_goals.len()
        );
    }
    Ok(())
}

fn main() {
    bt_examples::cli::main("plan", run);
}

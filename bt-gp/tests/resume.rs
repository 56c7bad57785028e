//! Resumed episodes are whole episodes: every child GP breeds on every shipped task is run
//! twice, resumed from its parent's recording and from tick 0, and the two must give the
//! same score (every term, bit for bit) and end in the same state; and the replay must
//! save physics, or the test proves nothing.

#![allow(
    clippy::panic,
    clippy::unwrap_used,
    clippy::print_stderr,
    reason = "tests fail by panicking; the figures are printed for the docs"
)]
use bt_core::prelude::*;
use bt_core::simulator::TracedRun;
use bt_gp::{Gp, GpParams, leaves_for};
use bt_sim::{PhysicsEpisode, TaskSimulator};
use std::sync::Mutex;

/// What the checking simulator saw.
#[derive(Debug, Default)]
struct Tally {
    episodes: u64,
    with_parent: u64,
    replayed: u64,
    simulated: u64,
    full_ticks: u64,
    rewound: u64,
    steps: u64,
    full_steps: u64,
    at_tick_1: u64,
    mismatches: Vec<String>,
    /// The most traces GP held after a generation, and their estimated bytes.
    traces: u64,
    trace_bytes: u64,
}

/// A simulator that runs each traced episode both ways and compares them.
struct Checking<'a> {
    sim: &'a TaskSimulator,
    tally: Mutex<Tally>,
}

impl Checking<'_> {
    /// A whole episode from tick 0: its score and the state it ended in.
    fn full(&self, tree: &BehaviorTree) -> Result<(Score, WorldState, u64, u64), CoreError> {
        let mut scorer = self.sim.scorer(None);
        let score = self.sim.episode(tree, &mut scorer)?;
        let mut ep = self.sim.start(tree)?;
        while ep.end().is_none() {
            ep.tick()?;
        }
        let steps = ep.world().physics_steps();
        Ok((
            score,
            ep.world().sim_state().world.clone(),
            ep.ticks(),
            steps,
        ))
    }
}

impl Simulator for Checking<'_> {
    type Episode = PhysicsEpisode;

    fn start(&self, tree: &BehaviorTree) -> Result<PhysicsEpisode, CoreError> {
        self.sim.start(tree)
    }

    fn check_leaf(&self, leaf: &Leaf) -> Result<(), CoreError> {
        self.sim.check_leaf(leaf)
    }

    fn traced_episode(
        &self,
        tree: &BehaviorTree,
        parent: Option<&Trace>,
        record: bool,
        scorer: &mut dyn Scorer,
    ) -> TracedRun {
        let resumed = self.sim.resumed_episode(tree, parent, record, scorer);
        let full = self.full(tree);
        let mut t = self.tally.lock().unwrap();
        t.episodes += 1;
        t.with_parent += u64::from(parent.is_some());
        let text = export(tree, self.sim.library(), Format::StringForm);
        let (run, mismatch) = match (resumed, full) {
            (Ok((score, trace, stats)), Ok((whole, end, ticks, steps))) => {
                t.steps += stats.steps;
                t.full_steps += steps;
                t.replayed += stats.replayed;
                t.simulated += stats.simulated;
                t.rewound += stats.rewound;
                t.at_tick_1 += u64::from(stats.diverged_at == 1);
                t.full_ticks += ticks;
                let state = trace.as_ref().and_then(TaskSimulator::recorded_end);
                let mismatch = if format!("{score:?}") != format!("{whole:?}") {
                    Some(format!("score {score:?}\n  whole {whole:?}"))
                } else if state != Some(&end) {
                    Some(format!("end state {state:?}\n  whole {end:?}"))
                } else if stats.replayed + stats.simulated != ticks {
                    Some(format!("{stats:?} for an episode of {ticks} ticks"))
                } else {
                    None
                };
                (
                    TracedRun {
                        score: Ok(score),
                        trace,
                    },
                    mismatch,
                )
            }
            (Err(a), Err(b)) if a.to_string() == b.to_string() => (TracedRun::failed(a), None),
            (a, b) => (
                TracedRun::failed(CoreError::Method {
                    method: "test",
                    message: "mismatch".into(),
                }),
                Some(format!("{:?} vs {:?}", a.map(|r| r.0), b.map(|r| r.0))),
            ),
        };
        if let Some(m) = mismatch {
            t.mismatches.push(format!("{text}\n  {m}"));
        }
        run
    }
}

fn reference(sim: &TaskSimulator, task: &str) -> BehaviorTree {
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(path).unwrap();
    import(&text, sim.library(), Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

/// GP from `task`'s reference solution for `generations`, every episode checked.
fn check(task: &str, generations: u64) -> Tally {
    let sim = TaskSimulator::load(task).unwrap();
    let seed = reference(&sim, task);
    let checking = Checking {
        sim: &sim,
        tally: Mutex::default(),
    };
    let lib = NodeLibrary::study();
    let params = GpParams::study().seed(7).threads(2).check().unwrap();
    let mut gp = Gp::new(
        params,
        lib.clone(),
        &checking,
        || sim.scorer(None),
        leaves_for(&lib, &seed),
    );
    gp.init(&seed).unwrap();
    let (mut traces, mut bytes) = (0.0_f64, 0.0_f64);
    for _ in 0..generations {
        let report = gp.step().unwrap();
        traces = traces.max(report.metrics["traces"]);
        bytes = bytes.max(report.metrics["trace_bytes"]);
    }
    drop(gp);
    let mut t = checking.tally.into_inner().unwrap();
    (t.traces, t.trace_bytes) = (traces as u64, bytes as u64);
    t
}

#[test]
fn resumed_episodes_equal_whole_ones_on_every_task() {
    let generations = std::env::var("BETR_RESUME_GENERATIONS")
        .ok()
        .and_then(|g| g.parse().ok())
        .unwrap_or(32);
    for task in [
        "cubes_and_bowl",
        "tableware",
        "trashpicking",
        "lidded_bin",
        "tower",
        "two_settings",
        "robust_cubes",
        "demo",
    ] {
        let t = check(task, generations);
        eprintln!(
            "resume {task}: {} episodes, {} from a parent; ticks replayed {}, simulated {}, \
             whole episodes {} ({:.1} % simulated; {} rewound; {} diverged in tick 1); \
             physics steps {} of {} ({:.1} %); at most {} traces, {:.1} MB",
            t.episodes,
            t.with_parent,
            t.replayed,
            t.simulated,
            t.full_ticks,
            100.0 * t.simulated as f64 / t.full_ticks.max(1) as f64,
            t.rewound,
            t.at_tick_1,
            t.steps,
            t.full_steps,
            100.0 * t.steps as f64 / t.full_steps.max(1) as f64,
            t.traces,
            t.trace_bytes as f64 / 1e6
        );
        assert!(
            t.mismatches.is_empty(),
            "{task}: {} of {} episodes differ; first:\n{}",
            t.mismatches.len(),
            t.episodes,
            t.mismatches[0]
        );
        assert!(t.episodes >= 100 * generations / 4, "{task}: {t:?}");
        // The store: the population's traces only, once a generation is over.
        assert!(
            t.traces > 0 && t.traces <= 32,
            "{task}: {} traces",
            t.traces
        );
        assert!(
            t.replayed > t.simulated / 10,
            "{task}: resuming saved almost nothing: {t:?}"
        );
    }
}

/// GP's populations after `generations` on `sim`, with scores as text (bit for bit), and the
/// most traces it held.
fn populations<S: Simulator>(
    sim: &S,
    scorer: impl Fn() -> bt_score::StudyScorer + Sync,
    seed: &BehaviorTree,
    resume: bool,
    generations: u64,
) -> (Vec<String>, f64) {
    let lib = NodeLibrary::study();
    let params = GpParams::study()
        .seed(3)
        .threads(2)
        .resume(resume)
        .check()
        .unwrap();
    let mut gp = Gp::new(params, lib.clone(), sim, scorer, leaves_for(&lib, seed));
    gp.init(seed).unwrap();
    let mut traces = 0.0_f64;
    let mut seen = Vec::new();
    for _ in 0..generations {
        traces = traces.max(gp.step().unwrap().metrics["traces"]);
        seen.extend(
            gp.population()
                .iter()
                .map(|m| format!("{} {:?}", m.key, m.score)),
        );
    }
    (seen, traces)
}

#[test]
fn a_run_over_sampled_scenes_is_the_same_with_and_without_resuming() {
    let scene = bt_sim::Scene::load("robust_cubes").unwrap();
    let sims = TaskSimulator::sampled(&scene).unwrap();
    let one = TaskSimulator::new(scene);
    let seed = reference(&one, "robust_cubes");
    let scorer = || one.scorer(None);
    let (resumed, traces) = populations(&sims, scorer, &seed, true, 6);
    let (whole, none) = populations(&sims, scorer, &seed, false, 6);
    assert!(
        traces > 0.0 && none == 0.0,
        "traces held: {traces} and {none}"
    );
    assert_eq!(resumed.len(), whole.len());
    for (a, b) in resumed.iter().zip(&whole) {
        assert_eq!(a, b);
    }
}

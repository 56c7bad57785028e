//! GP on the study's tasks: determinism across runs and thread counts, the genome, locked
//! nodes, the fitness cache, the leaves' domains, change-node, an exact evaluation budget,
//! a language model's tree in the population, and that it improves a seed.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_core::suggester::DriverEvent;
use bt_gp::{Genome, Gp, GpParams, leaves_for};
use bt_sim::TaskSimulator;

fn reference(sim: &TaskSimulator, task: &str) -> BehaviorTree {
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    import(
        &std::fs::read_to_string(path).unwrap(),
        sim.library(),
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree
}

/// GP with `params` over the study library, scored against the ground truth, its "add"
/// leaves from `seed`.
fn gp_with<'s>(
    sim: &'s TaskSimulator,
    seed: &BehaviorTree,
    params: GpParams,
) -> Gp<'s, TaskSimulator, impl Fn() -> bt_score::StudyScorer + Sync + 's> {
    let lib = NodeLibrary::study();
    let leaves = leaves_for(&lib, seed);
    Gp::new(
        params.check().unwrap(),
        lib,
        sim,
        || sim.scorer(None),
        leaves,
    )
}

fn gp_run(
    sim: &TaskSimulator,
    seed: &BehaviorTree,
    gp_seed: u64,
    threads: usize,
    generations: u64,
) -> (Candidate, Vec<String>) {
    let params = GpParams::study()
        .seed(gp_seed)
        .threads(threads)
        .population(12)
        .mutation_parents(5);
    let mut gp = gp_with(sim, seed, params);
    let run = Driver::new(Budget::default().iterations(generations))
        .run(&mut gp, seed)
        .unwrap();
    let keys = gp.population().iter().map(|m| m.key.clone()).collect();
    (run.best.unwrap(), keys)
}

#[test]
fn gp_is_deterministic_on_any_thread_count_and_improves_the_seed() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let seed = reference(&sim, "trashpicking");
    let (a, pa) = gp_run(&sim, &seed, 7, 1, 4);
    let (b, pb) = gp_run(&sim, &seed, 7, 2, 4);
    assert_eq!(pa, pb, "same population on 1 and 2 threads");
    assert_eq!(a.score.value.to_bits(), b.score.value.to_bits());
    let seed_score = sim.episode(&seed, &mut sim.scorer(None)).unwrap().value;
    assert!(
        a.score.value >= seed_score,
        "the planned seed is kept, so the best never gets worse"
    );
    let (c, _) = gp_run(&sim, &seed, 8, 2, 4);
    assert!(
        pa != gp_run(&sim, &seed, 8, 2, 4).1 || c.score.value != a.score.value,
        "another seed, another run"
    );
}

#[test]
fn gp_children_keep_locked_nodes_and_the_grammar() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let mut seed = reference(&sim, "cubes_and_bowl");
    // Lock the second subtask's goal and its place action.
    let goal = seed.root().children()[1].children()[0].id();
    let place = seed.root().children()[1].children()[1]
        .children()
        .last()
        .unwrap()
        .id();
    seed.set_locked(goal, true).unwrap();
    seed.set_locked(place, true).unwrap();
    let mut gp = gp_with(
        &sim,
        &seed,
        GpParams::study().population(16).mutation_parents(6),
    );
    Driver::new(Budget::default().iterations(3))
        .run(&mut gp, &seed)
        .unwrap();
    let grammar = bt_core::grammar::Grammar::default();
    for m in gp.population() {
        assert!(
            grammar.is_valid(&m.tree, &seed),
            "{}: {:?}",
            m.key,
            grammar.violations(&m.tree, &seed)
        );
        assert!(m.tree.size() >= 5);
        let lib = NodeLibrary::study();
        assert_eq!(
            export(&m.tree.trimmed(), &lib, Format::StringForm),
            m.key,
            "children are trimmed: no one-child chains, no nesting of one kind"
        );
    }
    // Fixed structure: only the numbers change.
    let params = GpParams::study()
        .population(8)
        .mutation_parents(4)
        .fixed_structure(true);
    let mut gp = gp_with(&sim, &seed, params);
    Driver::new(Budget::default().iterations(2))
        .run(&mut gp, &seed)
        .unwrap();
    let lib = NodeLibrary::study();
    let shape = bt_core::param_vector::structure_key(&seed, &lib);
    assert!(
        gp.population()
            .iter()
            .all(|m| bt_core::param_vector::structure_key(&m.tree, &lib) == shape)
    );
}

#[test]
fn the_genome_round_trips_and_counts_like_the_study() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let t = reference(&sim, "cubes_and_bowl");
    let g = Genome::from_tree(&t);
    assert_eq!(g.size(), t.size());
    assert_eq!(g.depth(), t.depth());
    assert_eq!(g.to_tree().unwrap(), t.renumbered());
    assert!(Genome(vec![bt_gp::Token::Up]).to_tree().is_err());
}

/// A lock protects what a node holds. With the first subtree's Fallback locked,
/// 2,000 GP evaluations never swap, delete, add or change anything inside it.
#[test]
fn a_locked_subtree_survives_2000_gp_evaluations_unchanged() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let mut seed = reference(&sim, "cubes_and_bowl");
    let first = seed.root().children()[0].clone();
    assert!(
        first.children().len() >= 2,
        "a Fallback over its goal and plan"
    );
    seed.set_locked(first.id(), true).unwrap();
    let text = |n: &Node| {
        export(
            &BehaviorTree::new(n.clone()).unwrap(),
            &lib,
            Format::StringForm,
        )
    };
    let want = text(&first);
    let mut gp = gp_with(&sim, &seed, GpParams::study().seed(7));
    let mut seen = 0usize;
    let mut every_best = |e: &DriverEvent<'_>| {
        if let DriverEvent::Improved { candidate, .. } = e {
            seen += 1;
            assert!(bt_core::grammar::locks_kept(&candidate.tree, &seed));
        }
    };
    let run = Driver::new(Budget::default().evaluations(2000))
        .observe(&mut every_best)
        .run(&mut gp, &seed)
        .unwrap();
    assert_eq!(run.evaluations, 2000);
    assert!(seen >= 1);
    for m in gp.population() {
        assert!(bt_core::grammar::locks_kept(&m.tree, &seed), "{}", m.key);
        // Additions beside it are allowed, so it need not be the first child any more.
        let kept = m
            .tree
            .root()
            .preorder()
            .into_iter()
            .find(|n| n.is_locked())
            .unwrap();
        assert_eq!(text(kept), want, "the locked subtree is unchanged");
    }
}

#[test]
fn a_small_fitness_cache_changes_the_cost_not_the_run() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let seed = reference(&sim, "cubes_and_bowl");
    let run = |cache: usize| {
        let params = GpParams::study().seed(5).population(12).mutation_parents(5);
        let mut gp = gp_with(&sim, &seed, params.cache_size(cache));
        gp.init(&seed).unwrap();
        let mut evaluations = 0;
        let mut last = std::collections::BTreeMap::new();
        for _ in 0..25 {
            let report = gp.step().unwrap();
            evaluations += report.evaluations;
            assert!(report.metrics["cache_size"] <= cache as f64, "{report:?}");
            last = report.metrics;
        }
        let keys: Vec<String> = gp.population().iter().map(|m| m.key.clone()).collect();
        (keys, gp.best().unwrap().score.value, evaluations, last)
    };
    let (big_keys, big_best, big_evals, big) = run(20_000);
    let (small_keys, small_best, small_evals, small) = run(8);
    let (none_keys, _, none_evals, none) = run(0);
    // The same trees get the same scores whether looked up or simulated again.
    assert_eq!(big_keys, small_keys);
    assert_eq!(big_keys, none_keys);
    assert_eq!(big_best.to_bits(), small_best.to_bits());
    // Fewer hits cost more episodes; the elites kept each generation are the hits.
    assert!(
        big_evals < small_evals && small_evals <= none_evals,
        "{big_evals} {small_evals} {none_evals}"
    );
    assert!(
        big["cache_hit_rate"] > small["cache_hit_rate"],
        "{big:?} {small:?}"
    );
    assert_eq!(none["cache_size"], 0.0);
    assert_eq!(none["cache_hit_rate"], 0.0);
    assert!(big["cache_size"] > 8.0);
}

/// Delegates to a task's simulator and keeps every tree it is asked to run.
struct Watched {
    sim: TaskSimulator,
    started: std::sync::Mutex<Vec<BehaviorTree>>,
}

impl Simulator for Watched {
    type Episode = <TaskSimulator as Simulator>::Episode;
    fn start(&self, tree: &BehaviorTree) -> Result<Self::Episode, CoreError> {
        self.started.lock().unwrap().push(tree.clone());
        self.sim.start(tree)
    }
    fn check_leaf(&self, leaf: &Leaf) -> Result<(), CoreError> {
        self.sim.check_leaf(leaf)
    }
}

#[test]
fn gp_never_simulates_a_leaf_outside_its_objects_domain() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let grasp_bowl = Leaf::action(
        "grasp",
        [("target_object", ParamValue::Object("bowl".into()))],
    );
    let refused = sim.check_leaf(&grasp_bowl).unwrap_err().to_string();
    assert!(
        refused.contains("bowl") && refused.contains("Movable"),
        "{refused}"
    );
    let seed = reference(&sim, "cubes_and_bowl");
    let leaves = leaves_for(&lib, &seed);
    assert!(
        leaves.contains(&grasp_bowl),
        "the seed's objects alone allow it"
    );
    let watched = Watched {
        sim,
        started: std::sync::Mutex::new(Vec::new()),
    };
    let params = GpParams::study().population(16).mutation_parents(6);
    let mut gp = Gp::new(
        params.check().unwrap(),
        lib,
        &watched,
        || watched.sim.scorer(None),
        leaves,
    );
    Driver::new(Budget::default().iterations(6))
        .run(&mut gp, &seed)
        .unwrap();
    let started = watched.started.lock().unwrap();
    assert!(started.len() > 50, "{} episodes", started.len());
    for t in started.iter() {
        for n in t.root().preorder() {
            if let Some(l) = n.as_leaf() {
                assert!(watched.sim.check_leaf(l).is_ok(), "simulated {l:?}");
            }
        }
    }
}

#[test]
fn change_node_turns_one_node_into_another_of_its_kind() {
    use rand::SeedableRng;
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    let mut seed = reference(&sim, "cubes_and_bowl");
    let locked = seed.root().children()[0].children()[0].id();
    seed.set_locked(locked, true).unwrap();
    let leaves = leaves_for(&lib, &seed);
    let mut rng = rand::rngs::SmallRng::seed_from_u64(3);
    let (mut leaf_changes, mut control_changes) = (0, 0);
    for _ in 0..200 {
        let Some(t) = bt_gp::change_node(&seed, &mut rng, &leaves) else {
            continue;
        };
        let (a, b) = (seed.root().preorder(), t.root().preorder());
        assert_eq!(a.len(), b.len(), "one node changes, the shape stays");
        let changed: Vec<(&Node, &Node)> = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.kind() != y.kind())
            .map(|(x, y)| (*x, *y))
            .collect();
        assert_eq!(changed.len(), 1);
        let (before, after) = changed[0];
        assert_ne!(before.id(), seed.root().id());
        assert_ne!(before.id(), locked);
        match (before.kind(), after.kind()) {
            (NodeKind::Leaf(x), NodeKind::Leaf(y)) => {
                assert_eq!(x.kind, y.kind, "a condition stays a condition");
                leaf_changes += 1;
            }
            (NodeKind::Control(_), NodeKind::Control(_)) => control_changes += 1,
            other => panic!("changed across kinds: {other:?}"),
        }
    }
    assert!(leaf_changes > 0 && control_changes > 0);
    // Without leaves to draw from, only control nodes change.
    for _ in 0..50 {
        if let Some(t) = bt_gp::change_node(&seed, &mut rng, &[]) {
            let leaves_same = seed
                .root()
                .preorder()
                .iter()
                .zip(t.root().preorder())
                .all(|(x, y)| x.as_leaf() == y.as_leaf());
            assert!(leaves_same);
        }
    }
}

/// An evaluation budget is met exactly, not overshot by the last
/// generation (400 used to make 413), through the driver.
#[test]
fn gp_stops_at_its_evaluation_budget() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let seed = reference(&sim, "trashpicking");
    for budget in [1, 5, 37, 60] {
        let params = GpParams::study().seed(3).population(12).mutation_parents(5);
        let mut gp = gp_with(&sim, &seed, params);
        let run = Driver::new(Budget::default().evaluations(budget))
            .run(&mut gp, &seed)
            .unwrap();
        assert_eq!(run.evaluations, budget, "budget {budget}");
        assert_eq!(run.reason, StopReason::Evaluations);
        assert!(run.best.is_some());
    }
}

/// A language model's whole tree (a recorded answer, repaired: its last
/// parenthesis was missing) joins GP's population beside the seed and is counted.
#[test]
fn a_language_model_tree_joins_the_gp_population() {
    let sim = TaskSimulator::load("demo").unwrap();
    let lib = NodeLibrary::study();
    let answer = "Reasoning: grasp the ball, then place it in the area.\nTree:\n```\ns( f( \"red ball\" in \"goal area\"? s( grasp \"red ball\"! place \"red ball\" in \"goal area\"! ) )\n```";
    let written = bt_llm::parse_tree_answer(answer, &lib).unwrap();
    assert_eq!(written.repairs.len(), 2, "{:?}", written.repairs);
    let key = export(&written.tree, &lib, Format::StringForm);
    let seed = import(
        r#"s( "red ball" in "goal area"? )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let params = GpParams::study().population(6).mutation_parents(2);
    let mut gp = gp_with(&sim, &seed, params);
    assert!(
        gp.inject(&written.tree).is_err(),
        "before init there is no seed"
    );
    gp.init(&seed).unwrap();
    assert!(gp.inject(&written.tree).unwrap());
    let report = gp.step().unwrap();
    assert!(
        gp.population().iter().any(|m| m.key == key),
        "in the population"
    );
    assert_eq!(
        report.evaluations as usize,
        gp.population().len(),
        "every member was evaluated once"
    );
    assert_eq!(report.metrics["injected"], 1.0, "and reported as injected");
    // One name per meaning: the run's evaluations are the driver's; GP reports its
    // generation's own under another name.
    assert!(!report.metrics.contains_key("evaluations"), "{report:?}");
    assert_eq!(
        report.metrics["generation_evaluations"],
        report.evaluations as f64
    );
    // Garbage is refused with the reason.
    for bad in ["I cannot help with that.", "Tree:\ns( fly \"red ball\"! )"] {
        let e = bt_llm::parse_tree_answer(bad, &lib).unwrap_err();
        assert!(e.contains("no tree") || e.contains("refused"), "{bad}: {e}");
    }
}

/// The nodes of a user's robot (a foreign action and Nav2's RecoveryNode, inferred from
/// a BT.CPP file) are never changed: every child GP makes keeps them as they were, GP never
/// adds one, and BO gets none of their parameters.
#[test]
fn gp_and_bo_keep_the_nodes_of_the_users_robot() {
    use bt_core::format::import_inferring;
    use bt_core::testing::{FixedScorer, ScriptedSimulator, ScriptedWorld, scripted_library};
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="T"><ReactiveSequence>
        <C/><RecoveryNode number_of_retries="2"><Beep volume="0.5"/><A/></RecoveryNode><A/>
      </ReactiveSequence></BehaviorTree><TreeNodesModel>
        <Action ID="Beep"><input_port name="volume" type="double"/></Action>
      </TreeNodesModel></root>"#;
    let (read, libs) =
        import_inferring(xml, &scripted_library(), Format::Xml, &Origin::Code).unwrap();
    let (lib, seed) = (libs.extended, read.tree);
    let sim = ScriptedSimulator {
        library: lib.clone(),
        world: ScriptedWorld::new(),
        tick_limit: 20,
    };
    let leaves = leaves_for(&lib, &seed);
    assert!(leaves.iter().all(|l| l.behavior != "Beep"));
    let params = GpParams::study().seed(3).population(12).mutation_parents(5);
    let mut gp = Gp::new(
        params.check().unwrap(),
        lib.clone(),
        &sim,
        || FixedScorer::new(1.0),
        leaves,
    );
    Driver::new(Budget::default().evaluations(600))
        .run(&mut gp, &seed)
        .unwrap();
    let want = seed.foreign_nodes(&lib);
    assert_eq!(want.len(), 2);
    let mut changed = 0;
    for m in gp.population() {
        assert_eq!(m.tree.foreign_nodes(&lib), want, "{}", m.key);
        changed += usize::from(m.tree != seed);
    }
    assert!(changed > 0, "GP changed the rest of the tree");
    assert!(bt_core::param_vector::variables(&seed, &lib).is_empty());
}

/// The study's score minus a million per goal that holds: a scorer under which reaching goals
/// costs, so the two orders of GP's population part ways.
struct GoalsCost(bt_score::StudyScorer);

impl Scorer for GoalsCost {
    fn observe(&mut self, obs: &Observation<'_>) {
        self.0.observe(obs);
    }
    fn finish(&mut self) -> Score {
        let mut s = self.0.finish();
        s.value -= 1e6 * s.goals.iter().filter(|g| g.holds).count() as f64;
        s
    }
}

#[test]
fn goals_first_ranks_by_goals_reached_and_the_best_is_still_the_highest_score() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let seed = reference(&sim, "trashpicking");
    let held = |m: &bt_gp::Member| m.score.goals.iter().filter(|g| g.holds).count();
    // (goals_first, whether the first member reaches the most goals of the population)
    for (goals_first, most_first) in [(true, true), (false, false)] {
        let params = GpParams::study()
            .seed(2)
            .population(12)
            .mutation_parents(5)
            .goals_first(goals_first)
            .check()
            .unwrap();
        let lib = NodeLibrary::study();
        let leaves = leaves_for(&lib, &seed);
        let mut gp = Gp::new(params, lib, &sim, || GoalsCost(sim.scorer(None)), leaves);
        let run = Driver::new(Budget::default().iterations(3))
            .run(&mut gp, &seed)
            .unwrap();
        let pop = gp.population();
        let goals: Vec<usize> = pop.iter().map(held).collect();
        let (most, least) = (*goals.iter().max().unwrap(), *goals.iter().min().unwrap());
        assert!(most > least, "the population mixes goal counts: {goals:?}");
        assert_eq!(
            goals[0] == most,
            most_first,
            "goals_first {goals_first}: {goals:?}"
        );
        if goals_first {
            assert!(goals.windows(2).all(|w| w[0] >= w[1]), "{goals:?}");
        }
        let top = pop.iter().map(|m| m.score.value).fold(f64::MIN, f64::max);
        assert!(run.best.unwrap().score.value >= top, "best is by score");
    }
}

//! Tree model, edits, locks, the GP grammar, the driver loop, batch simulation and
//! auto-traits.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::grammar::{Grammar, Rule};
use bt_core::prelude::*;
use bt_core::simulator::EndRule;
use bt_core::suggester::CancelToken;
use bt_core::testing::{
    FixedScorer, Recorded, RecordingObserver, ScriptedSimulator, ScriptedWorld, random_tree,
};
use rand::SeedableRng;

fn parse(text: &str) -> BehaviorTree {
    import(
        text,
        &NodeLibrary::study(),
        Format::StringForm,
        &Origin::Code,
    )
    .expect("test tree parses")
    .tree
}

const PLAN: &str = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( grasp "red cube"! move to "yellow cube" (-0.4, 0.0) 0.0! place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;

#[test]
fn edits_keep_ids_and_refuse_bad_changes() {
    let lib = NodeLibrary::study();
    let mut t = parse(PLAN);
    let ids: Vec<u32> = t.root().preorder().iter().map(|n| n.id().0).collect();
    assert_eq!(ids, [0, 1, 2, 3, 4, 5, 6]);
    // Insert: fresh id 7, the others keep theirs.
    let idle = t
        .insert(NodeId(3), 0, Node::leaf(Leaf::action("idle", [])))
        .expect("insert");
    assert_eq!(idle, NodeId(7));
    assert_eq!(t.path_of(NodeId(4)), Some(vec![0, 1, 1]));
    // Swap, move, remove.
    t.swap_children(NodeId(3), 0, 1).expect("swap");
    assert_eq!(t.parent_of(idle), Some((NodeId(3), 1)));
    t.move_subtree(idle, NodeId(0), 1).expect("move");
    assert_eq!(t.parent_of(idle), Some((NodeId(0), 1)));
    assert_eq!(t.remove(idle).map(|n| n.id()), Ok(idle));
    // Parameters are checked against the library; a refused edit changes nothing.
    let before = t.clone();
    let bad = t.set_param(&lib, NodeId(5), "offset", ParamValue::Vec2([5.0, 0.0]));
    assert!(bad.is_err_and(|e| e.to_string().contains("5 lies outside [-1, 1]")));
    assert_eq!(t, before);
    t.set_param(&lib, NodeId(5), "offset", ParamValue::Vec2([-0.5, 0.1]))
        .expect("in range");
    // Structural errors.
    let cases: Vec<(Result<(), CoreError>, &str)> = vec![
        (t.remove(NodeId(0)).map(|_| ()), "root"),
        (
            t.insert(NodeId(2), 0, Node::leaf(Leaf::action("idle", [])))
                .map(|_| ()),
            "leaf",
        ),
        (t.move_subtree(NodeId(1), NodeId(3), 0), "inside"),
        (t.swap_children(NodeId(3), 0, 9), "has 3"),
        (t.remove(NodeId(99)).map(|_| ()), "#99"),
    ];
    for (r, needle) in cases {
        assert!(
            r.as_ref().is_err_and(|e| e.to_string().contains(needle)),
            "{r:?} should mention {needle}"
        );
    }
    // Removing the only child of a control node would leave it empty.
    let mut single = parse(r#"s( s( idle! ) grasp "bowl"! )"#);
    assert!(
        single
            .remove(NodeId(2))
            .is_err_and(|e| e.to_string().contains("no children"))
    );
}

#[test]
fn locked_nodes_are_protected() {
    let lib = NodeLibrary::study();
    let mut t = parse(PLAN);
    t.set_locked(NodeId(4), true).expect("lock");
    assert_eq!(t.locked_nodes(), vec![NodeId(4)]);
    assert!(t.remove(NodeId(4)).is_err());
    assert!(
        t.remove(NodeId(3)).is_err(),
        "a subtree holding a locked node cannot go"
    );
    assert!(
        t.set_param(
            &lib,
            NodeId(4),
            "target_object",
            ParamValue::Object("bowl".into())
        )
        .is_err()
    );
    assert!(t.swap_children(NodeId(3), 0, 1).is_err());
    t.set_locked(NodeId(4), false).expect("unlock");
    assert!(t.remove(NodeId(4)).is_ok());
}

#[track_caller]
fn check_rules(text: &str, expected: &[Rule]) {
    let t = parse(text);
    let got: Vec<Rule> = Grammar::default()
        .violations(&t, &t)
        .into_iter()
        .map(|v| v.rule)
        .collect();
    assert_eq!(got, expected, "{text}");
}

#[test]
fn study_grammar() {
    use Rule::*;
    check_rules(PLAN, &[]);
    check_rules(
        r#"s( grasp "red cube"! grasp "red cube"! )"#,
        &[NoIdenticalNeighbours],
    );
    // The study's rule: no `at pos?` of the same object right after one; other repeats pass.
    check_rules(r#"s( grasp "red cube"! grasp "bowl"! )"#, &[]);
    let at = |object: &str, on: &str| format!(r#""{object}" at pos "{on}" (0.0, 0.0, 0.06) 0.0?"#);
    check_rules(
        &format!(
            "s( {} {} idle! )",
            at("red cube", "yellow cube"),
            at("red cube", "blue cube")
        ),
        &[NoSameTargetAfter],
    );
    check_rules(
        &format!(
            "s( {} {} idle! )",
            at("red cube", "yellow cube"),
            at("blue cube", "red cube")
        ),
        &[],
    );
    let strict = Grammar {
        rules: vec![NoSameBehaviourNeighbours],
        ..Grammar::default()
    };
    let t = parse(r#"s( grasp "red cube"! grasp "bowl"! )"#);
    assert_eq!(
        strict
            .violations(&t, &t)
            .iter()
            .map(|v| v.rule)
            .collect::<Vec<_>>(),
        [NoSameBehaviourNeighbours],
        "the stricter rule stays available"
    );
    check_rules(r#"s( idle! grasped "red cube"? )"#, &[ConditionsFirst]);
    check_rules(r#"s( s( idle! ) )"#, &[NoSameControlNesting]);
    check_rules(r#"f( f( idle! ) )"#, &[NoSameControlNesting]);
    check_rules(r#"s( grasped "red cube"? )"#, &[HasAction]);
    check_rules(r#"~grasped "red cube"?"#, &[ControlRoot, HasAction]);
    // Locks: kept in order at their depth.
    let mut seed = parse(PLAN);
    seed.set_locked(NodeId(4), true).expect("lock");
    seed.set_locked(NodeId(6), true).expect("lock");
    let g = Grammar::default();
    assert!(g.is_valid(&seed, &seed));
    let mut swapped = seed.clone();
    swapped.set_locked(NodeId(4), false).expect("unlock");
    swapped.set_locked(NodeId(6), false).expect("unlock");
    swapped.swap_children(NodeId(3), 0, 2).expect("swap");
    swapped.set_locked(NodeId(4), true).expect("lock");
    swapped.set_locked(NodeId(6), true).expect("lock");
    assert_eq!(
        g.violations(&swapped, &seed)
            .iter()
            .map(|v| v.rule)
            .collect::<Vec<_>>(),
        [LockedKept]
    );
}

/// A suggester that replays a list of scores, one per step, each costing 32 evaluations.
struct Replay {
    scores: Vec<f64>,
    at: usize,
    best: Option<Candidate>,
    seed: Option<BehaviorTree>,
}

impl Suggester for Replay {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        self.seed = Some(seed.clone());
        self.at = 0;
        self.best = None;
        Ok(())
    }
    fn step(&mut self) -> Result<StepReport, CoreError> {
        let v = self.scores[self.at.min(self.scores.len() - 1)];
        self.at += 1;
        if self.best.as_ref().is_none_or(|b| v > b.score.value) {
            let tree = self.seed.clone().expect("initialised");
            self.best = Some(Candidate {
                tree,
                score: Score {
                    value: v,
                    ..Score::default()
                },
            });
        }
        Ok(StepReport {
            evaluations: 32,
            finished: self.at >= self.scores.len(),
            ..StepReport::default()
        })
    }
    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }
}

#[test]
fn driver_stops_for_each_reason() {
    let seed = parse(PLAN);
    let replay = || Replay {
        scores: vec![-50.0, -40.0, -40.0, -10.0, -5.0],
        at: 0,
        best: None,
        seed: None,
    };
    let cases = [
        (Budget::default(), StopReason::Finished, 5),
        (Budget::default().iterations(2), StopReason::Iterations, 2),
        (
            Budget::default().evaluations(64),
            StopReason::Evaluations,
            2,
        ),
        (
            Budget::default().target_score(-10.0),
            StopReason::TargetReached,
            4,
        ),
    ];
    for (budget, reason, iterations) in cases {
        let run = Driver::new(budget).run(&mut replay(), &seed).expect("runs");
        assert_eq!(
            (run.reason, run.iterations),
            (reason, iterations),
            "{budget:?}"
        );
        assert_eq!(run.evaluations, 32 * iterations);
    }
    let token = CancelToken::new();
    token.cancel();
    let run = Driver::new(Budget::default())
        .with_cancel(token)
        .run(&mut replay(), &seed)
        .expect("runs");
    assert_eq!((run.reason, run.iterations), (StopReason::Cancelled, 0));
    // Observers see every step and every improvement.
    let mut rec = RecordingObserver::default();
    Driver::new(Budget::default())
        .observe(&mut rec)
        .run(&mut replay(), &seed)
        .expect("runs");
    let improved: Vec<f64> = rec
        .events
        .iter()
        .filter_map(|e| {
            if let Recorded::Improved(_, v) = e {
                Some(*v)
            } else {
                None
            }
        })
        .collect();
    assert_eq!(improved, [-50.0, -40.0, -10.0, -5.0]);
    assert_eq!(
        rec.events.last(),
        Some(&Recorded::Finished(StopReason::Finished))
    );
}

#[test]
fn parallel_jobs_come_back_in_order_and_a_panic_empties_only_its_own_slot() {
    // Jobs of very uneven length (as GP's children are), one of which panics: every other
    // result is kept, in job order, the same on any thread count. (With a fixed split of
    // the jobs, the panic used to empty every slot of its thread.)
    let run = |j: usize| {
        if j == 5 {
            panic!("job 5 fails");
        }
        std::thread::sleep(std::time::Duration::from_millis(if j.is_multiple_of(7) {
            20
        } else {
            1
        }));
        j * j
    };
    let expected: Vec<Option<usize>> = (0..24).map(|j| (j != 5).then_some(j * j)).collect();
    for threads in [1, 2, 3, 8] {
        assert_eq!(
            bt_core::simulator::run_parallel(24, threads, run),
            expected,
            "{threads} threads"
        );
    }
}

#[test]
fn pipelined_jobs_run_while_the_rest_are_made_in_order_and_a_panic_empties_only_its_slot() {
    // As GP breeds: jobs handed over one by one, of uneven length, one of which panics.
    // After job 0 the maker waits until it has started (up to 10 s): a pipeline that ran
    // nothing before the making ended would fail here.
    use std::sync::atomic::{AtomicBool, Ordering};
    let expected: Vec<Option<usize>> = (0..24).map(|j| (j != 5).then_some(j * j)).collect();
    for threads in [1, 2, 3, 8] {
        let first_started = AtomicBool::new(false);
        let mut overlapped = false;
        let results = bt_core::simulator::run_pipelined(
            threads,
            |hand_over| {
                for j in 0..24 {
                    hand_over(j);
                    if j == 0 {
                        let waited = std::time::Instant::now();
                        while !first_started.load(Ordering::SeqCst)
                            && waited.elapsed() < std::time::Duration::from_secs(10)
                        {
                            std::thread::sleep(std::time::Duration::from_millis(1));
                        }
                        overlapped = first_started.load(Ordering::SeqCst);
                    }
                }
            },
            |j: usize| {
                if j == 0 {
                    first_started.store(true, Ordering::SeqCst);
                }
                if j == 5 {
                    panic!("job 5 fails");
                }
                let ms = if j.is_multiple_of(7) { 20 } else { 1 };
                std::thread::sleep(std::time::Duration::from_millis(ms));
                j * j
            },
        );
        assert!(overlapped, "{threads} threads: job 0 waited for the making");
        assert_eq!(results, expected, "{threads} threads");
    }
}

#[test]
fn a_panic_while_making_jobs_reaches_the_caller_instead_of_a_hang() {
    for threads in [1, 2] {
        let outcome = std::panic::catch_unwind(|| {
            bt_core::simulator::run_pipelined(
                threads,
                |hand_over| {
                    hand_over(1);
                    panic!("breeding fails");
                },
                |j: usize| j,
            )
        });
        assert!(outcome.is_err(), "{threads} threads");
    }
}

#[test]
fn batches_are_identical_on_any_thread_count() {
    let lib = NodeLibrary::study();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(17);
    let trees: Vec<BehaviorTree> = (0..40)
        .map(|_| random_tree(&mut rng, &lib, &["red cube", "bowl"], 12))
        .collect();
    let mut world = ScriptedWorld::new();
    for (i, s) in [Status::Running, Status::Failure, Status::Success]
        .iter()
        .cycle()
        .take(30)
        .enumerate()
    {
        world = world.script(NodeId(i as u32), &[Status::Running, *s]);
    }
    let sim = ScriptedSimulator {
        library: lib,
        world,
        tick_limit: 20,
    };
    let one = sim.run_batch(&trees, || FixedScorer::new(-1.0), 1);
    let two = sim.run_batch(&trees, || FixedScorer::new(-1.0), 2);
    let four = sim.run_batch(&trees, || FixedScorer::new(-1.0), 4);
    assert_eq!(one, two);
    assert_eq!(one, four);
    // Handed over one by one, as GP breeds: the same scores in the same order.
    for threads in [1, 2, 3] {
        let pipelined: Vec<Result<Score, CoreError>> = sim
            .run_traced_pipelined(
                |hand_over| trees.iter().for_each(|t| hand_over(t.clone(), None)),
                false,
                || FixedScorer::new(-1.0),
                threads,
            )
            .into_iter()
            .map(|r| r.score)
            .collect();
        assert_eq!(pipelined, one, "{threads} threads");
    }
    let ends: Vec<Option<EpisodeEnd>> = one
        .iter()
        .map(|r| r.as_ref().ok().and_then(|s| s.end))
        .collect();
    assert!(
        ends.contains(&Some(EpisodeEnd::Failure)) && ends.contains(&Some(EpisodeEnd::Success)),
        "{ends:?}"
    );
}

#[test]
fn episode_end_rules() {
    let mut rule = EndRule::new(5);
    let trace: Vec<Option<EpisodeEnd>> = [
        Status::Running,
        Status::Success,
        Status::Running,
        Status::Success,
        Status::Success,
    ]
    .iter()
    .enumerate()
    .map(|(i, s)| rule.update(i as u64 + 1, *s))
    .collect();
    assert_eq!(trace, [None, None, None, None, Some(EpisodeEnd::Success)]);
    let mut rule = EndRule::new(3);
    assert_eq!(rule.update(1, Status::Running), None);
    assert_eq!(rule.update(2, Status::Running), None);
    assert_eq!(rule.update(3, Status::Running), Some(EpisodeEnd::Timeout));
    assert_eq!(
        EndRule::new(9).update(1, Status::Failure),
        Some(EpisodeEnd::Failure)
    );
}

#[test]
fn autotraits() {
    fn send_sync<T: Send + Sync>() {}
    send_sync::<BehaviorTree>();
    send_sync::<NodeLibrary>();
    send_sync::<Executor>();
    send_sync::<Score>();
    send_sync::<CoreError>();
    send_sync::<CancelToken>();
    send_sync::<Candidate>();
    send_sync::<ScriptedSimulator>();
    send_sync::<Grammar>();
}

#[test]
fn the_tree_trait_reads_any_model() {
    let t = parse(PLAN);
    assert_eq!((Tree::size(&t), t.tree_depth()), (7, 3));
    let boxed: Box<BehaviorTree> = Box::new(t.clone());
    assert_eq!(
        bt_core::format::string::of_tree(&boxed, &NodeLibrary::study()).expect("string form"),
        PLAN
    );
    fn count<T: Tree>(t: T) -> usize {
        t.preorder().len()
    }
    assert_eq!(count(&t), 7);
}

#[test]
fn libraries_load_from_json_and_toml_and_refuse_nonsense() {
    let study = NodeLibrary::study();
    let json = study.to_json();
    assert_eq!(NodeLibrary::from_json_str(&json).expect("reloads"), study);
    let toml = r#"
version = 1
[[behaviors]]
name = "beep"
model_id = "Beep"
kind = "action"
template = "beep {times}"
params = [ { name = "times", type = { type = "int", lower = 1, upper = 5, default = 1 } } ]
"#;
    let lib = NodeLibrary::from_toml_str(toml).expect("TOML loads");
    assert_eq!(lib.get("beep").map(|b| b.params.len()), Some(1));
    let bad = [
        (
            toml.replace("lower = 1", "lower = 9"),
            "lower bound 9 is above upper bound 5",
        ),
        (toml.replace("Beep", "Be ep"), "breaks BT.CPP's name rules"),
        (
            toml.replace("{times}", "{count}"),
            "does not mention {times}",
        ),
        (
            toml.replace("version = 1", "version = 2"),
            "version 2 is not supported",
        ),
    ];
    for (text, needle) in bad {
        let e = NodeLibrary::from_toml_str(&text).expect_err("must be refused");
        assert!(
            e.to_string().contains(needle),
            "{e} should contain {needle}"
        );
    }
    let unknown_field = json.replacen("\"cost\"", "\"price\"", 1);
    assert!(
        NodeLibrary::from_json_str(&unknown_field)
            .is_err_and(|e| e.to_string().contains("unknown field `price`"))
    );
}

/// A locked node keeps its kind and its children; additions beside it stay
/// allowed. Each refused edit leaves the tree as it was.
#[test]
fn a_lock_protects_what_a_node_holds() {
    let lib = NodeLibrary::study();
    let base = import(
        r#"s( f( grasped "red cube"? grasp "red cube"! ) idle! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let mut tree = base.clone();
    let root = tree.root().id();
    let fallback = tree.root().children()[0].id();
    let [cond, act] = [0, 1].map(|i| tree.root().children()[0].children()[i].id());
    tree.set_locked(fallback, true).unwrap();
    let idle = || Node::leaf(Leaf::action("idle", []));
    type Edit = Box<dyn Fn(&mut BehaviorTree) -> Result<(), CoreError>>;
    let check = |name: &str, edit: Edit, allowed: bool| {
        let mut t = tree.clone();
        let r = edit(&mut t);
        assert_eq!(r.is_ok(), allowed, "{name}: {r:?}");
        if !allowed {
            assert_eq!(t, tree, "{name}: a refused edit changes nothing");
        }
        assert!(bt_core::grammar::locks_kept(&t, &tree), "{name}");
    };
    let cases: Vec<(&str, Edit, bool)> = vec![
        (
            "swap its children",
            Box::new(move |t| t.swap_children(fallback, 0, 1)),
            false,
        ),
        (
            "remove a child",
            Box::new(move |t| t.remove(cond).map(|_| ())),
            false,
        ),
        (
            "insert a child",
            Box::new(move |t| t.insert(fallback, 2, idle()).map(|_| ())),
            false,
        ),
        (
            "replace a child",
            Box::new(move |t| t.replace(act, idle()).map(|_| ())),
            false,
        ),
        (
            "move a child out",
            Box::new(move |t| t.move_subtree(act, root, 0)),
            false,
        ),
        (
            "reorder its children",
            Box::new(move |t| t.reorder_children(fallback, &[1, 0])),
            false,
        ),
        (
            "add beside it",
            Box::new(move |t| t.insert(root, 2, idle()).map(|_| ())),
            true,
        ),
    ];
    for (name, edit, allowed) in cases {
        check(name, edit, allowed);
    }
    // locks_kept compares what the node holds, not only its kind.
    let mut swapped = base.clone();
    swapped.swap_children(fallback, 0, 1).unwrap();
    swapped.set_locked(fallback, true).unwrap();
    assert!(!bt_core::grammar::locks_kept(&swapped, &tree));
    assert!(tree.is_protected(cond) && !tree.is_protected(root));
}

//! The assistant driven like an editor drives it: goals as text, improvements arrive, two
//! nodes locked, the tree sent again, locked nodes survive, the structure switch, runs
//! with ids that always finish, a best that never gets worse, and no thread left behind.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Event, RunId, SessionError, Settings, StudyTask, Variant};
use bt_core::prelude::*;
use bt_tests::study_tree as string_form;
use bt_tests::until_finished;

type Session = bt_assistant::Session<StudyTask>;

fn settings(evaluations: u64, seed: u64) -> Settings {
    Settings {
        budget: Budget::default().evaluations(evaluations),
        seed,
        ..Settings::default()
    }
}

/// Events until run `run` finishes (at most 120 s).
fn improved(events: &[Event]) -> Vec<(BehaviorTree, f64, bool)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Improved {
                tree,
                score,
                success,
                ..
            } => Some((tree.clone(), *score, *success)),
            _ => None,
        })
        .collect()
}

fn finished(events: &[Event]) -> Vec<(RunId, StopReason)> {
    events
        .iter()
        .filter_map(|e| match e {
            Event::Finished { run, reason, .. } => Some((*run, *reason)),
            _ => None,
        })
        .collect()
}

const CUBES: &str = "put the red cube on the yellow cube, the blue cube on the red cube and the green cube in the bowl";

#[test]
fn an_editor_session() {
    let s = Session::start("cubes_and_bowl", settings(96, 3)).unwrap();
    let t = s.set_goals_text(CUBES).unwrap();
    assert_eq!((t.goals.len(), t.translator.as_str()), (3, "offline"));
    let events = until_finished(&s, Some(t.run));
    assert!(
        matches!(&events[0], Event::GoalsTranslated { goals, rejected, run, .. }
            if goals.len() == 3 && rejected.is_empty() && *run == t.run),
        "{:?}",
        events[0]
    );
    assert!(events.iter().any(|e| matches!(e, Event::Planned { .. })));
    let first = improved(&events);
    assert!(
        first.windows(2).all(|w| w[1].1 > w[0].1),
        "each improvement is better"
    );
    assert!(first.last().unwrap().2, "the best tree reaches the goals");

    // The user loads the best tree, locks its first subtree and last leaf, sends it back.
    let mut tree = s.best().unwrap().tree;
    let subtree = tree.root().children()[0].id();
    let last_leaf = tree
        .root()
        .preorder()
        .into_iter()
        .rev()
        .find(|n| n.as_leaf().is_some())
        .unwrap()
        .id();
    tree.set_locked(subtree, true).unwrap();
    tree.set_locked(last_leaf, true).unwrap();
    let run = s.send(&tree).unwrap();
    let events = until_finished(&s, Some(run));
    let grammar = bt_core::grammar::Grammar::default();
    let mut seen = 0;
    for e in &events {
        if let Event::Planned { tree: t, .. } | Event::Improved { tree: t, .. } = e {
            seen += 1;
            assert!(
                bt_core::grammar::locks_kept(t, &tree),
                "locked nodes survive Send: {}",
                export(t, &NodeLibrary::study(), Format::StringForm)
            );
            assert!(grammar.is_valid(t, &tree));
        }
    }
    assert!(seen >= 1, "Send planned the tree: {events:?}");
    // Cancel a run in progress; the session stays usable; closing joins the thread.
    let run = s.allow_structure_changes(false);
    s.cancel();
    let events = until_finished(&s, Some(run));
    assert!(
        matches!(finished(&events).last(), Some((r, StopReason::Cancelled | StopReason::Evaluations)) if *r == run),
        "{events:?}"
    );
    let report = s.simulate(&s.best().unwrap().tree).unwrap();
    assert!(report.reaches_goals());
    s.close();
}

#[test]
fn two_quick_sends_give_two_finished_events_with_their_run_ids() {
    let s = Session::start("cubes_and_bowl", settings(400, 1)).unwrap();
    let goals = s.domain().scene().goal_tree().unwrap();
    let a = s.send(&goals).unwrap();
    let b = s.send(&goals).unwrap();
    assert_ne!(a, b);
    let events = until_finished(&s, Some(b));
    let ends = finished(&events);
    assert_eq!(ends.len(), 2, "{ends:?}");
    assert_eq!(ends[0], (a, StopReason::Superseded));
    assert_eq!(ends[1].0, b);
    for e in &events {
        assert!(e.run() == Some(a) || e.run() == Some(b), "{e:?}");
    }
    s.close();
}

/// A tree naming an object the scene lacks is refused at once, naming node and field
/// (it used to start a run that then failed); a run that does fail is in
/// assistant_domains (a panicking skill).
#[test]
fn a_tree_naming_no_object_of_the_scene_is_refused_at_once() {
    let s = Session::start("cubes_and_bowl", settings(50, 0)).unwrap();
    let seed = string_form(r#"s( f( grasped "purple cube"? grasp "purple cube"! ) )"#);
    match s.send(&seed).unwrap_err() {
        SessionError::UnknownObject {
            node,
            param,
            object,
            known,
            ..
        } => {
            assert_eq!(
                (node, param.as_str(), object.as_str()),
                (NodeId(2), "target_object", "purple cube")
            );
            assert!(known.contains(&"red cube".to_string()), "{known:?}");
        }
        e => panic!("{e:?}"),
    }
    assert!(
        s.next_event(std::time::Duration::from_millis(200))
            .is_none(),
        "no run started"
    );
    // Goal text nobody understands is refused at once, naming why.
    let e = s.set_goals_text("make the robot dance").unwrap_err();
    assert!(e.to_string().contains("no goals understood"), "{e}");
    s.close();
}

/// Goal text is checked at reply time: circular goals are refused (as `preview` refuses
/// them), and one clause out of range goes to `rejected` with its reason while the goals
/// beside it stand.
#[test]
fn goal_text_refuses_circular_goals_and_rejects_only_the_bad_clause() {
    let s = Session::start("tableware", settings(5, 0)).unwrap();
    let e = s
        .set_goals_text("the fork on the glass and the glass on the fork")
        .unwrap_err();
    assert!(matches!(e, SessionError::GoalsConflict { .. }), "{e:?}");
    let t = s
        .set_goals_text("put the fork 30 cm left of the plate and the knife right of the plate")
        .unwrap();
    assert_eq!(t.goals.len(), 1, "{t:?}");
    assert!(t.goals[0].contains("knife"), "{t:?}");
    assert_eq!(t.rejected.len(), 1, "{t:?}");
    assert!(t.rejected[0].line.contains("fork"), "{t:?}");
    assert!(
        t.rejected[0]
            .reason
            .contains("-0.3 lies outside [-0.2, 0.2]"),
        "{t:?}"
    );
    s.cancel();
    s.close();
}

/// A sent tree worse than the session's best raises no `improved` but is still reported,
/// as `evaluated` with its own score, goals and how its episode ended.
#[test]
fn a_sent_tree_worse_than_the_best_is_evaluated_all_the_same() {
    let s = Session::start("cubes_and_bowl", settings(20, 0)).unwrap();
    let run = s.set_goals_text(CUBES).unwrap().run;
    until_finished(&s, Some(run));
    let best = s.best().unwrap().score.value;
    let worse = string_form(r#"s( grasp "red cube"! )"#);
    let run = s.send(&worse).unwrap();
    let events = until_finished(&s, Some(run));
    let evaluated: Vec<(f64, bool, usize)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Evaluated {
                run: r,
                score,
                success,
                goals_reached,
                goals,
                ..
            } if *r == run => {
                assert_eq!(goals.len(), 3, "{goals:?}");
                Some((*score, *success, *goals_reached))
            }
            _ => None,
        })
        .collect();
    assert_eq!(evaluated.len(), 1, "{events:?}");
    let (score, success, _) = evaluated[0];
    assert!(score < best && !success, "{score} vs the best {best}");
    s.close();
}

/// A run that works around something raises no `error` event: offline, the resolver has
/// nothing to add for the lidded bin's lid, which is a `warning` (the run goes on with the
/// plan it has); `error` is kept for what fails a run.
#[test]
fn a_run_that_works_around_a_resolver_warns_and_raises_no_error() {
    let s = Session::start("lidded_bin", settings(30, 0)).unwrap();
    let text = bt_assistant::StudyTask::load("lidded_bin")
        .unwrap()
        .scene()
        .goal_text
        .clone();
    let run = s.set_goals_text(&text).unwrap().run;
    let events = until_finished(&s, Some(run));
    let errors: Vec<&Event> = events
        .iter()
        .filter(|e| matches!(e, Event::Error { .. }))
        .collect();
    assert!(errors.is_empty(), "{errors:?}");
    assert!(
        events
            .iter()
            .any(|e| matches!(e, Event::Warning { source, .. } if source.starts_with("resolver"))),
        "{events:?}"
    );
    assert_eq!(finished(&events), [(run, StopReason::Evaluations)]);
    s.close();
}

#[test]
fn send_plans_bare_goal_conditions_and_no_planner_does_not() {
    let check = |variant: Variant, plans: bool| {
        let s = Session::start(
            "cubes_and_bowl",
            Settings {
                variant,
                ..settings(1, 0)
            },
        )
        .unwrap();
        let goals = s.domain().scene().goal_tree().unwrap();
        let run = s.send(&goals).unwrap();
        let events = until_finished(&s, Some(run));
        let planned = events.iter().any(|e| matches!(e, Event::Planned { .. }));
        assert_eq!(planned, plans, "{variant}: {events:?}");
        let best = s.best().unwrap();
        let reached = s.simulate(&best.tree).unwrap().reaches_goals();
        assert_eq!(
            reached, plans,
            "{variant}: the seed is planned to reach every goal"
        );
        s.close();
    };
    check(Variant::Full, true);
    check(Variant::NoPlanner, false);
}

#[test]
fn the_best_is_never_worse_than_the_planned_seed() {
    // NO_GP on trashpicking with one evaluation: BO used to snap the planner's angles and
    // report a worse tree than the one planned.
    let s = Session::start(
        "trashpicking",
        Settings {
            variant: Variant::NoGp,
            ..settings(1, 0)
        },
    )
    .unwrap();
    let goals = s.domain().scene().goal_tree().unwrap();
    let run = s.send(&goals).unwrap();
    let events = until_finished(&s, Some(run));
    let planned = bt_tests::planned_tree(&events).unwrap();
    let mut scorer = s.domain().scorer(Some(&goals));
    let planned_score = s
        .domain()
        .simulator()
        .episode(&planned, &mut scorer)
        .unwrap()
        .value;
    let best = s.best().unwrap();
    assert!(
        best.score.value >= planned_score,
        "{} < {planned_score}",
        best.score.value
    );
    assert_eq!(
        best.tree, planned,
        "one evaluation: the planned tree itself"
    );
    assert_eq!(finished(&events), [(run, StopReason::Evaluations)]);
    // Across runs the best only gets better: a worse seed does not replace it.
    let worse = string_form(r#"s( "paper" in "green bin"? )"#);
    let run = s.send(&worse).unwrap();
    until_finished(&s, Some(run));
    assert_eq!(s.best().unwrap().tree, planned);
    s.close();
}

#[test]
fn bo_continues_on_an_unchanged_structure_and_restarts_on_a_new_one() {
    let samples = |events: &[Event]| {
        events
            .iter()
            .find_map(|e| match e {
                Event::Finished { metrics, .. } => metrics.get("samples").copied(),
                _ => None,
            })
            .unwrap()
    };
    let s = Session::start(
        "cubes_and_bowl",
        Settings {
            allow_structure: false,
            ..settings(13, 0)
        },
    )
    .unwrap();
    let tree = string_form(
        r#"s( f( "green cube" at pos "bowl" (0.0, 0.0, 0.02) 0.0? s( grasp "green cube"! place "green cube" at "bowl" (0.05, 0.0, 0.02) 0.0! ) ) )"#,
    );
    let first = until_finished(&s, Some(s.send(&tree).unwrap()));
    let n1 = samples(&first);
    assert!(
        n1 >= 12.0,
        "12 BO evaluations after the seed's: {n1} samples"
    );
    // The switch off again: same structure, the samples continue.
    let second = until_finished(&s, Some(s.allow_structure_changes(false)));
    assert!(samples(&second) > n1, "{} after {n1}", samples(&second));
    // A new structure restarts BO.
    let other = string_form(
        r#"s( f( "green cube" at pos "bowl" (0.0, 0.0, 0.02) 0.0? s( grasp "green cube"! place "green cube" at "bowl" (0.05, 0.0, 0.02) 0.0! ) ) move to "red cube" (0.4, 0.0) 3.14! )"#,
    );
    let third = until_finished(&s, Some(s.send(&other).unwrap()));
    assert!(samples(&third) < samples(&second), "{third:?}");
    s.close();
}

#[test]
fn sessions_are_deterministic_under_an_evaluation_budget() {
    let run = || {
        let s = Session::start("trashpicking", settings(64, 5)).unwrap();
        let t = s
            .set_goals_text("put the paper in the green bin, the can in the yellow bin and the banana in the blue bin")
            .unwrap();
        let events = until_finished(&s, Some(t.run));
        let best = s
            .best()
            .map(|c| export(&c.tree, &NodeLibrary::study(), Format::StringForm));
        s.close();
        (events.len(), best)
    };
    assert_eq!(run(), run());
}

#[test]
fn variants_and_refusals() {
    let goals = string_form(r#"s( "red ball" in "goal area"? )"#);
    // NO_LLM refuses text goals, and works with goals as conditions.
    let s = Session::start(
        "demo",
        Settings {
            variant: Variant::NoLlm,
            ..settings(32, 0)
        },
    )
    .unwrap();
    let e = s
        .set_goals_text("put the red ball in the goal area")
        .unwrap_err();
    assert!(e.to_string().contains("NO_LLM"), "{e}");
    let events = until_finished(&s, Some(s.set_goals(&goals).unwrap()));
    assert!(improved(&events).iter().any(|i| i.2));
    // A tree that does not fit the library is refused before any run.
    let alien =
        BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action("dance", []))])).unwrap();
    assert!(s.send(&alien).unwrap_err().to_string().contains("dance"));
    s.close();
    // MANUAL_ONLY only evaluates the seed.
    let s = Session::start(
        "demo",
        Settings {
            variant: Variant::ManualOnly,
            ..Settings::default()
        },
    )
    .unwrap();
    let run = s.set_goals(&goals).unwrap();
    let events = until_finished(&s, Some(run));
    assert!(
        matches!(
            events.last(),
            Some(Event::Finished {
                reason: StopReason::Finished,
                evaluations: 1,
                ..
            })
        ),
        "{events:?}"
    );
    s.close();
    assert_eq!("no-gp".parse::<Variant>(), Ok(Variant::NoGp));
    assert!("SOMETIMES".parse::<Variant>().is_err());
}

#[test]
fn the_session_log_is_written_per_line_and_reads_back_into_events() {
    let dir = std::env::temp_dir().join(format!("betr-log-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("session.jsonl");
    let s = bt_assistant::Session::builder(StudyTask::load("demo").unwrap())
        .settings(settings(16, 0))
        .log_file(&path)
        .unwrap()
        .start()
        .unwrap();
    let t = s
        .set_goals_text("put the red ball in the goal area")
        .unwrap();
    let mut seen = until_finished(&s, Some(t.run));
    // Written and flushed as they happen: readable while the session is open.
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"goals_text\"") && text.contains("\"finished\""));
    s.cancel();
    seen.extend(s.close());
    let back = bt_assistant::read_events(
        std::io::BufReader::new(std::fs::File::open(&path).unwrap()),
        "log",
    )
    .unwrap();
    assert_eq!(back, seen);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn the_plans_other_goal_orders_are_scored_within_the_budget() {
    // (planner orders, evaluation budget, method of the last improvement, the best's first
    // goal, evaluations counted). Trashpicking's plan puts the paper first; physics prefers
    // the can first (planner/tests/orders.rs measures it), one order of the five.
    let cases = [
        (24, 6, "order", "can", 6),
        (1, 6, "seed", "paper", 6),
        // A budget of one is the seed's evaluation alone.
        (24, 1, "seed", "paper", 1),
    ];
    let check = |orders: usize, budget: u64, method: &str, first: &str, counted: u64| {
        let mut config = bt_assistant::Config {
            settings: Settings {
                variant: Variant::NoGp,
                ..settings(budget, 0)
            },
            ..Default::default()
        };
        config.planner = config.planner.orders(orders);
        let s = Session::start_with("trashpicking", config).unwrap();
        let goals = s.domain().scene().goal_tree().unwrap();
        let run = s.send(&goals).unwrap();
        let events = until_finished(&s, Some(run));
        let last = events.iter().rev().find_map(|e| match e {
            Event::Improved { method, text, .. } => Some((method.clone(), text.clone())),
            _ => None,
        });
        let (got, text) = last.unwrap();
        let case = format!("{orders} orders, {budget} evaluations");
        assert_eq!(got, method, "{case}: {text}");
        assert!(
            text.starts_with(&format!(r#"s( f( "{first}""#)),
            "{case}: {text}"
        );
        let evaluations = events.iter().find_map(|e| match e {
            Event::Finished { evaluations, .. } => Some(*evaluations),
            _ => None,
        });
        assert_eq!(evaluations, Some(counted), "{case}");
        s.close();
    };
    for (orders, budget, method, first, counted) in cases {
        check(orders, budget, method, first, counted);
    }
}

//! A robot of one's own: the symbolic planning world plans from the library
//! alone, the goal scorer scores through the robot's own checks, and `SimpleDomain` takes a
//! session from goals to a plan to GP's improvements, for the gripper and the delivery cart.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, Event, Session, Settings, SimpleDomain};
use bt_core::goal_scorer::{GoalScorer, GoalWeights};
use bt_core::prelude::*;
use bt_examples::delivery::{Cart, Rail, delivery};
use bt_examples::gripper::{Gripper, domain as gripper};
use bt_tests::until_finished;
use rand::{RngExt, SeedableRng};

/// The planner's tree for the domain's own goals, in its symbolic planning world.
fn planned<R: Robot>(d: &SimpleDomain<R>) -> BehaviorTree {
    let params = bt_planner::PlannerParams::default().check().unwrap();
    let defaults = |_: &mut Leaf| {};
    let planner = bt_planner::Planner::new(d.library(), params, &defaults);
    let plan = planner
        .plan(d.own_goals().unwrap(), &mut || d.planning_world())
        .unwrap();
    assert_eq!(
        plan.status,
        Some(Status::Success),
        "the plan reaches the goals"
    );
    plan.tree
}

#[test]
fn the_symbolic_world_plans_the_grippers_and_the_carts_goals() {
    let check = |tree: BehaviorTree, score: Score, actions: &[&str], text: String| {
        assert!(score.reaches_goals(), "{text}: {score:?}");
        for a in actions {
            assert!(text.contains(a), "{a} in {text}");
        }
        assert!(tree.size() > 5);
    };
    let g = gripper().unwrap();
    let tree = planned(&g);
    let score = bt_core::simulator::run_episode(g.simulator(), &tree, &mut g.scorer(None)).unwrap();
    let text = export(&tree, g.library(), Format::StringForm);
    check(
        tree,
        score,
        &[
            "move to \"apple\"",
            "pick \"apple\"!",
            "drop \"apple\" on \"shelf\"!",
        ],
        text,
    );
    // The cart's plan holds in its planning world; in its physics the cart stops early
    // (`near` holds 0.15 m short) and GP tunes the speeds to deliver (assistant_domains.rs).
    let c = delivery(&Rail::default()).unwrap();
    let text = export(&planned(&c), c.library(), Format::StringForm);
    for a in [
        "go to \"red box\"",
        "pick \"red box\"!",
        "put \"blue box\" on \"shelf b\"!",
    ] {
        assert!(text.contains(a), "{a} in {text}");
    }
}

#[test]
fn the_symbolic_world_applies_pre_and_postconditions_and_names_what_is_missing() {
    let g = gripper().unwrap();
    let lib = g.library().clone();
    let leaf = |s: &str| {
        let t = import(s, &lib, Format::StringForm, &Origin::Code)
            .unwrap()
            .tree;
        t.root().as_leaf().cloned().unwrap()
    };
    let mut w = g.planning_world();
    let id = NodeId(1);
    let drop = leaf(r#"drop "apple" on "shelf"!"#);
    let refused = w.start(id, &drop).unwrap();
    assert_eq!(
        refused,
        ActionOutcome::Failure("precondition holding \"apple\"? does not hold".into())
    );
    for step in [
        r#"move to "apple" 0.2!"#,
        r#"pick "apple"!"#,
        r#"move to "shelf" 0.2!"#,
    ] {
        assert_eq!(
            w.start(id, &leaf(step)).unwrap(),
            ActionOutcome::Success,
            "{step}"
        );
    }
    // `at` is exclusive: at the shelf, no longer at the apple.
    assert!(w.holds(&leaf(r#"at "shelf"?"#)).unwrap());
    assert!(!w.holds(&leaf(r#"at "apple"?"#)).unwrap());
    assert_eq!(w.start(id, &drop).unwrap(), ActionOutcome::Success);
    // drop's negated postcondition: the apple is no longer held.
    assert!(w.holds(&leaf(r#""apple" on "shelf"?"#)).unwrap());
    assert!(!w.holds(&leaf(r#"holding "apple"?"#)).unwrap());
    // A condition no action touched is the start world's: the gripper started at 0.
    assert_eq!(w.start_world().robot().x, 0.0);
    assert!(!g.planning_world().holds(&leaf(r#"at "shelf"?"#)).unwrap());
}

/// The observation of tick 10 of a 7-node tree, the episode ending there on a timeout.
fn tick_ten<'a>(state: &'a WorldState, checks: Checks<'a>) -> Observation<'a> {
    Observation {
        tick: 10,
        tick_limit: 100,
        root: Status::Running,
        size: 7,
        depth: 2,
        failed_actions: 0,
        running_action: None,
        previous_action: None,
        tcp_travel: 0.0,
        base_travel: 0.0,
        world: state,
        end: Some(EpisodeEnd::Timeout),
        checks,
    }
}

fn observe(scorer: &mut GoalScorer, world: &dyn Conditions, state: &WorldState) -> Score {
    scorer.observe(&tick_ten(state, Checks(Some(world))));
    scorer.finish()
}

#[test]
fn the_scorers_goal_terms_are_the_worlds_checks_on_random_states() {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(7);
    let g = gripper().unwrap();
    let lib = g.library().clone();
    let goals = import(
        r#"s( "apple" on "shelf"? holding "apple"? at "shelf"? inverter( at "apple"? ) )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let leaves: Vec<(Leaf, bool)> = goals
        .root()
        .children()
        .iter()
        .map(|c| match c.as_leaf() {
            Some(l) => (l.clone(), false),
            None => (c.children()[0].as_leaf().cloned().unwrap(), true),
        })
        .collect();
    let mut reached = [0usize; 4];
    for _ in 0..300 {
        let pick = |rng: &mut rand::rngs::SmallRng| {
            [0.0, 1.0, 3.0, rng.random_range(0.0..4.0)][rng.random_range(0..4)]
        };
        let robot = Gripper {
            x: pick(&mut rng),
            places: [("apple".into(), pick(&mut rng)), ("shelf".into(), 3.0)].into(),
            held: rng.random_bool(0.4).then(|| "apple".to_string()),
        };
        let world = RobotWorld::new(robot.clone());
        let mut scorer = GoalScorer::new(&goals, &lib, GoalWeights::default());
        let score = observe(&mut scorer, &world, &robot.state());
        for (k, ((leaf, negated), status)) in leaves.iter().zip(&score.goals).enumerate() {
            let holds = Robot::holds(&robot, leaf).unwrap() != *negated;
            assert_eq!(status.holds, holds, "{}: {robot:?}", status.goal);
            reached[k] += usize::from(holds);
        }
        let missed = score.goals.iter().filter(|s| !s.holds).count() as f64;
        assert_eq!(score.breakdown["goals"], -100.0 * missed);
        assert_eq!(score.value, -100.0 * missed - 10.0 - 0.2 * 7.0);
    }
    // The random states cover each goal both holding and not.
    assert!(reached.iter().all(|n| *n > 10 && *n < 290), "{reached:?}");
    // A world without checks reaches no goal.
    let mut scorer = GoalScorer::new(&goals, &lib, GoalWeights::default());
    scorer.observe(&tick_ten(&WorldState::default(), Checks::none()));
    assert!(scorer.finish().goals.iter().all(|g| !g.holds));
    // The cart: its scorer's goals are its own `on` checks.
    let c = delivery(&Rail::default()).unwrap();
    for _ in 0..100 {
        let mut cart = Cart::new(&Rail::default());
        cart.state.base.x = rng.random_range(0.0..7.0);
        for o in &mut cart.state.objects[..2] {
            o.position[0] = [4.0, 6.0, rng.random_range(0.0..7.0)][rng.random_range(0..3)];
        }
        let world = RobotWorld::new(cart.clone());
        let score = observe(&mut c.scorer(None), &world, &cart.state);
        let own = bt_examples::delivery::goal_tree(&Rail::default()).unwrap();
        for (n, status) in own.root().children().iter().zip(&score.goals) {
            assert_eq!(
                status.holds,
                Robot::holds(&cart, n.as_leaf().unwrap()).unwrap()
            );
        }
    }
}

#[test]
fn a_session_on_the_gripper_plans_its_goals_and_gp_improves_the_plan() {
    let g = gripper().unwrap();
    let goals = g.own_goals().unwrap().clone();
    let settings = Settings {
        budget: Budget::default().evaluations(300),
        seed: 3,
        ..Settings::default()
    };
    let s = Session::with_domain(g, settings).unwrap();
    let events = until_finished(&s, Some(s.set_goals(&goals).unwrap()));
    let planned = events.iter().find_map(|e| match e {
        Event::Planned { text, .. } => Some(text.clone()),
        _ => None,
    });
    assert!(planned.unwrap().contains("drop \"apple\" on \"shelf\"!"));
    let improved: Vec<(&str, f64, bool)> = events
        .iter()
        .filter_map(|e| match e {
            Event::Improved {
                method,
                score,
                success,
                ..
            } => Some((method.as_str(), *score, *success)),
            _ => None,
        })
        .collect();
    assert_eq!(improved[0].0, "seed");
    assert!(improved[0].2, "the planned tree reaches the goal");
    let gp = improved.iter().rfind(|(m, _, _)| *m == "gp").unwrap();
    assert!(
        gp.1 > improved[0].1 + 3.0,
        "GP speeds the gripper up: {improved:?}"
    );
    s.close();
}

/// Goals in words for robots of one's own: the gripper's and the cart's sentences read
/// against their libraries' condition templates and planned (the gripper's plans reach
/// their goals at once; the cart's plans drive too slowly for its 100 ticks until GP
/// speeds them up, so they are checked for the actions that achieve the goals).
#[test]
fn sentences_against_a_library_of_ones_own_plan_to_their_goals() {
    let cases: [(&str, &str, &[&str], &[&str]); 4] = [
        (
            "gripper",
            "put the apple on the shelf",
            &[r#""apple" on "shelf"?"#],
            &[r#"drop "apple" on "shelf"!"#],
        ),
        (
            "gripper",
            "pick up the apple and put it onto the shelf",
            &[r#""apple" on "shelf"?"#],
            &[r#"drop "apple" on "shelf"!"#],
        ),
        (
            "gripper",
            "hold the apple",
            &[r#"holding "apple"?"#],
            &[r#"pick "apple"!"#],
        ),
        (
            "cart",
            "the red box onto shelf a, and the blue box on shelf b",
            &[r#""red box" on "shelf a"?"#, r#""blue box" on "shelf b"?"#],
            &[
                r#"put "red box" on "shelf a"!"#,
                r#"put "blue box" on "shelf b"!"#,
            ],
        ),
    ];
    for (robot, text, want, actions) in cases {
        let settings = Settings {
            budget: Budget::default().evaluations(1),
            ..Settings::default()
        };
        let (translation, planned, reached) = if robot == "gripper" {
            planned_from(
                Session::with_domain(gripper().unwrap(), settings).unwrap(),
                text,
            )
        } else {
            let cart = delivery(&Rail::default()).unwrap();
            planned_from(Session::with_domain(cart, settings).unwrap(), text)
        };
        assert_eq!(translation.translator, "offline", "{text:?}");
        assert_eq!(translation.goals, want, "{text:?}");
        assert!(
            translation.unparsed.is_empty(),
            "{text:?}: {:?}",
            translation.unparsed
        );
        for a in actions {
            assert!(planned.contains(a), "{robot}: {text:?}: {planned}");
        }
        assert!(reached || robot == "cart", "{robot}: {text:?}: {planned}");
    }
}

/// Sets `text` as the goals: the translation, the planned tree in the string form, and
/// whether it reaches the goals.
fn planned_from<D: Domain>(s: Session<D>, text: &str) -> (bt_assistant::Translation, String, bool) {
    let t = s.set_goals_text(text).unwrap();
    let events = until_finished(&s, Some(t.run));
    let (tree, planned) = events
        .iter()
        .find_map(|e| match e {
            Event::Planned { tree, text, .. } => Some((tree.clone(), text.clone())),
            _ => None,
        })
        .unwrap();
    let reached = s.simulate(&tree).unwrap().reaches_goals();
    s.close();
    (t, planned, reached)
}

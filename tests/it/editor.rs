//! Editor features through the `Session` API: watch a tree run, pictures, goal
//! preview, plan in place.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::{Domain, SessionError, Settings, StudyTask};
use bt_core::prelude::*;
use bt_tests::{solution, study_tree as tree};

type Session = bt_assistant::Session<StudyTask>;

#[test]
fn replay_of_the_reference_solution_ends_in_success_at_the_goal_poses() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = solution("cubes_and_bowl");
    let r = s.replay(&t, 5).unwrap();
    let (first, last) = (&r.frames[0], r.frames.last().unwrap());
    assert_eq!(first.tick, 5);
    assert!(r.frames.windows(2).all(|w| w[1].tick > w[0].tick));
    assert_eq!(
        first.statuses[0].node,
        t.root().id(),
        "statuses by node id, root first"
    );
    assert_eq!(first.statuses[0].status, Status::Running);
    assert!(
        first.running.is_some()
            && first
                .running_action
                .as_deref()
                .is_some_and(|a| a.ends_with('!'))
    );
    assert_eq!(
        (last.root, r.end),
        (Some(Status::Success), Some(EpisodeEnd::Success))
    );
    let pose = |name: &str| {
        last.objects
            .iter()
            .find(|o| o.name == name)
            .unwrap()
            .position
    };
    let (red, yellow) = (pose("red cube"), pose("yellow cube"));
    assert!(
        (red[2] - yellow[2] - 0.06).abs() < 0.02,
        "red on yellow: {red:?} {yellow:?}"
    );
    assert!(r.svg.as_deref().is_some_and(|s| s.starts_with("<svg")));
    // A picture at any tick; replay refuses every = 0.
    assert!(s.picture(&t, 10).unwrap().contains("tick 10"));
    assert!(s.replay(&t, 0).unwrap_err().to_string().contains("every"));
    s.close();
}

#[test]
fn preview_shows_the_goal_state_or_refuses_goals_that_cannot_all_hold() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    assert!(s.preview().unwrap_err().to_string().contains("no goals"));
    let goals = s.domain().scene().goal_tree().unwrap();
    s.set_goals(&goals).unwrap();
    let p = s.preview().unwrap();
    let moved: Vec<&str> = p.moved.iter().map(|o| o.name.as_str()).collect();
    assert_eq!(moved.len(), 3, "{moved:?}");
    assert!(p.svg.unwrap().contains("goal preview"));
    let circular = tree(
        r#"s( "red cube" at pos "blue cube" (0.0, 0.0, 0.06) 0.0? "blue cube" at pos "red cube" (0.0, 0.0, 0.06) 0.0? )"#,
    );
    // Refused when set, and the goals before stand.
    let e = s.set_goals(&circular).unwrap_err();
    assert!(matches!(e, SessionError::GoalsConflict { .. }), "{e:?}");
    assert!(e.to_string().contains("circular"), "{e}");
    assert_eq!(s.preview().unwrap().moved.len(), 3);
    // An action is no goal.
    let action = tree(r#"s( grasp "red cube"! )"#);
    let e = s.set_goals(&action).unwrap_err();
    assert!(matches!(e, SessionError::NotACondition { .. }), "{e:?}");
    assert!(e.to_string().contains("an action"), "{e}");
    s.cancel();
    s.close();
}

#[test]
fn expand_plans_one_condition_in_place() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = tree(r#"s( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? idle! )"#);
    let goal = t.root().children()[0].id();
    let out = s.expand(&t, goal).unwrap();
    assert!(out.size() > t.size());
    assert_eq!(out.root().children().len(), 2, "the rest stays: {out:?}");
    let truth = s.simulate(&out).unwrap().truth.unwrap();
    let reached = truth
        .goals
        .iter()
        .find(|g| g.goal.starts_with(r#""red cube" at pos "yellow cube""#))
        .unwrap();
    assert!(reached.holds, "the expanded subtree reaches the condition");
    // Not a condition, a locked one, or a negated one: refused, naming why.
    let idle = t.root().children()[1].id();
    assert!(
        s.expand(&t, idle)
            .unwrap_err()
            .to_string()
            .contains("not a condition")
    );
    let mut locked = t.clone();
    locked.set_locked(goal, true).unwrap();
    assert!(
        s.expand(&locked, goal)
            .unwrap_err()
            .to_string()
            .contains("locked")
    );
    let holds = tree(r#"s( ~grasped "red cube"? idle! )"#);
    let id = holds.root().preorder()[2].id();
    let e = s.expand(&holds, id).unwrap_err().to_string();
    assert!(e.contains("decorator"), "{e}");
    s.close();
}

fn behaviours_of(t: &BehaviorTree) -> Vec<String> {
    t.root()
        .preorder()
        .iter()
        .filter_map(|n| n.as_leaf().map(|l| l.behavior.clone()))
        .collect()
}

/// Behaviours in the planned and improved trees of one goals run with `skills`.
fn used_with(skills: Option<&[&str]>) -> Vec<String> {
    let s = Session::start(
        "cubes_and_bowl",
        Settings {
            budget: Budget::default().evaluations(300),
            seed: 4,
            ..Settings::default()
        },
    )
    .unwrap();
    if let Some(k) = skills {
        assert_eq!(s.set_skills(k).unwrap().len(), k.len());
    }
    let run = s
        .set_goals(&s.domain().scene().goal_tree().unwrap())
        .unwrap();
    let mut used = Vec::new();
    while let Some(e) = s.next_event(std::time::Duration::from_secs(120)) {
        match e {
            bt_assistant::Event::Planned { tree, .. }
            | bt_assistant::Event::Improved { tree, .. } => used.extend(behaviours_of(&tree)),
            bt_assistant::Event::Finished { run: r, .. } if r == run => break,
            _ => {}
        }
    }
    s.close();
    used
}

#[test]
fn skills_limit_what_the_planner_and_gp_use_and_refuse_goals_that_need_others() {
    // Without "robot at" and "idle", no planned or improved tree uses them; without the
    // restriction GP may add them (so the check can fail): they are in the leaves it draws
    // from. (Its best trees used to hold them; since trim and the leaves' domain check
    // they no longer survive 300 evaluations, so the pool is what this checks.)
    let lib = bt_sim::TaskSimulator::load("cubes_and_bowl")
        .unwrap()
        .library()
        .clone();
    let goals = bt_sim::Scene::task("cubes_and_bowl")
        .unwrap()
        .goal_tree()
        .unwrap();
    let pool = |lib: &NodeLibrary| -> Vec<String> {
        bt_gp::leaves_for(lib, &goals)
            .into_iter()
            .map(|l| l.behavior)
            .collect()
    };
    let all = pool(&lib);
    let enabled = [
        "at pos",
        "grasped",
        "in",
        "robot near",
        "grasp",
        "place",
        "place in",
        "move to",
    ];
    // The session's GP draws from the enabled skills' library (bt-assistant/src/worker/build.rs): so does this.
    let limited_pool = pool(&lib.subset(&enabled).unwrap());
    assert!(limited_pool.iter().all(|b| enabled.contains(&b.as_str())));
    let limited = used_with(Some(&enabled));
    assert!(
        limited.iter().all(|b| enabled.contains(&b.as_str())),
        "{limited:?}"
    );
    assert!(
        all.iter().any(|b| b == "robot at" || b == "idle"),
        "{all:?}"
    );
    // A goal that needs a disabled skill is refused, naming it.
    let s = Session::start("trashpicking", Settings::default()).unwrap();
    let without = [
        "at pos",
        "grasped",
        "in",
        "robot at",
        "robot near",
        "grasp",
        "place",
        "move to",
        "idle",
    ];
    s.set_skills(&without).unwrap();
    let e = s
        .set_goals_text(&s.domain().scene().goal_text.clone())
        .unwrap_err()
        .to_string();
    assert!(e.contains("place in") && e.contains("not enabled"), "{e}");
    assert!(
        s.set_skills(&["fly"])
            .unwrap_err()
            .to_string()
            .contains("fly")
    );
    s.close();
    // The per-task library: tableware has no container nodes, as in the study.
    let t = bt_sim::TaskSimulator::load("tableware").unwrap();
    assert!(t.library().get("place in").is_none() && t.library().get("in").is_none());
    assert!(
        bt_sim::TaskSimulator::load("trashpicking")
            .unwrap()
            .library()
            .get("place in")
            .is_some()
    );
}

#[test]
fn complete_proposes_the_planned_additions_without_simulating() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = tree(
        r#"s( "green cube" in "bowl"? "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? )"#,
    );
    let out = s.complete(&t).unwrap();
    assert_eq!(out.len(), 1);
    let c = &out[0];
    assert_eq!(c.method, "planner");
    assert!(
        c.expanded.iter().any(|e| e.contains("green cube")),
        "{:?}",
        c.expanded
    );
    assert!(
        c.tree.size() > t.size() && c.text.contains("place \"green cube\" in \"bowl\"!"),
        "{}",
        c.text
    );
    bt_core::validate::validate(&c.tree, s.domain().library()).unwrap();
    // A locked condition stays as it is; a tree that already succeeds gets no proposal.
    let mut locked = t.clone();
    let green = locked.root().children()[0].id();
    locked.set_locked(green, true).unwrap();
    for c in s.complete(&locked).unwrap() {
        assert!(bt_core::grammar::locks_kept(&c.tree, &locked));
        assert!(
            !c.expanded.iter().any(|e| e.contains("green cube")),
            "{:?}",
            c.expanded
        );
    }
    assert!(s.complete(&solution("cubes_and_bowl")).unwrap().is_empty());
    s.close();
}

#[test]
fn feedback_reorders_nudges_and_locks_then_replans() {
    let s = Session::start(
        "cubes_and_bowl",
        Settings {
            budget: Budget::default().evaluations(40),
            ..Settings::default()
        },
    )
    .unwrap();
    let until = |run| {
        let mut seen = Vec::new();
        while let Some(e) = s.next_event(std::time::Duration::from_secs(120)) {
            let done = matches!(&e, bt_assistant::Event::Finished { run: r, .. } if *r == run);
            seen.push(e);
            if done {
                return seen;
            }
        }
        panic!("no end of {run}");
    };
    assert!(
        s.feedback("move the green cube first")
            .unwrap_err()
            .to_string()
            .contains("no goals")
    );
    until(
        s.set_goals(&s.domain().scene().goal_tree().unwrap())
            .unwrap(),
    );
    // Ordering: the planned tree starts with the green cube's subtree.
    let f = s.feedback("No, move the green cube first").unwrap();
    assert_eq!(
        f.request,
        bt_assistant::FeedbackRequest::First {
            object: "green cube".into()
        }
    );
    let events = until(f.run);
    assert!(
        matches!(&events[0], bt_assistant::Event::FeedbackApplied { run, .. } if *run == f.run)
    );
    let planned = events
        .iter()
        .find_map(|e| match e {
            bt_assistant::Event::Planned { text, .. } => Some(text.clone()),
            _ => None,
        })
        .unwrap();
    assert!(
        planned.starts_with(r#"s( f( "green cube" in "bowl"?"#),
        "{planned}"
    );
    // Nudging: the blue cube's goal a bit further left (the person's left, from the
    // scene's `right` direction): its offset moves by 5 cm and the goals are re-planned.
    let f = s.feedback("put the blue cube a bit further left").unwrap();
    until(f.run);
    assert!(f.changes[0].contains("blue cube"), "{:?}", f.changes);
    // Locking: the red cube's subtree of the best tree is locked and kept.
    let f = s.feedback("don't touch the red cube").unwrap();
    let events = until(f.run);
    let best = s.best().unwrap().tree;
    assert!(!best.locked_nodes().is_empty(), "{:?}", f.changes);
    for e in &events {
        if let bt_assistant::Event::Improved { tree: t, .. } = e {
            assert_eq!(t.locked_nodes().len(), best.locked_nodes().len());
        }
    }
    assert!(
        s.feedback("sing a song")
            .unwrap_err()
            .to_string()
            .contains("names no object")
    );
    s.close();
}

/// Label boxes of a picture's object labels (font size 10), estimated as the picture
/// places them: 5.6 px per character, 11 px high.
fn label_boxes(svg: &str) -> Vec<(String, [f64; 4])> {
    svg.split("<text ")
        .skip(1)
        .filter(|t| t.contains("font-size=\"10\"") && !t.contains(">0.5 m<"))
        .map(|t| {
            let num = |key: &str| -> f64 {
                let at = t.find(key).unwrap() + key.len();
                t[at..].split('"').next().unwrap().parse().unwrap()
            };
            let name = t
                .split('>')
                .nth(1)
                .unwrap()
                .split('<')
                .next()
                .unwrap()
                .to_string();
            let (x, y) = (num("x=\""), num("y=\""));
            let half = 5.6 * name.chars().count() as f64 / 2.0;
            (name, [x - half, y - 9.0, x + half, y + 2.0])
        })
        .collect()
}

#[test]
fn pictures_are_readable_labels_do_not_collide_and_the_held_object_shows() {
    let s = Session::start("cubes_and_bowl", Settings::default()).unwrap();
    let t = solution("cubes_and_bowl");
    let replay = s.replay(&t, 1).unwrap();
    for tick in [1, 10, replay.frames.len() as u64] {
        let svg = s.picture(&t, tick).unwrap();
        let boxes = label_boxes(&svg);
        assert!(boxes.len() >= 5, "{boxes:?}");
        for (i, (a, ba)) in boxes.iter().enumerate() {
            for (b, bb) in &boxes[i + 1..] {
                let apart = ba[2] <= bb[0] || bb[2] <= ba[0] || ba[3] <= bb[1] || bb[3] <= ba[1];
                assert!(apart, "tick {tick}: labels {a:?} and {b:?} overprint");
            }
        }
        assert!(svg.contains(">0.5 m<"), "a scale bar");
    }
    let held = replay.frames.iter().find(|f| f.held.is_some()).unwrap();
    let svg = s.picture(&t, held.tick).unwrap();
    assert!(svg.contains(&format!("{} (held)", held.held.as_deref().unwrap())));
    s.close();
    // Static obstacles are drawn and named: tableware's table and chair.
    let s = Session::start("tableware", Settings::default()).unwrap();
    let svg = s.picture(&solution("tableware"), 0).unwrap();
    assert!(svg.contains(">table<") && svg.contains(">chair<"));
    s.close();
}

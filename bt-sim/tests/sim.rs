//! The simulated world and the score: reference solutions in physics, the checks of
//! docs/score.md, failure messages, the planning world, bad scenes, determinism and pictures.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_score::StudyScore;
use bt_sim::messages;
use bt_sim::scene_svg;
use bt_sim::{PlanningWorld, Scene, TaskSimulator};
use std::sync::Arc;

const TASKS: [&str; 4] = ["demo", "cubes_and_bowl", "tableware", "trashpicking"];

fn solution(task: &str) -> String {
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path).unwrap()
}

fn tree(sim: &TaskSimulator, text: &str) -> BehaviorTree {
    import(
        text,
        sim.library(),
        Format::StringForm,
        &Origin::Text("test tree".into()),
    )
    .unwrap()
    .tree
}

fn run(sim: &TaskSimulator, text: &str) -> StudyScore {
    let t = tree(sim, text);
    let mut scorer = sim.scorer(None);
    sim.episode(&t, &mut scorer).unwrap();
    scorer.last_report().unwrap().clone()
}

#[test]
fn reference_solutions_reach_every_goal_in_physics() {
    for task in TASKS {
        let sim = TaskSimulator::load(task).unwrap();
        let r = run(&sim, &solution(task));
        assert!(r.success(), "{task}: {:?}", r.true_goals);
        assert_eq!(r.end, Some(EpisodeEnd::Success), "{task}");
        // The JSON copy is the same tree.
        let path = format!(
            "{}/../bt-sim/tasks/solutions/{task}.json",
            env!("CARGO_MANIFEST_DIR")
        );
        let json = import(
            &std::fs::read_to_string(path).unwrap(),
            sim.library(),
            Format::Json,
            &Origin::Code,
        )
        .unwrap()
        .tree;
        assert_eq!(json, tree(&sim, &solution(task)), "{task}");
    }
}

/// docs/score.md: a two-node tree failing on its first tick scores
/// (-20 - 0.2 - 0.01 + true goal terms at the start) x 200; the study's code gave about
/// -21933, -33789 and -24978 with its own start poses. Ours lands within 1 % for two tasks
/// and 1.5 % for tableware, whose Unity start poses differ from docs/tasks.md's (ours: -33279.83).
#[test]
fn two_node_failing_tree_matches_the_study() {
    for (task, study, tolerance) in [
        ("cubes_and_bowl", -21933.0, 0.01),
        ("tableware", -33789.0, 0.02),
        ("trashpicking", -24978.0, 0.01),
    ] {
        let sim = TaskSimulator::load(task).unwrap();
        let worst = sim.worst_score().unwrap();
        let relative = (worst - study).abs() / study.abs();
        assert!(
            relative < tolerance,
            "{task}: ours {worst:.2}, study {study}, off by {:.2} %",
            100.0 * relative
        );
        // And it is exactly the formula.
        let r = run(
            &sim,
            r#"s( grasped "knife"? )"#
                .replace(
                    "knife",
                    &sim.scene().objects.iter().find(|o| o.movable).unwrap().name,
                )
                .as_str(),
        );
        let goals = r.breakdown["true_goals"] / 200.0;
        assert!(
            (r.true_score - (-20.0 - 0.2 - 0.01 + goals) * 200.0).abs() < 1e-6,
            "{task}"
        );
        assert_eq!(sim.normaliser().unwrap().normalise(worst), Some(0.0));
    }
}

#[test]
fn score_checks_of_score_md() {
    let sim = TaskSimulator::load("trashpicking").unwrap();
    let reference = tree(&sim, &solution("trashpicking"));
    let root = reference.root().id();
    let subtasks: Vec<NodeId> = reference.root().children().iter().map(|c| c.id()).collect();
    let score = |t: &BehaviorTree| {
        let mut scorer = sim.scorer(None);
        sim.episode(t, &mut scorer).unwrap();
        scorer.last_report().unwrap().clone()
    };
    let all = score(&reference);
    assert!(all.success());
    // Reordering subtasks changes the score.
    let mut reordered = reference.clone();
    reordered.swap_children(root, 0, 2).unwrap();
    let reordered = score(&reordered);
    assert!(reordered.success());
    assert_ne!(all.true_score, reordered.true_score);
    // Doing fewer subtasks scores worse.
    let mut fewer = reference.clone();
    fewer.remove(subtasks[2]).unwrap();
    let fewer = score(&fewer);
    assert!(
        fewer.true_score < all.true_score,
        "fewer {} vs all {}",
        fewer.true_score,
        all.true_score
    );
    // A tree that solves the task and then fails scores better than one that idles.
    let mut then_fail = reference.clone();
    let can = Leaf::condition(
        "grasped",
        [("target_object", ParamValue::Object("can".into()))],
    );
    then_fail.insert(root, 3, Node::leaf(can)).unwrap();
    let then_fail = score(&then_fail);
    assert_eq!(then_fail.end, Some(EpisodeEnd::Failure));
    let idle = run(&sim, "s( idle! )");
    assert_eq!(idle.end, Some(EpisodeEnd::Timeout));
    assert!(idle.breakdown["timeout"] < 0.0);
    assert!(
        then_fail.true_score > idle.true_score,
        "{} vs {}",
        then_fail.true_score,
        idle.true_score
    );

    // A shorter base path scores better: the same subtask from a closer approach offset.
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let near = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "red cube"? grasp "red cube"! ) f( robot near "yellow cube"? move to "yellow cube" (-0.5, 0.0) 0.0! ) place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;
    let far = near.replace("(-0.5, 0.0) 0.0!", "(-0.5, 0.9) 0.0!");
    let (a, b) = (run(&sim, near), run(&sim, &far));
    assert!(
        a.breakdown["energy"] > b.breakdown["energy"],
        "{} vs {}",
        a.breakdown["energy"],
        b.breakdown["energy"]
    );
    assert!(a.true_score > b.true_score);
}

#[track_caller]
fn check_message(task: &str, text: &str, message: &str) {
    let sim = TaskSimulator::load(task).unwrap();
    let t = tree(&sim, text);
    let mut session = sim.start(&t).unwrap();
    let mut seen = Vec::new();
    while session.end().is_none() {
        session.tick().unwrap();
        seen.extend(session.report().failures.iter().cloned());
    }
    assert!(
        seen.iter().any(|f| f.message == message),
        "{text}: expected {message:?}, saw {seen:?}"
    );
    // A whole episode's score names the first of them.
    let score = sim.episode(&t, &mut sim.scorer(None)).unwrap();
    assert_eq!(score.first_failure.as_ref(), seen.first(), "{text}");
}

#[test]
fn failure_messages_are_the_studys() {
    check_message(
        "cubes_and_bowl",
        r#"s( grasp "red cube"! grasp "yellow cube"! )"#,
        messages::ALREADY_GRASPED,
    );
    check_message(
        "cubes_and_bowl",
        r#"s( move to "blue cube" (-0.5, 0.0) 0.0! grasp "blue cube"! )"#,
        &messages::blocked_on_top("green cube"),
    );
    check_message(
        "cubes_and_bowl",
        r#"s( grasp "yellow cube"! )"#,
        messages::OUT_OF_REACH,
    );
    check_message(
        "cubes_and_bowl",
        r#"s( place "red cube" in "bowl"! )"#,
        messages::NOT_GRASPED,
    );
    check_message(
        "tableware",
        r#"s( move to "plate" (0.0, 0.0) -1.57! )"#,
        &messages::base_blocked("table"),
    );
}

#[test]
fn a_slow_robot_runs_out_of_time() {
    let mut scene = Scene::task("cubes_and_bowl").unwrap();
    scene.robot.base_speed = 0.05;
    let sim = TaskSimulator::new(scene);
    let t = tree(&sim, r#"s( move to "yellow cube" (-0.5, 0.0) 0.0! )"#);
    let mut session = sim.start(&t).unwrap();
    let mut seen = Vec::new();
    while session.end().is_none() {
        session.tick().unwrap();
        seen.extend(
            session
                .report()
                .failures
                .iter()
                .map(|f| (session.ticks(), f.message.clone())),
        );
    }
    assert_eq!(seen, [(31, messages::TIMEOUT.to_string())]);
}

#[test]
fn the_planning_world_completes_at_once_and_fails_alike() {
    let scene = Arc::new(Scene::task("cubes_and_bowl").unwrap());
    let lib = NodeLibrary::study();
    let plan = |text: &str| {
        let t = import(text, &lib, Format::StringForm, &Origin::Code)
            .unwrap()
            .tree;
        let mut exec = Executor::new(&t, &lib).unwrap();
        let mut world = PlanningWorld::new(scene.clone());
        let r = exec.tick(&mut world).unwrap().clone();
        (r, world)
    };
    let (r, _) = plan(
        r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! place "green cube" in "bowl"! )"#,
    );
    assert_eq!(
        r.failures[0].message,
        messages::OUT_OF_REACH,
        "the bowl is 0.94 m away"
    );
    let (r, world) = plan(
        r#"s( move to "green cube" (-0.5, 0.0) 0.0! grasp "green cube"! move to "bowl" (-0.5, 0.0) 0.0! place "green cube" in "bowl"! )"#,
    );
    assert_eq!(r.root, Some(Status::Success), "{:?}", r.failures);
    let green = world
        .sim_state()
        .world
        .object("green cube")
        .unwrap()
        .position;
    assert!(
        (green[0] - 2.0).abs() < 1e-9 && (green[1] + 0.3).abs() < 1e-9,
        "{green:?}"
    );
    let (r, _) = plan(r#"s( move to "blue cube" (-0.5, 0.0) 0.0! grasp "blue cube"! )"#);
    assert_eq!(
        r.failures
            .iter()
            .map(|f| f.message.as_str())
            .collect::<Vec<_>>(),
        ["Object is blocked by green cube on top"]
    );
    let tableware = Arc::new(Scene::task("tableware").unwrap());
    let t = import(
        r#"s( move to "plate" (0.0, 0.4) -1.57! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let mut world = PlanningWorld::new(tableware);
    let r = Executor::new(&t, &lib)
        .unwrap()
        .tick(&mut world)
        .unwrap()
        .clone();
    assert_eq!(r.failures[0].message, "Base blocked by table");
}

#[test]
fn physics_settles_dropped_objects() {
    // Stack red on yellow: after the release the cube falls 1 cm and comes to rest on top.
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let text = r#"s( grasp "red cube"! move to "yellow cube" (-0.5, 0.0) 0.0! place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! idle! )"#;
    let t = tree(&sim, text);
    let mut session = sim.start(&t).unwrap();
    for _ in 0..60 {
        session.tick().unwrap();
    }
    let red = session
        .world()
        .sim_state()
        .world
        .object("red cube")
        .unwrap()
        .position;
    assert!(
        (red[0] - 2.0).abs() < 0.01 && red[1].abs() < 0.01 && (red[2] - 0.09).abs() < 0.005,
        "{red:?}"
    );
    // Physics stepped only while something moved.
    assert!(
        session.world().physics_steps() < 60 * 10 / 2,
        "{} steps",
        session.world().physics_steps()
    );
}

/// Where `object` rests after `text` runs 40 ticks in tableware, with rapier's CCD on or off.
fn rest_in_tableware(text: &str, object: &str, ccd: bool) -> [f64; 3] {
    let mut scene = Scene::task("tableware").unwrap();
    scene.timing.ccd = ccd;
    let sim = TaskSimulator::new(scene);
    let mut session = sim.start(&tree(&sim, text)).unwrap();
    for _ in 0..40 {
        session.tick().unwrap();
    }
    session
        .world()
        .sim_state()
        .world
        .object(object)
        .unwrap()
        .position
}

#[test]
fn the_highest_drops_land_on_the_plate_without_ccd() {
    // CCD is off by default (docs/tasks.md "Physics"): the farthest fall a place allows (its
    // offset's z at the bound 0.1 m, plus the release gap) must still stop on the 2 cm plate,
    // where it stops with CCD on, and not pass through it to the table.
    let check = |object: &str, approach: &str, offset: &str, rest_z: f64| {
        let text = format!(
            r#"sm( move to "{object}" {approach} -1.57! grasp "{object}"! move to "plate" (0.0, 0.75) -1.57! place "{object}" at "plate" {offset} 0.0! idle! )"#
        );
        let off = rest_in_tableware(&text, object, false);
        let on = rest_in_tableware(&text, object, true);
        assert!(
            (off[2] - rest_z).abs() < 0.003,
            "{object}: rests at {off:?}"
        );
        let apart = off
            .iter()
            .zip(on)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>();
        assert!(
            apart.sqrt() < 0.002,
            "{object}: {off:?} without CCD, {on:?} with it"
        );
    };
    // The plate's top is at z = 0.32; the fork and knife are 1 cm thick, the glass 12 cm high.
    check("fork", "(-0.5, 0.0)", "(0.0, 0.0, 0.1)", 0.325);
    check("knife", "(0.0, 0.65)", "(0.05, 0.0, 0.1)", 0.325);
    check("glass", "(0.0, 0.5)", "(0.0, 0.0, 0.1)", 0.38);
}

#[test]
fn bad_scenes_are_refused_with_the_reason() {
    let base = Scene::task("cubes_and_bowl").unwrap();
    let good = base.to_json();
    let edit = |f: &dyn Fn(&mut Scene)| {
        let mut s = base.clone();
        f(&mut s);
        s.to_json()
    };
    let cases = [
        (
            edit(&|s| s.goals[0] = s.goals[0].replace("red cube", "pink cube")),
            "\"pink cube\" is not an object",
        ),
        (
            edit(&|s| {
                s.objects[4].shape = bt_sim::Shape::OpenCylinder {
                    diameter: -0.2,
                    height: 0.1,
                }
            }),
            "size = -0.2",
        ),
        (
            edit(&|s| s.objects[3].position[2] = 0.05),
            "overlap at the start",
        ),
        (
            edit(&|s| s.goals[2] = r#""green cube" in "red cube"?"#.into()),
            "is not Container",
        ),
        (
            edit(&|s| s.objects[0].container = true),
            "cannot hold anything",
        ),
        (
            edit(&|s| s.objects[1].name = "red cube".into()),
            "defined twice",
        ),
        (
            good.replacen("\"tick_limit\"", "\"tick_limits\"", 1),
            "unknown field",
        ),
        // A colour that would break out of an SVG attribute.
        (
            edit(&|s| s.objects[3].colour = r#""/><script>alert(1)</script><x a=""#.into()),
            "is not a colour",
        ),
        (
            edit(&|s| s.objects[3].colour = "#12345".into()),
            "is not a colour",
        ),
    ];
    for (text, needle) in cases {
        let e = Scene::from_json_str(&text, "test").unwrap_err().to_string();
        assert!(e.contains(needle), "{e} should mention {needle}");
    }
    assert!(Scene::load("no_such_task").is_err_and(|e| e.to_string().contains("unknown task")));
    for colour in ["#abc", "#a1b2c3", "#a1b2c3d4", "tomato"] {
        let text = edit(&|s| s.objects[3].colour = colour.into());
        assert!(
            Scene::from_json_str(&text, "test").is_ok(),
            "{colour} is a colour"
        );
    }
    // Scenes load from TOML as well.
    let dir = std::env::temp_dir().join(format!("betr-scene-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("cubes.toml");
    std::fs::write(&path, toml::to_string(&base).unwrap()).unwrap();
    assert_eq!(Scene::load(path.to_str().unwrap()).unwrap(), base);
    assert_eq!(
        Scene::from_json_str(&good, "round trip").unwrap(),
        Scene::task("cubes_and_bowl").unwrap()
    );
}

#[test]
fn episodes_are_deterministic_on_any_thread_count() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let mut trees: Vec<BehaviorTree> = (0..6)
        .map(|_| tree(&sim, &solution("cubes_and_bowl")))
        .collect();
    trees.push(tree(
        &sim,
        r#"s( grasp "red cube"! move to "bowl" (-0.5, 0.0) 0.0! place "red cube" in "bowl"! )"#,
    ));
    let one = sim.run_batch(&trees, || sim.scorer(None), 1);
    let two = sim.run_batch(&trees, || sim.scorer(None), 2);
    assert_eq!(one, two);
    let bits = |r: &Result<Score, CoreError>| r.as_ref().map(|s| s.true_score().to_bits()).unwrap();
    assert_eq!(bits(&one[0]), bits(&one[5]));
}

#[test]
fn scene_pictures_show_the_moment() {
    let sim = TaskSimulator::load("tableware").unwrap();
    let t = tree(&sim, &solution("tableware"));
    let session = sim.start(&t).unwrap();
    let svg = scene_svg(
        sim.scene(),
        session.world().sim_state(),
        &sim.true_goals(),
        "start & <goals>",
    );
    assert!(svg.starts_with("<svg") && svg.contains("start &amp; &lt;goals&gt;"));
    assert_eq!(
        svg.matches("stroke-dasharray=\"4 3\"").count(),
        3,
        "three goal outlines"
    );
    assert!(svg.contains(">plate</text>") && svg.contains(">chair</text>"));
}

/// Extreme numbers are refused when a scene loads, naming the field and
/// the range; a scene built in code that makes the physics engine panic gives that
/// episode an error instead of ending the batch or the caller's thread.
#[test]
fn extreme_scenes_are_refused_and_physics_panics_are_caught() {
    let base = Scene::task("trashpicking").unwrap();
    let bin = base
        .objects
        .iter()
        .position(|o| o.name == "yellow bin")
        .unwrap();
    let edit = |f: &dyn Fn(&mut Scene)| {
        let mut s = base.clone();
        f(&mut s);
        s.to_json()
    };
    let huge_bin = |s: &mut Scene| {
        s.objects[bin].shape = bt_sim::Shape::OpenBox {
            size: [0.3, 3.4e38],
            height: 0.2,
        }
    };
    let cases: [(String, &str); 8] = [
        (
            edit(&huge_bin),
            "\"yellow bin\" size = 3.4e38 is outside (0, 20]",
        ),
        (
            edit(&|s| s.timing.substeps = 0),
            "timing.substeps = 0 is outside [1, 1000]",
        ),
        (
            edit(&|s| s.timing.substeps = 1_000_000_000),
            "timing.substeps = 1000000000",
        ),
        (
            edit(&|s| s.objects[0].position[0] = 1e300),
            "position[0] = 1e300 is outside [-50, 50]",
        ),
        (
            edit(&|s| s.robot.base_speed = 0.0),
            "robot.base_speed = 0 is outside (0, 10]",
        ),
        (edit(&|s| s.timing.tick = -0.2), "timing.tick = -0.2"),
        (
            edit(&|s| s.timing.settle_speed = -0.01),
            "timing.settle_speed = -0.01 is outside [0, 1]",
        ),
        (
            edit(&|s| s.timing.calm_ticks = 0),
            "timing.calm_ticks = 0 is outside [1, 100]",
        ),
    ];
    for (text, needle) in cases {
        let e = Scene::from_json_str(&text, "test").unwrap_err().to_string();
        assert!(e.contains(needle), "{e} should mention {needle}");
        assert!(e.len() < 300, "short message: {e}");
    }
    // Built in code, past the checks: the episode reports the panic as its error.
    let mut scene = base.clone();
    huge_bin(&mut scene);
    let sim = TaskSimulator::new(scene);
    let t = tree(&sim, &solution("trashpicking"));
    let results = sim.run_batch(&[t.clone(), t], || sim.scorer(None), 2);
    for r in results {
        let e = r.expect_err("parry3d panics on this bin");
        assert!(e.to_string().contains("panicked"), "{e}");
    }
    // Step by step (an editor's episode): the tick after the panic is an error.
    let mut episode = sim.start(&tree(&sim, &solution("trashpicking"))).unwrap();
    let mut error = None;
    while episode.end().is_none() && error.is_none() {
        error = episode.tick().err();
    }
    let e = error.expect("a physics error").to_string();
    assert!(e.contains("physics panicked in an earlier tick"), "{e}");
}

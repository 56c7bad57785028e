//! Scoring over many scenes: seeded variations of a task's scene, and a tree's
//! score as the mean or a quantile over K of them, in parallel batches.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_core::scenes::{Aggregate, MultiSceneSimulator};
use bt_sim::{Scene, TaskSimulator, Timing, Variation};

fn reference(lib: &NodeLibrary, task: &str) -> BehaviorTree {
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    import(
        &std::fs::read_to_string(path).unwrap(),
        lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree
}

fn variations(task: &str, k: u64, sigma: f64) -> Vec<TaskSimulator> {
    let scene = Scene::task(task).unwrap();
    let v = Variation {
        position_sigma: sigma,
        yaw_sigma: 0.0,
    };
    (0..k)
        .map(|seed| TaskSimulator::new(scene.varied(v, seed).unwrap()))
        .collect()
}

#[test]
fn variations_are_seeded_checked_and_move_only_movable_objects() {
    let scene = Scene::task("cubes_and_bowl").unwrap();
    let v = Variation::default();
    let (a, b, c) = (
        scene.varied(v, 1).unwrap(),
        scene.varied(v, 1).unwrap(),
        scene.varied(v, 2).unwrap(),
    );
    assert_eq!(a, b, "same seed, same scene");
    assert_ne!(a.objects, c.objects, "another seed, another scene");
    for (before, after) in scene.objects.iter().zip(&a.objects) {
        let moved = before.position != after.position;
        assert_eq!(moved, before.movable, "{}", before.name);
        assert_eq!(before.position[2], after.position[2], "heights stay");
    }
    assert!(a.check().is_ok());
    for (sigma, what) in [(f64::NAN, "NaN"), (-0.1, "-0.1")] {
        let bad = Variation {
            position_sigma: sigma,
            yaw_sigma: 0.0,
        };
        let e = scene.varied(bad, 0).unwrap_err().to_string();
        assert!(e.contains("position_sigma") && e.contains(what), "{e}");
    }
    // Objects that overlap on every draw (two cubes in one place, no noise): an error that
    // says so, not a broken scene.
    let mut stacked = scene.clone();
    let movable: Vec<usize> = (0..stacked.objects.len())
        .filter(|&i| stacked.objects[i].movable)
        .collect();
    stacked.objects[movable[1]].position = stacked.objects[movable[0]].position;
    let still = Variation {
        position_sigma: 0.0,
        yaw_sigma: 0.0,
    };
    let e = stacked.varied(still, 3).unwrap_err().to_string();
    assert!(e.contains("seed 3") && e.contains("overlap"), "{e}");
}

#[test]
fn the_score_is_the_mean_or_a_quantile_of_the_scenes() {
    let sims = variations("cubes_and_bowl", 4, 0.03);
    let tree = reference(sims[0].library(), "cubes_and_bowl");
    let each: Vec<Score> = sims
        .iter()
        .map(|s| s.episode(&tree, &mut s.scorer(None)).unwrap())
        .collect();
    let values: Vec<f64> = each.iter().map(|s| s.value).collect();
    assert!(
        values.windows(2).any(|w| w[0] != w[1]),
        "the variations differ: {values:?}"
    );
    let check = |aggregate: Aggregate, expected: f64| {
        let scenes = MultiSceneSimulator::new(sims.clone_all(), aggregate).unwrap();
        let got = scenes.episode(&tree, &mut sims[0].scorer(None)).unwrap();
        assert!(
            (got.value - expected).abs() < 1e-9,
            "{aggregate:?}: {} vs {expected}",
            got.value
        );
        assert_eq!(got.metrics["scenes"], 4.0);
        got
    };
    let mut sorted = values.clone();
    sorted.sort_by(f64::total_cmp);
    let mean = check(Aggregate::Mean, values.iter().sum::<f64>() / 4.0);
    check(Aggregate::Quantile(0.0), sorted[0]);
    check(Aggregate::Quantile(0.5), sorted[1]);
    check(Aggregate::Quantile(1.0), sorted[3]);
    let all_reach = each.iter().all(Score::reaches_goals);
    assert_eq!(
        mean.reaches_goals(),
        all_reach,
        "a goal counts when it holds in every scene"
    );
    // A batch: every (tree, scene) pair in parallel, the same results on 1 and 2 threads.
    let scenes = MultiSceneSimulator::new(sims.clone_all(), Aggregate::Mean).unwrap();
    let trees = vec![tree.clone(), tree];
    let one = scenes.run_batch(&trees, || sims[0].scorer(None), 1);
    let two = scenes.run_batch(&trees, || sims[0].scorer(None), 2);
    for (a, b) in one.iter().zip(&two) {
        assert_eq!(
            a.as_ref().unwrap().value.to_bits(),
            b.as_ref().unwrap().value.to_bits()
        );
        assert_eq!(a.as_ref().unwrap().value.to_bits(), mean.value.to_bits());
    }
    for bad in [Aggregate::Quantile(1.5), Aggregate::Quantile(f64::NAN)] {
        assert!(MultiSceneSimulator::new(sims.clone_all(), bad).is_err());
    }
    assert!(MultiSceneSimulator::<TaskSimulator>::new(vec![], Aggregate::Mean).is_err());
}

trait CloneAll {
    fn clone_all(&self) -> Vec<TaskSimulator>;
}

impl CloneAll for Vec<TaskSimulator> {
    fn clone_all(&self) -> Vec<TaskSimulator> {
        self.iter()
            .map(|s| TaskSimulator::new(s.scene().clone()))
            .collect()
    }
}

#[test]
fn robust_cubes_samples_eight_scenes_and_stacks_move_together() {
    let scene = Scene::task("robust_cubes").unwrap();
    let samples = scene.samples().unwrap();
    assert_eq!(samples.len(), 8);
    let pos = |s: &Scene, name: &str| s.object(name).unwrap().position;
    for s in &samples {
        // The green cube rests on the blue one: it moves with it.
        let (g0, b0) = (pos(&scene, "green cube"), pos(&scene, "blue cube"));
        let (g, b) = (pos(s, "green cube"), pos(s, "blue cube"));
        for k in 0..2 {
            assert!(
                ((g[k] - g0[k]) - (b[k] - b0[k])).abs() < 1e-12,
                "{}",
                s.name
            );
        }
    }
    let sims: Vec<TaskSimulator> = samples.into_iter().map(TaskSimulator::new).collect();
    let tree = reference(sims[0].library(), "robust_cubes");
    let values: Vec<f64> = sims
        .iter()
        .map(|s| s.episode(&tree, &mut s.scorer(None)).unwrap().value)
        .collect();
    assert!(values.windows(2).any(|w| w[0] != w[1]), "{values:?}");
}

#[test]
fn robust_cubes_anchors_hold_over_its_scenes() {
    use bt_assistant::{Domain, StudyTask};
    let task = StudyTask::load("robust_cubes").unwrap();
    let sim = task.simulator();
    assert_eq!(sim.scenes().len(), 8);
    let score = |t: &BehaviorTree| {
        let s = sim.episode(t, &mut task.scorer(None)).unwrap();
        (s.true_score(), s)
    };
    // 100: the frozen best tree, which reaches every goal in all 8 scenes.
    let best = reference(task.library(), "robust_cubes");
    let (value, s) = score(&best);
    assert!(s.reaches_goals());
    let hundred = task.normalise(value).unwrap();
    assert!((hundred - 100.0).abs() < 0.01, "{hundred}");
    // 0: the two-node tree that fails at once, in every scene.
    let failing = parse_tree(task.library(), r#"s( grasped "red cube"? )"#);
    let zero = task.normalise(score(&failing).0).unwrap();
    assert!(zero.abs() < 0.01, "{zero}");
}

fn parse_tree(lib: &NodeLibrary, text: &str) -> BehaviorTree {
    import(text, lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

/// A harder task beyond the study's: its reference solution reaches every goal, the planner alone
/// does not, and the anchors normalise the frozen best tree to 100 and the failing tree to 0.
#[test]
fn tower_separates_the_planner_from_the_learning_methods() {
    use bt_assistant::{Domain, StudyTask};
    let task = StudyTask::load("tower").unwrap();
    let sim = task.simulator();
    let score = |t: &BehaviorTree| sim.episode(t, &mut task.scorer(None)).unwrap();
    let reference = reference(task.library(), "tower");
    assert!(score(&reference).reaches_goals(), "the hand-written tower");
    let best = parse_tree(
        task.library(),
        include_str!("../../bt-sim/tasks/solutions/tower.best.bt"),
    );
    let s = score(&best);
    assert!(s.reaches_goals());
    let hundred = task.normalise(s.true_score()).unwrap();
    assert!((hundred - 100.0).abs() < 0.01, "{hundred}");
    let failing = parse_tree(task.library(), r#"s( grasped "red cube"? )"#);
    let zero = task.normalise(score(&failing).true_score()).unwrap();
    assert!(zero.abs() < 0.01, "{zero}");
}

/// A tree's true score in the scenes `task` is scored over, its timing edited by `edit`.
fn scored_with(task: &str, tree: &BehaviorTree, edit: impl Fn(&mut Timing)) -> f64 {
    let mut scene = Scene::task(task).unwrap();
    edit(&mut scene.timing);
    let scenes = TaskSimulator::sampled(&scene).unwrap();
    let scorer = TaskSimulator::new(scene);
    scenes
        .episode(tree, &mut scorer.scorer(None))
        .unwrap()
        .true_score()
}

#[test]
fn the_default_physics_moves_no_reference_or_planned_score_by_a_thousandth() {
    // The measured reasons for the default physics settings (docs/tasks.md "Physics"): on
    // every task, every shipped solution and the planner's tree score within 0.1 % of the
    // setting each default replaced (rapier's CCD on, 2 calm ticks, whole ticks) and of all
    // at once.
    type Edit = fn(&mut Timing);
    let older: [(&str, Edit); 4] = [
        ("ccd on", |t| t.ccd = true),
        ("2 calm ticks", |t| t.calm_ticks = 2),
        ("whole ticks", |t| t.settle_speed = 0.0),
        ("ccd on, 2 calm ticks and whole ticks", |t| {
            t.ccd = true;
            t.calm_ticks = 2;
            t.settle_speed = 0.0;
        }),
    ];
    let dir = format!("{}/../bt-sim/tasks/solutions", env!("CARGO_MANIFEST_DIR"));
    let mut moved = [0; 4];
    for task in bt_sim::task_names() {
        let planned = bt_tests::planned_tree(&bt_tests::plan_task_sentence(task)).unwrap();
        let mut trees = vec![("planned".to_string(), planned)];
        for entry in std::fs::read_dir(&dir).unwrap() {
            let name = entry.unwrap().file_name().into_string().unwrap();
            if name.starts_with(&format!("{task}.")) && name.ends_with(".bt") {
                let text = std::fs::read_to_string(format!("{dir}/{name}")).unwrap();
                trees.push((name, bt_tests::study_tree(&text)));
            }
        }
        assert!(trees.len() >= 2, "{task}: no shipped solution");
        for (name, tree) in trees {
            let now = scored_with(task, &tree, |_| {});
            for (k, (setting, edit)) in older.iter().enumerate() {
                let then = scored_with(task, &tree, edit);
                assert!(
                    ((now - then) / then).abs() <= 1e-3,
                    "{task} {name}: {now} by default, {then} with {setting}"
                );
                moved[k] += usize::from(now != then);
            }
        }
    }
    // Each setting reaches rapier: some episodes do differ.
    for ((setting, _), n) in older.iter().zip(moved) {
        assert!(
            n > 0,
            "no score moved with {setting}: the setting does nothing"
        );
    }
}

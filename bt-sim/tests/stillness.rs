//! When physics stops stepping: a free body that ends `timing.calm_ticks` ticks nearly still
//! no longer keeps the world stepping, and a tick's steps end early once every free body
//! has moved slower than `timing.settle_speed` for two steps (docs/tasks.md "Physics").
//! Neither may freeze a body that is about to topple: a cube placed overhanging another
//! must come to rest where it does with two calm ticks and whole ticks (the older rule).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_sim::{Scene, TaskSimulator, Timing};

/// Where the red cube rests 40 ticks after it was placed on the yellow cube with its
/// centre `overhang` metres past the yellow cube's centre, and the physics steps it took.
fn rest(overhang: f64, edit: fn(&mut Timing)) -> ([f64; 3], u64) {
    let mut scene = Scene::task("cubes_and_bowl").unwrap();
    edit(&mut scene.timing);
    let sim = TaskSimulator::new(scene);
    let text = format!(
        r#"sm( move to "red cube" (-0.26, -0.34) 0.92! grasp "red cube"! move to "yellow cube" (-0.43, 0.0) 0.0! place "red cube" at "yellow cube" ({overhang}, 0.0, 0.06) 0.0! idle! )"#
    );
    let tree = import(
        &text,
        sim.library(),
        Format::StringForm,
        &Origin::Text("overhang".into()),
    )
    .unwrap()
    .tree;
    let mut session = sim.start(&tree).unwrap();
    for _ in 0..40 {
        session.tick().unwrap();
    }
    let world = session.world();
    let red = world.sim_state().world.object("red cube").unwrap().position;
    (red, world.physics_steps())
}

#[test]
fn the_stopping_rules_rest_cubes_where_the_older_rule_does() {
    type Edit = fn(&mut Timing);
    let older: Edit = |t| {
        t.calm_ticks = 2;
        t.settle_speed = 0.0;
    };
    let rules: [(&str, Edit); 2] = [
        ("one calm tick, whole ticks", |t| t.settle_speed = 0.0),
        ("the defaults", |_| {}),
    ];
    // The yellow cube (6 cm) stands on the table: a cube resting on it has its centre near
    // 9 cm, one that fell off near 3 cm. `Some(on_top)` where the outcome is clear.
    let check = |overhang: f64, on_top: Option<bool>| {
        let (then, steps_then) = rest(overhang, older);
        for (rule, edit) in rules {
            let (now, steps_now) = rest(overhang, edit);
            if let Some(on_top) = on_top {
                assert_eq!(
                    now[2] > 0.085,
                    on_top,
                    "overhang {overhang}, {rule}: rests at {now:?}"
                );
            }
            let apart = now
                .iter()
                .zip(then)
                .map(|(a, b)| (a - b).powi(2))
                .sum::<f64>()
                .sqrt();
            assert!(
                apart < 0.003,
                "overhang {overhang}: {now:?} with {rule}, {then:?} with the older rule"
            );
            assert!(
                steps_now <= steps_then,
                "overhang {overhang}: {steps_now} steps with {rule}, {steps_then} before"
            );
        }
    };
    // The place lands about two centimetres past its offset; the cube topples from an
    // offset near 0.02 on.
    check(0.0, Some(true));
    check(0.01, Some(true));
    check(0.018, None);
    check(0.0195, None);
    check(0.02, None);
    check(0.03, Some(false));
    check(0.05, Some(false));
    // And every millimetre between, near the edge above all.
    for mm in 0..=50 {
        check(f64::from(mm) / 1000.0, None);
    }
}

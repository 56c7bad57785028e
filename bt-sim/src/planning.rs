//! What the planner and the language models need from a scene: its objects and words
//! ([`scene_info`]), and default parameters for planned actions ([`planned_defaults`]).

use crate::scene::Scene;
use crate::state::Geometry;
use bt_core::goals::{SceneInfo, SceneObject};
use bt_core::prelude::*;
use std::f64::consts::PI;

/// The scene as translators and resolvers see it.
pub fn scene_info(scene: &Scene) -> SceneInfo {
    SceneInfo {
        objects: scene
            .objects
            .iter()
            .map(|o| SceneObject {
                name: o.name.clone(),
                movable: o.movable,
                container: o.container,
                position: o.position,
                half_extents: o.shape.half_extents(),
            })
            .collect(),
        description: scene.description.clone(),
        relative_words: scene.relative_words.clone(),
        right: scene.right,
        front: scene.front,
    }
}

#[expect(
    clippy::approx_constant,
    reason = "the angle parameter's bound is 3.14, not pi"
)]
const HALF_TURN: f64 = 3.14;

fn round2(x: f64) -> f64 {
    (x * 100.0).round() / 100.0
}

/// The approach pose (offset from X, yaw) a planned `move to X` gets (docs/algorithms.md): toward
/// the robot's start at 0.4 m plus half of X's width, facing X; if the footprint would hit a
/// static obstacle there, the nearest collision-free pose around X (rings 5 cm apart,
/// directions 15 degrees apart, nearest first) that the robot can also drive to in a straight
/// line from its start, still facing X.
pub fn approach(scene: &Scene, target: &str) -> Option<([f64; 2], f64)> {
    let x = scene.object(target)?;
    let g = Geometry::new(scene);
    let h = x.shape.half_extents();
    let r0 = 0.4 + h[0].max(h[1]);
    let start = scene.base_start;
    let (dx, dy) = (start[0] - x.position[0], start[1] - x.position[1]);
    let a0 = if dx.hypot(dy) > 1e-9 {
        dy.atan2(dx)
    } else {
        PI
    };
    let pose = |r: f64, a: f64| {
        let off = [round2(r * a.cos()), round2(r * a.sin())];
        // Within the angle parameter's bounds, [-3.14, 3.14].
        let yaw = round2((-off[1]).atan2(-off[0])).clamp(-HALF_TURN, HALF_TURN);
        (off, yaw)
    };
    for ring in 0..12 {
        let r = r0 + 0.05 * ring as f64;
        for k in 0..24 {
            // 0, +15, -15, +30, -30 ... degrees from the direction of the start.
            let step = ((k + 1) / 2) as f64 * (PI / 12.0) * if k % 2 == 1 { 1.0 } else { -1.0 };
            let (off, yaw) = pose(r, a0 + step);
            if off[0].abs() > 1.0 || off[1].abs() > 1.0 {
                continue;
            }
            let base = [x.position[0] + off[0], x.position[1] + off[1], yaw];
            if g.base_collision(base).is_none() && path_clear(&g, start, base) {
                return Some((off, yaw));
            }
        }
    }
    None
}

/// Whether the straight drive from `from` to `to` (checked every 5 cm, turning at the end)
/// stays clear of static obstacles.
fn path_clear(g: &Geometry, from: [f64; 3], to: [f64; 3]) -> bool {
    let d = (to[0] - from[0]).hypot(to[1] - from[1]);
    let steps = (d / 0.05).ceil().max(1.0) as usize;
    (1..steps).all(|k| {
        let f = k as f64 / steps as f64;
        g.base_collision([
            from[0] + (to[0] - from[0]) * f,
            from[1] + (to[1] - from[1]) * f,
            from[2],
        ])
        .is_none()
    })
}

/// Default parameters of planned actions in `scene`: approach poses for `move to`.
pub fn planned_defaults(scene: &Scene) -> impl Fn(&mut Leaf) + use<> {
    let scene = scene.clone();
    move |leaf: &mut Leaf| {
        if leaf.behavior != "move to" {
            return;
        }
        let Some(target) = leaf.object("target_object").map(str::to_string) else {
            return;
        };
        if let Some((off, yaw)) = approach(&scene, &target) {
            leaf.params.insert("offset".into(), ParamValue::Vec2(off));
            leaf.params.insert("angle".into(), ParamValue::Angle(yaw));
        }
    }
}

//! Goal preview for goal editors: the world state a set of goal conditions describes,
//! before anything is planned. Relative goals are resolved in dependency order, contained
//! objects are placed in their container, grasped objects in the gripper; a circular
//! reference, two goals for one object, or a pose that collides is refused with the reason.

use crate::binding::goal_of;
use crate::picture::scene_svg;
use crate::scene::Scene;
use crate::state::{Geometry, SimState};
use bt_core::prelude::*;
use bt_score::Goal;
use std::collections::BTreeMap;

/// The state the goals describe.
#[derive(Debug, Clone)]
pub struct Preview {
    /// Every object's pose (moved ones at their goal poses), base and held object.
    pub state: SimState,
    /// The objects the goals moved, with their poses: (name, position, yaw).
    pub moved: Vec<(String, [f64; 3], f64)>,
    /// The scene at the goal state as a top-down SVG, goals as outlines.
    pub svg: String,
}

fn refuse(message: String) -> CoreError {
    CoreError::Invalid {
        path: "goals".into(),
        message,
    }
}

/// The world the `goals` (condition leaves, or trees of them) describe in `scene`.
pub fn goal_preview(scene: &Scene, goals: &[Leaf]) -> Result<Preview, CoreError> {
    let g = Geometry::new(scene);
    let mut state = SimState::new(scene);
    let parsed: Vec<Goal> = goals
        .iter()
        .map(|l| {
            goal_of(scene, l, false).ok_or_else(|| {
                refuse(format!(
                    "{:?} is not a goal this preview understands",
                    l.behavior
                ))
            })
        })
        .collect::<Result<_, _>>()?;
    let index = |name: &str| {
        state.index(name).ok_or_else(|| {
            refuse(format!(
                "{name:?} is not an object of scene {:?}",
                scene.name
            ))
        })
    };
    // One goal per object.
    let mut by_target: BTreeMap<String, usize> = BTreeMap::new();
    for (k, goal) in parsed.iter().enumerate() {
        let target = match goal {
            Goal::AtPos { target, .. } | Goal::In { target, .. } | Goal::Grasped { target, .. } => {
                target.clone()
            }
            Goal::RobotAt { .. } | Goal::RobotNear { .. } => continue,
        };
        index(&target)?;
        if let Some(first) = by_target.insert(target.clone(), k) {
            return Err(refuse(format!(
                "goals {} and {} both place {target:?}",
                first + 1,
                k + 1
            )));
        }
    }
    // Resolve in dependency order: a goal relative to an object waits for that object's goal.
    let mut done = vec![false; parsed.len()];
    let mut moved = Vec::new();
    for _ in 0..parsed.len() {
        let mut progress = false;
        for (k, goal) in parsed.iter().enumerate() {
            if done[k] {
                continue;
            }
            let waits = match goal {
                Goal::AtPos { relative, .. } => by_target.get(relative).is_some_and(|&j| !done[j]),
                _ => false,
            };
            if waits {
                continue;
            }
            apply(scene, &g, &mut state, goal, &mut moved)?;
            done[k] = true;
            progress = true;
        }
        if !progress {
            break;
        }
    }
    if let Some(k) = done.iter().position(|d| !d) {
        let mut chain = Vec::new();
        let mut at = k;
        while let Goal::AtPos {
            target, relative, ..
        } = &parsed[at]
        {
            if chain.contains(target) {
                break;
            }
            chain.push(target.clone());
            match by_target.get(relative) {
                Some(&j) => at = j,
                None => break,
            }
        }
        chain.push(chain[0].clone());
        let chain: Vec<String> = chain.iter().map(|c| format!("{c:?}")).collect();
        return Err(refuse(format!(
            "circular reference: {}",
            chain.join(" -> ")
        )));
    }
    collisions(scene, &state, &moved)?;
    let svg = scene_svg(scene, &state, &parsed, "goal preview");
    Ok(Preview { state, moved, svg })
}

fn apply(
    scene: &Scene,
    g: &Geometry,
    state: &mut SimState,
    goal: &Goal,
    moved: &mut Vec<(String, [f64; 3], f64)>,
) -> Result<(), CoreError> {
    let idx = |state: &SimState, n: &str| {
        state
            .index(n)
            .ok_or_else(|| refuse(format!("{n:?} is not an object of scene {:?}", scene.name)))
    };
    match goal {
        Goal::AtPos {
            target,
            relative,
            offset,
            yaw,
        } => {
            let (a, b) = (idx(state, target)?, idx(state, relative)?);
            let bp = state.pos(b);
            let goal = [bp[0] + offset[0], bp[1] + offset[1], bp[2] + offset[2]];
            // Lifted onto the surface below it when that stays within the task's tolerance
            // (the tableware glass's goal is its centre at the plate's height); otherwise the
            // literal pose, which the collision check then judges.
            let rest = state.support_under(g, a, goal[0], goal[1], *yaw) + g.half_height(a);
            let z = if rest > goal[2] && rest - goal[2] <= scene.score.tolerances.pos {
                rest
            } else {
                goal[2]
            };
            place(state, a, [goal[0], goal[1], z], *yaw, moved);
        }
        Goal::In {
            target, container, ..
        } => {
            let (a, c) = (idx(state, target)?, idx(state, container)?);
            let cp = state.pos(c);
            let z = state.support_under(g, a, cp[0], cp[1], 0.0) + g.half_height(a);
            let yaw = state.world.objects[a].yaw;
            place(state, a, [cp[0], cp[1], z], yaw, moved);
        }
        Goal::Grasped {
            target,
            negated: false,
        } => {
            let a = idx(state, target)?;
            state.held = Some(a);
            state.world.held = Some(target.clone());
            state.carry();
            let o = &state.world.objects[a];
            moved.push((target.clone(), o.position, o.yaw));
        }
        _ => {}
    }
    Ok(())
}

fn place(
    state: &mut SimState,
    a: usize,
    pos: [f64; 3],
    yaw: f64,
    moved: &mut Vec<(String, [f64; 3], f64)>,
) {
    let o = &mut state.world.objects[a];
    o.position = pos;
    o.yaw = yaw;
    moved.push((o.name.clone(), pos, yaw));
}

/// A moved object whose box overlaps another object's by more than 5 mm collides.
fn collisions(
    scene: &Scene,
    state: &SimState,
    moved: &[(String, [f64; 3], f64)],
) -> Result<(), CoreError> {
    for (name, p, _) in moved {
        let Some(i) = state.index(name) else { continue };
        if state.held == Some(i) {
            continue;
        }
        let h = scene.objects[i].shape.half_extents();
        for (j, o) in state.world.objects.iter().enumerate() {
            let spec = &scene.objects[j];
            if j == i || spec.container || spec.shape.placed_by_base() || state.held == Some(j) {
                continue;
            }
            let hj = spec.shape.half_extents();
            if (0..3).all(|k| (p[k] - o.position[k]).abs() < h[k] + hj[k] - 0.005) {
                return Err(refuse(format!(
                    "{name:?} at ({:.2}, {:.2}, {:.2}) collides with {:?}",
                    p[0], p[1], p[2], o.name
                )));
            }
        }
    }
    Ok(())
}

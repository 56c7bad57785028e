//! The robot's skills as tick-by-tick motions (docs/tasks.md "Skill motions"), and their
//! feasibility checks, shared by the physics world and the planning world.

use crate::binding::params;
use crate::state::{Geometry, SimState, dist, to_base};
use bt_core::tree::Leaf;
use bt_score::yaw_error;

/// Failure messages; tests and prompts depend on the wording (docs/tasks.md).
pub mod messages {
    /// grasp! while holding something else.
    pub const ALREADY_GRASPED: &str = "Another object was already grasped";
    /// The pose above the object or release point is out of reach.
    pub const OUT_OF_REACH: &str = "Could not move to approach position";
    /// place! or place in! while the object is not in the gripper.
    pub const NOT_GRASPED: &str = "Object not grasped";
    /// Tick budget exceeded.
    pub const TIMEOUT: &str = "Could not complete action in time";
    /// grasp! of an object with another on top.
    pub fn blocked_on_top(name: &str) -> String {
        format!("Object is blocked by {name} on top")
    }
    /// place in! into a container with an object lying across its opening (the task
    /// lidded_bin: no condition of the library names an open container).
    pub fn covered(name: &str) -> String {
        format!("Container is covered by {name}")
    }
    /// move to! into a static obstacle.
    pub fn base_blocked(name: &str) -> String {
        format!("Base blocked by {name}")
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Phase {
    /// TCP to a world point (base frame fixed during arm motions).
    Arm([f64; 3]),
    /// TCP to the tucked pose.
    Tuck,
    /// Close the gripper on object `usize`.
    Close(usize),
    /// Open: release the held object at (position, yaw).
    Open([f64; 3], f64),
    /// Drive the base to (x, y, yaw), toward object `usize`.
    Drive([f64; 3], usize),
}

/// A running skill.
#[derive(Debug, Clone, PartialEq)]
pub(crate) struct Skill {
    phases: Vec<Phase>,
    at: usize,
    ticks: u32,
    budget: u32,
    blocked_by: Option<String>,
    idle: bool,
}

/// What a skill reports after a tick.
#[derive(Debug, Clone, PartialEq)]
pub(crate) enum Progress {
    Running,
    Done,
    Failed(String),
}

impl Skill {
    /// Plans action `leaf` from `state`, or says why it cannot start.
    pub(crate) fn plan(leaf: &Leaf, state: &SimState, g: &Geometry) -> Result<Skill, String> {
        let p = params(leaf);
        let index = |name: &str| {
            state
                .index(name)
                .ok_or_else(|| format!("unknown object {name:?}"))
        };
        let robot = &g.robot;
        let up = robot.approach_height;
        let phases = match leaf.behavior.as_str() {
            "idle" => {
                return Ok(Skill {
                    phases: vec![],
                    at: 0,
                    ticks: 0,
                    budget: u32::MAX,
                    blocked_by: None,
                    idle: true,
                });
            }
            "grasp" => {
                let a = index(&p.target)?;
                if state.held.is_some_and(|h| h != a) {
                    return Err(messages::ALREADY_GRASPED.into());
                }
                if let Some(top) = state.on_top_of(g, a) {
                    return Err(messages::blocked_on_top(&state.world.objects[top].name));
                }
                let at = state.pos(a);
                let above = [at[0], at[1], at[2] + up];
                if !state.reachable(g, above) || !state.reachable(g, at) {
                    return Err(messages::OUT_OF_REACH.into());
                }
                vec![
                    Phase::Arm(above),
                    Phase::Arm(at),
                    Phase::Close(a),
                    Phase::Arm(above),
                ]
            }
            "place" | "place in" => {
                let a = index(&p.target)?;
                if state.held != Some(a) {
                    return Err(messages::NOT_GRASPED.into());
                }
                let b = index(&p.relative)?;
                if leaf.behavior == "place in"
                    && let Some(cover) = state.covering(g, b)
                {
                    return Err(messages::covered(&state.world.objects[cover].name));
                }
                let bp = state.pos(b);
                let gap = robot.release_gap;
                let half = g.half_height(a);
                let (release, yaw) = if leaf.behavior == "place" {
                    let goal = [
                        bp[0] + p.offset3[0],
                        bp[1] + p.offset3[1],
                        bp[2] + p.offset3[2],
                    ];
                    // Our choice: never release an object into the surface below it.
                    let floor = state.support_under(g, a, goal[0], goal[1], p.angle) + half;
                    ([goal[0], goal[1], goal[2].max(floor) + gap], p.angle)
                } else {
                    let top = bp[2] + g.specs[b].top_offset();
                    ([bp[0], bp[1], top + gap + half], state.world.objects[a].yaw)
                };
                let above = [release[0], release[1], release[2] + up];
                if !state.reachable(g, above) || !state.reachable(g, release) {
                    return Err(messages::OUT_OF_REACH.into());
                }
                vec![
                    Phase::Arm(above),
                    Phase::Arm(release),
                    Phase::Open(release, yaw),
                    Phase::Arm(above),
                ]
            }
            "move to" => {
                let x = index(&p.target)?;
                let xp = state.pos(x);
                vec![
                    Phase::Tuck,
                    Phase::Drive([xp[0] + p.offset2[0], xp[1] + p.offset2[1], p.angle], x),
                ]
            }
            other => return Err(format!("no skill for {other:?}")),
        };
        let b = &robot.budgets;
        let budget = match leaf.behavior.as_str() {
            "grasp" => b.grasp,
            "place" => b.place,
            "place in" => b.place_in,
            _ => b.move_to,
        };
        Ok(Skill {
            phases,
            at: 0,
            ticks: 0,
            budget,
            blocked_by: None,
            idle: false,
        })
    }

    /// One tick of motion.
    pub(crate) fn tick(&mut self, state: &mut SimState, g: &Geometry, dt: f64) -> Progress {
        if self.idle {
            return Progress::Running;
        }
        self.ticks += 1;
        if self.ticks > self.budget {
            return Progress::Failed(match &self.blocked_by {
                Some(name) => messages::base_blocked(name),
                None => messages::TIMEOUT.into(),
            });
        }
        let mut reach_left = g.robot.tcp_speed * dt;
        let mut moved = false;
        while let Some(phase) = self.phases.get(self.at).cloned() {
            match phase {
                Phase::Arm(_) | Phase::Tuck => {
                    let target = match phase {
                        Phase::Arm(w) => to_base(state.world.base.to_array(), w),
                        _ => g.robot.tuck,
                    };
                    let d = dist(state.tcp, target);
                    let step = d.min(reach_left);
                    if d > 0.0 {
                        let f = step / d;
                        for (t, goal) in state.tcp.iter_mut().zip(target) {
                            *t += (goal - *t) * f;
                        }
                        state.tcp_travel += step;
                        moved = true;
                    }
                    reach_left -= step;
                    state.carry();
                    if d - step > 1e-9 {
                        break;
                    }
                    self.at += 1;
                }
                Phase::Close(_) | Phase::Open(_, _) if moved => break,
                Phase::Close(a) => {
                    state.held = Some(a);
                    state.world.held = Some(state.world.objects[a].name.clone());
                    state.held_yaw = state.world.objects[a].yaw - state.world.base.yaw;
                    state.carry();
                    self.at += 1;
                    break;
                }
                Phase::Open(pos, yaw) => {
                    if let Some(a) = state.held.take() {
                        state.world.held = None;
                        let o = &mut state.world.objects[a];
                        o.position = pos;
                        o.yaw = yaw;
                        state.released.push(a);
                    }
                    self.at += 1;
                    break;
                }
                Phase::Drive(target, _) => {
                    let base = state.world.base.to_array();
                    let (dx, dy) = (target[0] - base[0], target[1] - base[1]);
                    let d = dx.hypot(dy);
                    let step = d.min(g.robot.base_speed * dt);
                    let turn_err = yaw_error(base[2], target[2]);
                    let turn = turn_err.min(g.robot.turn_speed * dt);
                    let sign = if (target[2] - base[2]).rem_euclid(std::f64::consts::TAU)
                        < std::f64::consts::PI
                    {
                        1.0
                    } else {
                        -1.0
                    };
                    let next = if d > 0.0 {
                        [
                            base[0] + dx / d * step,
                            base[1] + dy / d * step,
                            base[2] + sign * turn,
                        ]
                    } else {
                        [base[0], base[1], base[2] + sign * turn]
                    };
                    match g.base_collision(next) {
                        Some(name) => self.blocked_by = Some(name.to_string()),
                        None => {
                            state.world.base = next.into();
                            state.base_travel += step;
                            state.carry();
                            if d - step <= 1e-9 && turn_err - turn <= 1e-9 {
                                state.world.base.yaw = target[2];
                                self.at += 1;
                            }
                        }
                    }
                    break;
                }
            }
        }
        if self.at >= self.phases.len() {
            Progress::Done
        } else {
            Progress::Running
        }
    }

    /// Completes the skill at once (the planning world): the same end state, no time, and
    /// the base path checked for collisions every 5 cm.
    pub(crate) fn complete(&mut self, state: &mut SimState, g: &Geometry) -> Progress {
        if self.idle {
            return Progress::Running;
        }
        for phase in self.phases.clone() {
            match phase {
                Phase::Arm(w) => {
                    state.tcp = to_base(state.world.base.to_array(), w);
                    state.carry();
                }
                Phase::Tuck => {
                    state.tcp = g.robot.tuck;
                    state.carry();
                }
                Phase::Close(a) => {
                    state.held = Some(a);
                    state.world.held = Some(state.world.objects[a].name.clone());
                    state.held_yaw = state.world.objects[a].yaw - state.world.base.yaw;
                }
                Phase::Open(pos, yaw) => {
                    if let Some(a) = state.held.take() {
                        state.world.held = None;
                        // Settled: resting on whatever is below the release point.
                        let rest =
                            state.support_under(g, a, pos[0], pos[1], yaw) + g.half_height(a);
                        let o = &mut state.world.objects[a];
                        o.position = [
                            pos[0],
                            pos[1],
                            (pos[2] - g.robot.release_gap).max(rest).min(pos[2]),
                        ];
                        o.yaw = yaw;
                    }
                }
                Phase::Drive(target, x) => {
                    // The same path and end pose as in physics: steps of one tick, ending as
                    // soon as `robot near X` (move to's postcondition) holds at a tick start.
                    let (dt, near) = (g.tick, g.near);
                    let goal = state.pos(x);
                    for _ in 0..10_000 {
                        let base = state.world.base.to_array();
                        if (base[0] - goal[0]).hypot(base[1] - goal[1]) <= near {
                            break;
                        }
                        let (dx, dy) = (target[0] - base[0], target[1] - base[1]);
                        let d = dx.hypot(dy);
                        let turn_err = yaw_error(base[2], target[2]);
                        if d <= 1e-9 && turn_err <= 1e-9 {
                            break;
                        }
                        let step = d.min(g.robot.base_speed * dt);
                        let turn = turn_err.min(g.robot.turn_speed * dt);
                        let ccw = (target[2] - base[2]).rem_euclid(std::f64::consts::TAU)
                            < std::f64::consts::PI;
                        let mut next = [base[0], base[1], base[2] + if ccw { turn } else { -turn }];
                        if d > 0.0 {
                            next[0] += dx / d * step;
                            next[1] += dy / d * step;
                        }
                        // Collisions along the way, every 5 cm.
                        let sub = (step / 0.05).ceil().max(1.0) as usize;
                        for k in 1..=sub {
                            let f = k as f64 / sub as f64;
                            let p = [
                                base[0] + (next[0] - base[0]) * f,
                                base[1] + (next[1] - base[1]) * f,
                                next[2],
                            ];
                            if let Some(name) = g.base_collision(p) {
                                return Progress::Failed(messages::base_blocked(name));
                            }
                        }
                        state.world.base = next.into();
                    }
                    state.carry();
                }
            }
        }
        Progress::Done
    }
}

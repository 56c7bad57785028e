//! Goals the score is measured against, and the geometry that decides whether they hold.

use bt_core::NodeLibrary;
use bt_core::observation::WorldState;
use bt_core::tree::Leaf;
use bt_core::value::ParamValue;
use serde::{Deserialize, Serialize};

/// A container's footprint, around its position (the centre of its base).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Footprint {
    /// A rectangle with half widths in x and y, up to `height` above the base.
    Rect {
        /// Half widths (x, y), metres.
        half: [f64; 2],
        /// Height of the walls, metres.
        height: f64,
    },
    /// A disc of `radius`, up to `height` above the base.
    Round {
        /// Radius, metres.
        radius: f64,
        /// Height of the walls, metres.
        height: f64,
    },
    /// A flat area: anything above its rectangle is in it, at any height.
    Area {
        /// Half widths (x, y), metres.
        half: [f64; 2],
    },
}

impl Footprint {
    /// Whether point `p` is inside a container whose base centre is `c`.
    pub fn contains(&self, c: [f64; 3], p: [f64; 3]) -> bool {
        let (dx, dy, dz) = (p[0] - c[0], p[1] - c[1], p[2] - c[2]);
        match *self {
            Footprint::Rect { half, height } => {
                dx.abs() <= half[0] && dy.abs() <= half[1] && (0.0..=height).contains(&dz)
            }
            Footprint::Round { radius, height } => {
                dx.hypot(dy) <= radius && (0.0..=height).contains(&dz)
            }
            Footprint::Area { half } => dx.abs() <= half[0] && dy.abs() <= half[1] && dz >= -0.05,
        }
    }
}

/// One goal condition, with what is needed to measure it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Goal {
    /// `target` at `relative` + `offset` with `yaw`.
    AtPos {
        /// Moved object.
        target: String,
        /// Reference object.
        relative: String,
        /// Offset from the reference's centre, metres.
        offset: [f64; 3],
        /// Yaw, radians.
        yaw: f64,
    },
    /// `target` inside `container`.
    In {
        /// Moved object.
        target: String,
        /// The container.
        container: String,
        /// Its footprint.
        footprint: Footprint,
    },
    /// The base at `target` + `offset` with `yaw`.
    RobotAt {
        /// Reference object.
        target: String,
        /// Planar offset, metres.
        offset: [f64; 2],
        /// Base yaw, radians.
        yaw: f64,
    },
    /// The base near `target`.
    RobotNear {
        /// Reference object.
        target: String,
    },
    /// `target` is (or, negated, is not) in the gripper.
    Grasped {
        /// The object.
        target: String,
        /// True for "not grasped".
        negated: bool,
    },
}

/// Tolerances of conditions and of the score (docs/tasks.md, docs/score.md).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Tolerances {
    /// `at pos`: position, metres (0.02).
    pub pos: f64,
    /// `at pos`: yaw, radians (0.2).
    pub angle: f64,
    /// `robot at`: position, metres (0.1).
    pub robot_pos: f64,
    /// `robot at` as a condition: yaw, radians (0.1; the score uses 0.2).
    pub robot_angle: f64,
    /// `robot near`: planar distance, metres (0.9).
    pub near: f64,
}

impl Default for Tolerances {
    fn default() -> Self {
        Tolerances {
            pos: 0.02,
            angle: 0.2,
            robot_pos: 0.1,
            robot_angle: 0.1,
            near: 0.9,
        }
    }
}

/// Circular difference of two angles, in [0, pi].
pub fn yaw_error(a: f64, b: f64) -> f64 {
    let d = (a - b).rem_euclid(std::f64::consts::TAU);
    d.min(std::f64::consts::TAU - d)
}

/// What `Goal::measure` finds.
#[derive(Clone, Copy)]
enum Measure {
    Pose { d: f64, yaw: f64, held: bool },
    Inside { inside: bool, d: f64 },
    Base { d: f64, yaw: f64 },
    Near { d: f64, held: bool },
    Grasp { ok: bool },
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn pose(w: &WorldState, name: &str) -> Option<([f64; 3], f64)> {
    w.object(name).map(|o| (o.position, o.yaw))
}

impl Goal {
    /// The objects the goal names.
    pub fn objects(&self) -> Vec<&str> {
        match self {
            Goal::AtPos {
                target, relative, ..
            } => vec![target, relative],
            Goal::In {
                target, container, ..
            } => vec![target, container],
            Goal::RobotAt { target, .. }
            | Goal::RobotNear { target }
            | Goal::Grasped { target, .. } => vec![target],
        }
    }

    /// Distances and errors of the goal in `w`, measured once for both `holds` and `penalty`;
    /// `None` when an object it names is missing.
    fn measure(&self, w: &WorldState) -> Option<Measure> {
        let held = |n: &str| w.held.as_deref() == Some(n);
        Some(match self {
            Goal::AtPos {
                target,
                relative,
                offset,
                yaw,
            } => {
                let ((pa, ya), (pb, _)) = (pose(w, target)?, pose(w, relative)?);
                let d = dist(
                    pa,
                    [pb[0] + offset[0], pb[1] + offset[1], pb[2] + offset[2]],
                );
                Measure::Pose {
                    d,
                    yaw: yaw_error(ya, *yaw),
                    held: held(target),
                }
            }
            Goal::In {
                target,
                container,
                footprint,
            } => {
                let ((pa, _), (pc, _)) = (pose(w, target)?, pose(w, container)?);
                Measure::Inside {
                    inside: footprint.contains(pc, pa) && !held(target),
                    d: dist(pa, pc),
                }
            }
            Goal::RobotAt {
                target,
                offset,
                yaw,
            } => {
                let (px, _) = pose(w, target)?;
                let d = (w.base.x - px[0] - offset[0]).hypot(w.base.y - px[1] - offset[1]);
                Measure::Base {
                    d,
                    yaw: yaw_error(w.base.yaw, *yaw),
                }
            }
            Goal::RobotNear { target } => {
                let (px, _) = pose(w, target)?;
                Measure::Near {
                    d: (w.base.x - px[0]).hypot(w.base.y - px[1]),
                    held: held(target),
                }
            }
            Goal::Grasped { target, negated } => Measure::Grasp {
                ok: held(target) != *negated,
            },
        })
    }

    /// Whether the goal holds in `w` (the condition's semantics, docs/tasks.md). Unknown objects
    /// never hold.
    pub fn holds(&self, w: &WorldState, tol: &Tolerances) -> bool {
        Self::holds_of(self.measure(w), tol)
    }

    fn holds_of(m: Option<Measure>, tol: &Tolerances) -> bool {
        match m {
            None => false,
            Some(Measure::Pose { d, yaw, held }) => d <= tol.pos && yaw <= tol.angle && !held,
            Some(Measure::Inside { inside, .. }) => inside,
            Some(Measure::Base { d, yaw }) => d <= tol.robot_pos && yaw <= tol.robot_angle,
            Some(Measure::Near { d, held }) => held || d <= tol.near,
            Some(Measure::Grasp { ok }) => ok,
        }
    }

    /// This tick's goal term (docs/score.md): zero or negative.
    pub fn penalty(&self, w: &WorldState, tol: &Tolerances, weights: &crate::Weights) -> f64 {
        Self::penalty_of(self.measure(w), tol, weights)
    }

    /// [`Goal::penalty`] within `tol` and [`Goal::holds`] within `reach`, from one
    /// measurement (the scorer's per-tick work).
    pub(crate) fn assess(
        &self,
        w: &WorldState,
        tol: &Tolerances,
        weights: &crate::Weights,
        reach: &Tolerances,
    ) -> (f64, bool) {
        let m = self.measure(w);
        (Self::penalty_of(m, tol, weights), Self::holds_of(m, reach))
    }

    fn penalty_of(m: Option<Measure>, tol: &Tolerances, weights: &crate::Weights) -> f64 {
        let over = |x: f64, limit: f64, term: f64| if x > limit { term } else { 0.0 };
        match m {
            None => 0.0,
            Some(Measure::Pose { d, yaw, .. }) => {
                over(d, tol.pos, weights.position * d.sqrt())
                    + over(yaw, tol.angle, weights.angle * yaw)
            }
            Some(Measure::Inside { inside: true, .. }) => 0.0,
            Some(Measure::Inside { d, .. }) => over(d, 0.02, weights.position * d.cbrt()),
            // docs/score.md: the score measures the base yaw with 0.2 rad, the condition with 0.1.
            Some(Measure::Base { d, yaw }) => {
                over(d, tol.robot_pos, weights.position * d.sqrt())
                    + over(yaw, 0.2, weights.angle * yaw)
            }
            Some(Measure::Near { held: true, .. }) => 0.0,
            Some(Measure::Near { d, .. }) => over(d, tol.near, weights.position * d.sqrt()),
            Some(Measure::Grasp { ok }) => {
                if ok {
                    0.0
                } else {
                    -1.0
                }
            }
        }
    }

    /// The goal as a condition leaf of the study's library and whether it is negated.
    pub fn condition(&self) -> (Leaf, bool) {
        let obj = |s: &str| ParamValue::Object(s.to_string());
        match self {
            Goal::AtPos {
                target,
                relative,
                offset,
                yaw,
            } => (
                Leaf::condition(
                    "at pos",
                    [
                        ("target_object", obj(target)),
                        ("relative_object", obj(relative)),
                        ("offset", ParamValue::Vec3(*offset)),
                        ("angle", ParamValue::Angle(*yaw)),
                    ],
                ),
                false,
            ),
            Goal::In {
                target, container, ..
            } => (
                Leaf::condition(
                    "in",
                    [
                        ("target_object", obj(target)),
                        ("relative_object", obj(container)),
                    ],
                ),
                false,
            ),
            Goal::RobotAt {
                target,
                offset,
                yaw,
            } => (
                Leaf::condition(
                    "robot at",
                    [
                        ("target_object", obj(target)),
                        ("offset", ParamValue::Vec2(*offset)),
                        ("angle", ParamValue::Angle(*yaw)),
                    ],
                ),
                false,
            ),
            Goal::RobotNear { target } => (
                Leaf::condition("robot near", [("target_object", obj(target))]),
                false,
            ),
            Goal::Grasped { target, negated } => (
                Leaf::condition("grasped", [("target_object", obj(target))]),
                *negated,
            ),
        }
    }

    /// The goal in the string form (importable), e.g. `"red cube" in "bowl"?`; a negated
    /// goal is wrapped in `inverter( ... )`.
    pub fn describe(&self) -> String {
        static LIBRARY: std::sync::LazyLock<NodeLibrary> =
            std::sync::LazyLock::new(NodeLibrary::study);
        let (leaf, negated) = self.condition();
        let text = bt_core::format::string::leaf_to_string(&leaf, &LIBRARY);
        if negated {
            format!("inverter( {text} )")
        } else {
            text
        }
    }
}

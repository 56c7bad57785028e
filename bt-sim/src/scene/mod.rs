//! Scenes as data: objects with shapes and poses, the robot, the tick limit, the
//! ground-truth goals and the score settings. The four study tasks ship as files. What a
//! scene must satisfy to be simulated (sizes, ranges, names, overlaps, goals) is
//! `check.rs`.

mod check;

use crate::error::SimError;
use bt_score::{Footprint, Tolerances, Weights};
use serde::{Deserialize, Serialize};

/// Version of the scene file format.
pub(crate) const SCENE_VERSION: u32 = 1;

/// The shape of an object. Open containers and areas are placed by the centre of their
/// base; every other shape by its centre.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum Shape {
    /// A box with edge lengths (x, y, z) in the object's frame.
    Box {
        /// Edge lengths, metres.
        size: [f64; 3],
    },
    /// An upright cylinder.
    Cylinder {
        /// Diameter, metres.
        diameter: f64,
        /// Height, metres.
        height: f64,
    },
    /// A sphere.
    Sphere {
        /// Diameter, metres.
        diameter: f64,
    },
    /// A capsule lying along the object's x axis.
    Capsule {
        /// Overall length, metres.
        length: f64,
        /// Diameter, metres.
        diameter: f64,
    },
    /// A flat disc.
    Disc {
        /// Diameter, metres.
        diameter: f64,
        /// Thickness, metres.
        thickness: f64,
    },
    /// An open cylinder (a bowl): a floor and a wall.
    OpenCylinder {
        /// Outer diameter, metres.
        diameter: f64,
        /// Wall height, metres.
        height: f64,
    },
    /// An open box (a bin): a floor and four walls.
    OpenBox {
        /// Outer size (x, y), metres.
        size: [f64; 2],
        /// Wall height, metres.
        height: f64,
    },
    /// A flat area marked on the floor (no collider).
    Area {
        /// Size (x, y), metres.
        size: [f64; 2],
    },
}

impl Shape {
    /// Half extents of the axis-aligned box around the shape, in its own frame.
    pub fn half_extents(&self) -> [f64; 3] {
        match *self {
            Shape::Box { size } => [size[0] / 2.0, size[1] / 2.0, size[2] / 2.0],
            Shape::Cylinder { diameter, height } => [diameter / 2.0, diameter / 2.0, height / 2.0],
            Shape::Sphere { diameter } => [diameter / 2.0; 3],
            Shape::Capsule { length, diameter } => [length / 2.0, diameter / 2.0, diameter / 2.0],
            Shape::Disc {
                diameter,
                thickness,
            } => [diameter / 2.0, diameter / 2.0, thickness / 2.0],
            Shape::OpenCylinder { diameter, height } => {
                [diameter / 2.0, diameter / 2.0, height / 2.0]
            }
            Shape::OpenBox { size, height } => [size[0] / 2.0, size[1] / 2.0, height / 2.0],
            Shape::Area { size } => [size[0] / 2.0, size[1] / 2.0, 0.0],
        }
    }

    /// Whether the position names the base (open containers, areas) rather than the centre.
    pub fn placed_by_base(&self) -> bool {
        matches!(
            self,
            Shape::OpenCylinder { .. } | Shape::OpenBox { .. } | Shape::Area { .. }
        )
    }

    /// Every size must be a positive finite number.
    fn sizes(&self) -> Vec<f64> {
        match *self {
            Shape::Box { size } => size.to_vec(),
            Shape::Cylinder { diameter, height } | Shape::OpenCylinder { diameter, height } => {
                vec![diameter, height]
            }
            Shape::Sphere { diameter } => vec![diameter],
            Shape::Capsule { length, diameter } => vec![length, diameter],
            Shape::Disc {
                diameter,
                thickness,
            } => vec![diameter, thickness],
            Shape::OpenBox { size, height } => vec![size[0], size[1], height],
            Shape::Area { size } => size.to_vec(),
        }
    }
}

/// One object of a scene.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ObjectSpec {
    /// Name used in leaves, e.g. `red cube`.
    pub name: String,
    /// Shape and size.
    pub shape: Shape,
    /// Position (centre, or base centre for open containers and areas), metres.
    pub position: [f64; 3],
    /// Yaw, radians.
    #[serde(default)]
    pub yaw: f64,
    /// Can be grasped and moved (a dynamic body).
    #[serde(default)]
    pub movable: bool,
    /// Objects can be put in it.
    #[serde(default)]
    pub container: bool,
    /// The base cannot drive through it.
    #[serde(default)]
    pub obstacle: bool,
    /// Colour for pictures (any SVG colour).
    #[serde(default = "default_colour")]
    pub colour: String,
}

fn default_right() -> [f64; 2] {
    [0.0, 1.0]
}

fn default_front() -> [f64; 2] {
    [1.0, 0.0]
}

/// An SVG colour of the two kinds scene files use: `#` with 3, 4, 6 or 8 hex digits, or a
/// named colour (ASCII letters, at most 30). Anything else could break out of an attribute.
pub(crate) fn is_colour(c: &str) -> bool {
    match c.strip_prefix('#') {
        Some(hex) => {
            matches!(hex.len(), 3 | 4 | 6 | 8) && hex.chars().all(|x| x.is_ascii_hexdigit())
        }
        None => (1..=30).contains(&c.len()) && c.chars().all(|x| x.is_ascii_alphabetic()),
    }
}

fn default_colour() -> String {
    "#999999".into()
}

impl ObjectSpec {
    /// The footprint used by `in` conditions, if this is a container.
    pub fn footprint(&self) -> Option<Footprint> {
        if !self.container {
            return None;
        }
        let h = self.shape.half_extents();
        Some(match self.shape {
            Shape::OpenCylinder { diameter, height } | Shape::Cylinder { diameter, height } => {
                Footprint::Round {
                    radius: diameter / 2.0,
                    height,
                }
            }
            Shape::Area { .. } => Footprint::Area { half: [h[0], h[1]] },
            _ => Footprint::Rect {
                half: [h[0], h[1]],
                height: 2.0 * h[2],
            },
        })
    }

    /// Height of the object's lowest point above its position (negative: below the centre).
    pub fn bottom_offset(&self) -> f64 {
        if self.shape.placed_by_base() {
            0.0
        } else {
            -self.shape.half_extents()[2]
        }
    }

    /// Height of the object's top above its position.
    pub fn top_offset(&self) -> f64 {
        let h = self.shape.half_extents()[2];
        if self.shape.placed_by_base() {
            2.0 * h
        } else {
            h
        }
    }
}

/// The robot: footprint, speeds, reach and skill budgets (docs/tasks.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct RobotParams {
    /// Base footprint (x, y, z), metres.
    pub footprint: [f64; 3],
    /// Base speed, m/s.
    pub base_speed: f64,
    /// Base turn rate, rad/s.
    pub turn_speed: f64,
    /// TCP speed, m/s.
    pub tcp_speed: f64,
    /// Arm reach from the shoulder, metres.
    pub reach: f64,
    /// Minimum horizontal distance from the shoulder, metres.
    pub min_reach: f64,
    /// Shoulder height above the floor, metres (0.30: on top of the 0.3 m base).
    /// docs/tasks.md chose 0.35; with it an object on the floor at the edge of `robot near`
    /// (0.9 m) is 0.955 m from the shoulder, out of the arm's 0.95 m reach, so a grasp right
    /// after a `move to` that stopped on its postcondition could fail.
    pub shoulder_height: f64,
    /// Tucked TCP position in the base frame, metres.
    pub tuck: [f64; 3],
    /// Approach height above grasp and release points, metres.
    pub approach_height: f64,
    /// Gap between a released object and its goal pose, metres.
    pub release_gap: f64,
    /// Tick budgets of grasp, place, place in and move to.
    pub budgets: Budgets,
}

/// Tick budgets of the actions.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Budgets {
    /// grasp! (20).
    pub grasp: u32,
    /// place! (20).
    pub place: u32,
    /// place in! (20).
    pub place_in: u32,
    /// move to! (30).
    pub move_to: u32,
}

impl Default for Budgets {
    fn default() -> Self {
        Budgets {
            grasp: 20,
            place: 20,
            place_in: 20,
            move_to: 30,
        }
    }
}

impl Default for RobotParams {
    fn default() -> Self {
        RobotParams {
            footprint: [0.6, 0.5, 0.3],
            base_speed: 1.0,
            turn_speed: 3.0,
            tcp_speed: 0.6,
            reach: 0.95,
            min_reach: 0.15,
            shoulder_height: 0.30,
            tuck: [0.5, 0.0, 0.3],
            approach_height: 0.15,
            release_gap: 0.01,
            budgets: Budgets::default(),
        }
    }
}

/// Time and physics stepping.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Timing {
    /// Seconds per tick (0.2).
    pub tick: f64,
    /// Physics steps per tick (10, i.e. 50 Hz).
    pub substeps: u32,
    /// Seconds a body must rest before it sleeps and physics stops stepping (0.4).
    pub time_until_sleep: f64,
    /// Rapier's continuous collision detection for fast bodies (off). Off, the shipped
    /// tasks' episodes run 3.4 times faster on tableware and move no reference or planned
    /// score by more than 0.07 % (docs/tasks.md "Physics"); turn it on for scenes whose
    /// objects fall farther or are thinner than the skills' bounds allow.
    pub ccd: bool,
    /// Rapier's solver iterations per physics step (4, rapier's own; fewer is faster and
    /// less exact: docs/tasks.md "Physics").
    pub solver_iterations: u32,
    /// Ticks in a row a free body must end nearly still (under 2 mm and about 11 degrees
    /// in a tick) before it no longer keeps physics stepping (1; 2 moves no shipped score
    /// by more than 0.003 % and steps a fifth more: docs/tasks.md "Physics").
    pub calm_ticks: u32,
    /// Metres per second under which a tick's physics ends early: after two steps in a row
    /// in which every free body moved slower than this at every point within 10 cm of its
    /// centre (`|v| + 0.1 m * |w|`), the tick's other steps are skipped and the bodies count
    /// as still (0.02; 0 steps whole ticks, which moves no shipped score by more than
    /// 0.004 % and steps up to 2.4 times as much: docs/tasks.md "Physics").
    pub settle_speed: f64,
}

impl Default for Timing {
    fn default() -> Self {
        Timing {
            tick: 0.2,
            substeps: 10,
            time_until_sleep: 0.4,
            ccd: false,
            solver_iterations: 4,
            calm_ticks: 1,
            settle_speed: 0.02,
        }
    }
}

/// Score settings of a task.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct ScoreSettings {
    /// Weights (docs/score.md defaults).
    pub weights: Weights,
    /// Tolerances the score measures goals with.
    pub tolerances: Tolerances,
}

/// A scene: the world a task runs in.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Scene {
    /// File format version.
    pub version: u32,
    /// Task name.
    pub name: String,
    /// The task in plain words (for goal translators).
    #[serde(default)]
    pub description: String,
    /// Notes for people (why the task exists, how its anchors were made); never shown to a
    /// language model, unlike the description.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
    /// In which frame a person's relative words are meant.
    #[serde(default)]
    pub relative_words: String,
    /// A person's "right", as a direction (x, y) in the world frame.
    #[serde(default = "default_right")]
    pub right: [f64; 2],
    /// A person's "in front of", as a direction (x, y) in the world frame.
    #[serde(default = "default_front")]
    pub front: [f64; 2],
    /// Goal as a person would type it.
    #[serde(default)]
    pub goal_text: String,
    /// The behaviours of the study's library this task offers, by name (empty: all of
    /// them). Tableware's has no container nodes, as in the study.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub skills: Vec<String>,
    /// Tick limit of an episode.
    pub tick_limit: u64,
    /// Base start pose (x, y, yaw).
    pub base_start: [f64; 3],
    /// The robot.
    #[serde(default)]
    pub robot: RobotParams,
    /// Time and physics stepping.
    #[serde(default)]
    pub timing: Timing,
    /// Condition tolerances (docs/tasks.md leaf table).
    #[serde(default)]
    pub conditions: Tolerances,
    /// Score settings.
    #[serde(default)]
    pub score: ScoreSettings,
    /// The objects.
    pub objects: Vec<ObjectSpec>,
    /// Ground-truth goals, in the study's string form, in no required order.
    pub goals: Vec<String>,
    /// Score every tree over seeded variations of this scene (robustness task);
    /// none: this scene alone.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub sampling: Option<crate::variation::Sampling>,
    /// The true score normalisation calls 100 for a task not of the study (the best tree
    /// of a long FULL run; the command in the task's notes); the study's tasks use
    /// the study's anchors.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub best_score: Option<f64>,
}

const TASKS: [(&str, &str); 8] = [
    ("demo", include_str!("../../tasks/demo.json")),
    (
        "cubes_and_bowl",
        include_str!("../../tasks/cubes_and_bowl.json"),
    ),
    ("tableware", include_str!("../../tasks/tableware.json")),
    (
        "trashpicking",
        include_str!("../../tasks/trashpicking.json"),
    ),
    (
        "robust_cubes",
        include_str!("../../tasks/robust_cubes.json"),
    ),
    ("tower", include_str!("../../tasks/tower.json")),
    ("lidded_bin", include_str!("../../tasks/lidded_bin.json")),
    (
        "two_settings",
        include_str!("../../tasks/two_settings.json"),
    ),
];

/// Names of the shipped tasks.
pub fn task_names() -> Vec<&'static str> {
    TASKS.iter().map(|(n, _)| *n).collect()
}

impl Scene {
    /// A shipped task by name.
    pub fn task(name: &str) -> Result<Scene, SimError> {
        let (_, text) = TASKS
            .iter()
            .find(|(n, _)| *n == name)
            .ok_or_else(|| SimError::UnknownTask(name.into()))?;
        Scene::from_json_str(text, &format!("task {name}"))
    }

    /// A task by name, or a scene file (`.json` or `.toml`).
    pub fn load(name_or_path: &str) -> Result<Scene, SimError> {
        if TASKS.iter().any(|(n, _)| *n == name_or_path) {
            return Scene::task(name_or_path);
        }
        let text = std::fs::read_to_string(name_or_path).map_err(|e| match e.kind() {
            std::io::ErrorKind::NotFound => SimError::UnknownTask(name_or_path.into()),
            _ => SimError::Load {
                origin: name_or_path.into(),
                message: e.to_string(),
            },
        })?;
        if name_or_path.ends_with(".toml") {
            Scene::from_toml_str(&text, name_or_path)
        } else {
            Scene::from_json_str(&text, name_or_path)
        }
    }

    /// Parses and checks a scene from TOML.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Scene, SimError> {
        let scene: Scene =
            bt_core::text::toml_from_str(text, &bt_core::Origin::Text(origin.into()))?;
        scene.check()?;
        Ok(scene)
    }

    /// Parses and checks a scene from JSON.
    pub fn from_json_str(text: &str, origin: &str) -> Result<Scene, SimError> {
        let scene: Scene =
            bt_core::text::json_from_str(text, &bt_core::Origin::Text(origin.into()))?;
        scene.check()?;
        Ok(scene)
    }

    /// The scene as pretty JSON.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The ground-truth goals as a goal Sequence, in the file's order.
    pub fn goal_tree(&self) -> Result<bt_core::tree::BehaviorTree, SimError> {
        let lib = bt_core::NodeLibrary::study();
        let goals = self
            .goals
            .iter()
            .map(|g| {
                let origin = bt_core::Origin::Text(format!("goal of {}", self.name));
                bt_core::format::import(g, &lib, bt_core::format::Format::StringForm, &origin)
                    .map(|t| t.tree.root().clone())
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(bt_core::tree::BehaviorTree::new(
            bt_core::tree::Node::sequence(goals),
        )?)
    }

    /// The object called `name`.
    pub fn object(&self, name: &str) -> Option<&ObjectSpec> {
        self.objects.iter().find(|o| o.name == name)
    }

    /// The task's node library: the study's, restricted to [`Scene::skills`].
    pub fn library(&self) -> Result<bt_core::NodeLibrary, bt_core::CoreError> {
        let study = bt_core::NodeLibrary::study();
        if self.skills.is_empty() {
            Ok(study)
        } else {
            study.subset(&self.skills)
        }
    }
}

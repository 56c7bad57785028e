//! A robot of one's own, for the `custom_robot` example: a delivery cart on a rail that
//! carries parcels to shelves. It is everything an integrator writes to get trees from the
//! assistant: a node library (as data), a [`World`] that executes leaves, a [`Simulator`]
//! with the study's end rules, a [`Scorer`], and the [`Domain`] tying them together.
//!
//! The physics is a rule of thumb: the cart travels at `speed` metres per tick and
//! overshoots its target by `0.2 * speed²` when it brakes. Fast trips are short but land
//! far from the target: a parcel counts as on a shelf within 0.1 m, a pick reaches 0.15 m,
//! so there is a best speed for the optimisers to find (about 0.7 m/tick).

use bt_assistant::Domain;
use bt_core::goals::{SceneInfo, SceneObject};
use bt_core::prelude::*;

/// The cart's behaviours, with pre- and postconditions so the planner can chain them.
pub const LIBRARY_TOML: &str = r#"
version = 1

[[behaviors]]
name = "near"
model_id = "Near"
kind = "condition"
description = "the cart is within 0.15 m of the place"
template = "near {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]

[[behaviors]]
name = "holding"
model_id = "Holding"
kind = "condition"
description = "the parcel is on the cart"
template = "holding {parcel}"
params = [{ name = "parcel", type = { type = "object", domain = "movable" } }]

[[behaviors]]
name = "on"
model_id = "OnShelf"
kind = "condition"
description = "the parcel is on the shelf (within 0.1 m) and not on the cart"
template = "{parcel} on {shelf}"
params = [
  { name = "parcel", type = { type = "object", domain = "movable" } },
  { name = "shelf", type = { type = "object", domain = "container" } },
]

[[behaviors]]
name = "unwrapped"
model_id = "Unwrapped"
kind = "condition"
description = "the parcel's wrapping is off (pick fails on a wrapped parcel)"
template = "unwrapped {parcel}"
params = [{ name = "parcel", type = { type = "object", domain = "movable" } }]

[[behaviors]]
name = "go to"
model_id = "GoTo"
kind = "action"
description = "drive to the place at a speed (m/tick); faster overshoots more"
template = "go to {place} {speed}"
params = [
  { name = "place", type = { type = "object", domain = "any" } },
  { name = "speed", description = "metres per tick", type = { type = "float", lower = 0.1, upper = 1.0, step = 0.0, sigma = 0.1, default = 0.3 } },
]
postconditions = [{ behavior = "near", args = { place = { param = "place" } } }]

[[behaviors]]
name = "pick"
model_id = "Pick"
kind = "action"
description = "lift the parcel onto the cart"
template = "pick {parcel}"
params = [{ name = "parcel", type = { type = "object", domain = "movable" } }]
preconditions = [{ behavior = "near", args = { place = { param = "parcel" } } }]
postconditions = [{ behavior = "holding", args = { parcel = { param = "parcel" } } }]

[[behaviors]]
name = "unwrap"
model_id = "Unwrap"
kind = "action"
description = "take the wrapping off the parcel"
template = "unwrap {parcel}"
params = [{ name = "parcel", type = { type = "object", domain = "movable" } }]
preconditions = [{ behavior = "near", args = { place = { param = "parcel" } } }]
postconditions = [{ behavior = "unwrapped", args = { parcel = { param = "parcel" } } }]

[[behaviors]]
name = "put"
model_id = "Put"
kind = "action"
description = "put the parcel down where the cart stands"
template = "put {parcel} on {shelf}"
params = [
  { name = "parcel", type = { type = "object", domain = "movable" } },
  { name = "shelf", type = { type = "object", domain = "container" } },
]
preconditions = [
  { behavior = "holding", args = { parcel = { param = "parcel" } } },
  { behavior = "near", args = { place = { param = "shelf" } } },
]
postconditions = [{ behavior = "on", args = { parcel = { param = "parcel" }, shelf = { param = "shelf" } } }]
"#;

const TICK_LIMIT: u64 = 100;

/// Positions along the rail (metres) of the places; parcels first.
#[derive(Debug, Clone, PartialEq)]
pub struct Rail {
    /// Parcels and their start positions.
    pub parcels: Vec<(String, f64)>,
    /// Shelves and their positions.
    pub shelves: Vec<(String, f64)>,
    /// The goals as (parcel, shelf).
    pub goals: Vec<(String, String)>,
    /// Parcels still wrapped: `pick` fails on them ("Parcel is wrapped"), a precondition the
    /// library does not name, for a resolver to find.
    pub wrapped: Vec<String>,
}

impl Default for Rail {
    fn default() -> Self {
        let s = |a: &str, x| (a.to_string(), x);
        Rail {
            parcels: vec![s("red box", 1.0), s("blue box", 1.5)],
            shelves: vec![s("shelf a", 4.0), s("shelf b", 6.0)],
            goals: vec![
                ("red box".into(), "shelf a".into()),
                ("blue box".into(), "shelf b".into()),
            ],
            wrapped: Vec::new(),
        }
    }
}

/// The cart and the parcels during an episode: executes leaves.
#[derive(Debug, Clone)]
pub struct CartWorld {
    /// Cart position, parcels and shelves as objects, the parcel on the cart.
    pub state: WorldState,
    /// Base travel since the last tick ended.
    travelled: f64,
    /// Target and speed of the `go to` under way.
    driving: Option<(f64, f64)>,
    /// Parcels still wrapped.
    wrapped: Vec<String>,
    /// Actions finish within the tick they start in (for the planner, which ticks once).
    instant: bool,
    /// The rail it started on, for resets.
    rail: Rail,
}

impl CartWorld {
    /// The world at the start: the cart at 0, the parcels where the rail says.
    pub fn new(rail: &Rail) -> Self {
        let obj = |(name, x): &(String, f64)| ObjectState {
            name: name.clone(),
            position: [*x, 0.0, 0.0],
            yaw: 0.0,
        };
        let objects = rail.parcels.iter().chain(&rail.shelves).map(obj).collect();
        CartWorld {
            state: WorldState {
                objects,
                ..WorldState::default()
            },
            travelled: 0.0,
            driving: None,
            wrapped: rail.wrapped.clone(),
            instant: false,
            rail: rail.clone(),
        }
    }

    /// The same world for the planner: every action finishes at once.
    pub fn planning(rail: &Rail) -> Self {
        CartWorld {
            instant: true,
            ..CartWorld::new(rail)
        }
    }

    fn x_of(&self, leaf: &Leaf, param: &str) -> Result<f64, WorldError> {
        let name = leaf.object(param).ok_or_else(|| WorldError {
            message: format!("{}: parameter {param} is not an object", leaf.behavior),
        })?;
        let o = self.state.object(name).ok_or_else(|| WorldError {
            message: format!("{}: no object {name:?} on this rail", leaf.behavior),
        })?;
        Ok(o.position[0])
    }

    fn parcel(&mut self, leaf: &Leaf) -> Result<&mut ObjectState, WorldError> {
        let name = leaf.object("parcel").unwrap_or_default().to_string();
        self.state
            .objects
            .iter_mut()
            .find(|o| o.name == name)
            .ok_or_else(|| WorldError {
                message: format!("{}: no parcel {name:?}", leaf.behavior),
            })
    }
}

impl World for CartWorld {
    fn check(&mut self, _: NodeId, c: &Leaf) -> Result<bool, WorldError> {
        let cart = self.state.base.x;
        let held = |p: &str| self.state.held.as_deref() == Some(p);
        Ok(match c.behavior.as_str() {
            "near" => (self.x_of(c, "place")? - cart).abs() <= 0.15,
            "holding" => held(c.object("parcel").unwrap_or_default()),
            "unwrapped" => !self
                .wrapped
                .iter()
                .any(|w| Some(w.as_str()) == c.object("parcel")),
            "on" => {
                !held(c.object("parcel").unwrap_or_default())
                    && (self.x_of(c, "parcel")? - self.x_of(c, "shelf")?).abs() <= 0.1
            }
            other => {
                return Err(WorldError {
                    message: format!("the cart has no condition {other:?}"),
                });
            }
        })
    }

    fn start(&mut self, _: NodeId, a: &Leaf) -> Result<ActionOutcome, WorldError> {
        let cart = self.state.base.x;
        match a.behavior.as_str() {
            "go to" => {
                let place = self.x_of(a, "place")?;
                let speed = a
                    .params
                    .get("speed")
                    .and_then(|v| v.numbers().first().copied())
                    .unwrap_or(0.3);
                let target = place + (place - cart).signum() * 0.2 * speed * speed;
                self.driving = Some((target, speed));
                Ok(self.drive())
            }
            "pick" => {
                if let Some(h) = &self.state.held {
                    return Ok(ActionOutcome::Failure(format!("Already holding {h}")));
                }
                if (self.x_of(a, "parcel")? - cart).abs() > 0.15 {
                    return Ok(ActionOutcome::Failure("Parcel out of reach".into()));
                }
                if self
                    .wrapped
                    .iter()
                    .any(|w| Some(w.as_str()) == a.object("parcel"))
                {
                    return Ok(ActionOutcome::Failure("Parcel is wrapped".into()));
                }
                let p = self.parcel(a)?;
                self.state.held = Some(p.name.clone());
                Ok(ActionOutcome::Success)
            }
            "unwrap" => {
                if (self.x_of(a, "parcel")? - cart).abs() > 0.15 {
                    return Ok(ActionOutcome::Failure("Parcel out of reach".into()));
                }
                let name = a.object("parcel").unwrap_or_default();
                self.wrapped.retain(|w| w != name);
                Ok(ActionOutcome::Success)
            }
            "put" => {
                let name = a.object("parcel").unwrap_or_default();
                if self.state.held.as_deref() != Some(name) {
                    return Ok(ActionOutcome::Failure(format!("Not holding {name}")));
                }
                self.state.held = None;
                self.parcel(a)?.position[0] = cart;
                Ok(ActionOutcome::Success)
            }
            other => Err(WorldError {
                message: format!("the cart has no action {other:?}"),
            }),
        }
    }

    fn resume(&mut self, id: NodeId, a: &Leaf) -> Result<ActionOutcome, WorldError> {
        if a.behavior == "go to" && self.driving.is_some() {
            return Ok(self.drive());
        }
        self.start(id, a)
    }

    fn halt(&mut self, _: NodeId, _: &Leaf) {
        self.driving = None;
    }
}

impl CartWorld {
    /// One tick of driving towards the target chosen when `go to` started.
    fn drive(&mut self) -> ActionOutcome {
        let Some((target, speed)) = self.driving else {
            return ActionOutcome::Failure("Not driving".into());
        };
        let reach = if self.instant { f64::INFINITY } else { speed };
        let step = (target - self.state.base.x).clamp(-reach, reach);
        self.state.base.x += step;
        self.travelled += step.abs();
        if (target - self.state.base.x).abs() < 1e-9 {
            self.driving = None;
            ActionOutcome::Success
        } else {
            ActionOutcome::Running
        }
    }

    /// Moves the parcel on the cart with it (after each tick).
    fn carry(&mut self) {
        let cart = self.state.base.x;
        if let Some(h) = self.state.held.clone()
            && let Some(o) = self.state.objects.iter_mut().find(|o| o.name == h)
        {
            o.position[0] = cart;
        }
    }
}

/// Runs trees on the rail under the study's end rules.
#[derive(Debug, Clone)]
pub struct CartSimulator {
    /// The rail.
    pub rail: Rail,
    /// The library trees are checked against.
    pub library: NodeLibrary,
}

/// One episode on the rail: bt-core's session does the ticking, the end rules and the
/// observations.
pub type CartEpisode = WorldEpisode<CartWorld>;

impl ObservedWorld for CartWorld {
    fn state(&self) -> &WorldState {
        &self.state
    }
    fn end_tick(&mut self) -> (f64, f64) {
        self.carry();
        (0.0, std::mem::take(&mut self.travelled))
    }
    fn reset(&mut self) {
        *self = CartWorld {
            instant: self.instant,
            ..CartWorld::new(&self.rail)
        };
    }
}

impl Simulator for CartSimulator {
    type Episode = CartEpisode;
    fn start(&self, tree: &BehaviorTree) -> Result<CartEpisode, CoreError> {
        WorldEpisode::new(tree, &self.library, CartWorld::new(&self.rail), TICK_LIMIT)
    }
}

/// Scores an episode: -1 per tick, -100 per goal not reached at the end, -20 for a root
/// that failed, -0.2 per node.
#[derive(Debug, Clone)]
pub struct CartScorer {
    goals: Vec<(String, String)>,
    last: Option<(u64, usize, Option<EpisodeEnd>, Vec<bool>)>,
}

impl Scorer for CartScorer {
    fn observe(&mut self, obs: &Observation<'_>) {
        let x = |n: &str| obs.world.object(n).map(|o| o.position[0]);
        let holds = self
            .goals
            .iter()
            .map(|(p, s)| {
                obs.world.held.as_deref() != Some(p.as_str())
                    && matches!((x(p), x(s)), (Some(a), Some(b)) if (a - b).abs() <= 0.1)
            })
            .collect();
        self.last = Some((obs.tick, obs.size, obs.end, holds));
    }
    fn finish(&mut self) -> Score {
        let (ticks, size, end, holds) = self.last.take().unwrap_or_default();
        let missed = holds.iter().filter(|h| !**h).count() as f64;
        let failed = if end == Some(EpisodeEnd::Failure) {
            20.0
        } else {
            0.0
        };
        let breakdown = [
            ("ticks", -(ticks as f64)),
            ("goals", -100.0 * missed),
            ("failure", -failed),
            ("size", -0.2 * size as f64),
        ];
        let goals = self
            .goals
            .iter()
            .zip(&holds)
            .map(|((p, s), h)| GoalStatus {
                goal: format!("{p} on {s}"),
                holds: *h,
            })
            .collect();
        Score {
            value: breakdown.iter().map(|(_, v)| v).sum(),
            breakdown: breakdown.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            ticks,
            end,
            goals,
            ..Score::default()
        }
    }
}

/// The delivery cart as an assistant [`Domain`].
#[derive(Debug, Clone)]
pub struct Delivery {
    sim: CartSimulator,
}

impl Delivery {
    /// The cart on `rail`.
    pub fn new(rail: Rail) -> Result<Self, CoreError> {
        let library = NodeLibrary::from_toml_str(LIBRARY_TOML)?;
        Ok(Delivery {
            sim: CartSimulator { rail, library },
        })
    }

    /// The rail's goals as a goal Sequence (what an editor would send).
    pub fn goal_tree(&self) -> Result<BehaviorTree, CoreError> {
        let on = |(p, s): &(String, String)| {
            Node::leaf(Leaf::condition(
                "on",
                [
                    ("parcel", ParamValue::Object(p.clone())),
                    ("shelf", ParamValue::Object(s.clone())),
                ],
            ))
        };
        BehaviorTree::new(Node::sequence(self.sim.rail.goals.iter().map(on).collect()))
    }
}

impl Domain for Delivery {
    type Simulator = CartSimulator;
    type Scorer = CartScorer;
    type PlanningWorld = CartWorld;

    fn name(&self) -> &str {
        "delivery cart"
    }
    fn library(&self) -> &NodeLibrary {
        &self.sim.library
    }
    fn simulator(&self) -> &CartSimulator {
        &self.sim
    }
    fn scorer(&self, goals: Option<&BehaviorTree>) -> CartScorer {
        let from_tree = |t: &BehaviorTree| {
            t.root()
                .preorder()
                .into_iter()
                .filter_map(|n| n.as_leaf())
                .filter(|l| l.behavior == "on")
                .filter_map(|l| Some((l.object("parcel")?.into(), l.object("shelf")?.into())))
                .collect()
        };
        CartScorer {
            goals: goals.map_or_else(|| self.sim.rail.goals.clone(), from_tree),
            last: None,
        }
    }
    fn planning_world(&self) -> CartWorld {
        CartWorld::planning(&self.sim.rail)
    }
    fn held(&self, world: &CartWorld) -> Option<String> {
        world.state.held.clone()
    }
    fn scene_info(&self) -> SceneInfo {
        let rail = &self.sim.rail;
        let obj = |(name, x): &(String, f64), movable| SceneObject {
            name: name.clone(),
            movable,
            container: !movable,
            position: [*x, 0.0, 0.0],
            half_extents: [0.1; 3],
        };
        SceneInfo {
            objects: rail
                .parcels
                .iter()
                .map(|p| obj(p, true))
                .chain(rail.shelves.iter().map(|s| obj(s, false)))
                .collect(),
            description: "a cart on a rail carrying parcels to shelves".into(),
            ..SceneInfo::default()
        }
    }
}

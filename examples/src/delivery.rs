//! A robot of one's own, for the `custom_robot` example: a delivery cart on a rail that
//! carries parcels to shelves. It is everything an integrator writes to get trees from the
//! assistant: a node library (as data) and a [`Robot`] (conditions, actions, state);
//! [`bt_assistant::SimpleDomain`] makes the simulator, the scorer (through the cart's own
//! checks) and the planning world (from the library) of them.
//!
//! The physics is a rule of thumb: the cart travels at `speed` metres per tick and
//! overshoots its target by `0.2 * speed²` when it brakes. Fast trips are short but land
//! far from the target: a parcel counts as on a shelf within 0.1 m, a pick reaches 0.15 m,
//! so there is a best speed for the optimisers to find (about 0.7 m/tick).

use bt_assistant::SimpleDomain;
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
postconditions = [
  { behavior = "on", args = { parcel = { param = "parcel" }, shelf = { param = "shelf" } } },
  { behavior = "holding", negated = true, args = { parcel = { param = "parcel" } } },
]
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

/// The cart and the parcels during an episode.
#[derive(Debug, Clone)]
pub struct Cart {
    /// Cart position, parcels and shelves as objects, the parcel on the cart.
    pub state: WorldState,
    /// Base travel since the last tick ended.
    travelled: f64,
    /// Target and speed of the `go to` under way.
    driving: Option<(f64, f64)>,
    /// Parcels still wrapped.
    wrapped: Vec<String>,
    /// Actions finish within the tick they start in: a planning copy that knows what the
    /// library does not (wrapping; see `tests/it/assistant_domains.rs`).
    pub instant: bool,
}

impl Cart {
    /// The cart at 0, the parcels where the rail says.
    pub fn new(rail: &Rail) -> Self {
        let obj = |(name, x): &(String, f64)| ObjectState::at(name, [*x, 0.0, 0.0]);
        let objects = rail.parcels.iter().chain(&rail.shelves).map(obj).collect();
        Cart {
            state: WorldState {
                objects,
                ..WorldState::default()
            },
            travelled: 0.0,
            driving: None,
            wrapped: rail.wrapped.clone(),
            instant: false,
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
}

impl Robot for Cart {
    fn holds(&self, c: &Leaf) -> Result<bool, WorldError> {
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

    fn act(&mut self, a: &Leaf, running: bool) -> Result<ActionOutcome, WorldError> {
        if running && a.behavior == "go to" && self.driving.is_some() {
            return Ok(self.drive());
        }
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

    fn state(&self) -> WorldState {
        self.state.clone()
    }

    /// The parcel on the cart moves with it.
    fn end_tick(&mut self) -> (f64, f64) {
        let cart = self.state.base.x;
        if let Some(h) = self.state.held.clone()
            && let Some(o) = self.state.objects.iter_mut().find(|o| o.name == h)
        {
            o.position[0] = cart;
        }
        (0.0, std::mem::take(&mut self.travelled))
    }

    fn halt(&mut self, _: &Leaf) {
        self.driving = None;
    }
}

/// The delivery cart on `rail` as an assistant domain: the cart, its library, its goals and
/// what goal translators see. Scored -1 per tick, -100 per goal not reached at the end, -20
/// for a root that failed, -0.2 per node ([`bt_core::goal_scorer::GoalWeights::default`]).
pub fn delivery(rail: &Rail) -> Result<SimpleDomain<Cart>, CoreError> {
    let library = NodeLibrary::from_toml_str(LIBRARY_TOML)?;
    let obj = |(name, x): &(String, f64), movable| SceneObject {
        name: name.clone(),
        movable,
        container: !movable,
        position: [*x, 0.0, 0.0],
        half_extents: [0.1; 3],
    };
    let objects = (rail.parcels.iter().map(|p| obj(p, true)))
        .chain(rail.shelves.iter().map(|s| obj(s, false)))
        .collect();
    let scene = SceneInfo {
        objects,
        description: "a cart on a rail carrying parcels to shelves".into(),
        ..SceneInfo::default()
    };
    Ok(SimpleDomain::new("delivery cart", library, Cart::new(rail))
        .tick_limit(TICK_LIMIT)
        .goals(goal_tree(rail)?)
        .scene(scene)
        .exclusive(&["near"]))
}

/// The rail's goals as a goal Sequence (what an editor would send).
pub fn goal_tree(rail: &Rail) -> Result<BehaviorTree, CoreError> {
    let on = |(p, s): &(String, String)| {
        Node::leaf(Leaf::condition(
            "on",
            [
                ("parcel", ParamValue::Object(p.clone())),
                ("shelf", ParamValue::Object(s.clone())),
            ],
        ))
    };
    BehaviorTree::new(Node::sequence(rail.goals.iter().map(on).collect()))
}

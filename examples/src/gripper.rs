//! The gripper of the `gripper` example (issue 14): a robot of one's own on a line, in a
//! TOML library and one [`Robot`]; `bt_assistant::SimpleDomain` does the rest.

use bt_core::prelude::*;

/// The gripper's behaviours.
pub const LIBRARY: &str = r#"
version = 1
[[behaviors]]
name = "at"
kind = "condition"
template = "at {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]
[[behaviors]]
name = "holding"
kind = "condition"
template = "holding {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
[[behaviors]]
name = "on"
kind = "condition"
template = "{item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
[[behaviors]]
name = "move"
kind = "action"
template = "move to {place} {speed}"
params = [{ name = "place", type = { type = "object", domain = "any" } }, { name = "speed", type = { type = "float", lower = 0.1, upper = 1.0, step = 0.0, sigma = 0.2, default = 0.2 } }]
postconditions = [{ behavior = "at", args = { place = { param = "place" } } }]
[[behaviors]]
name = "pick"
kind = "action"
template = "pick {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
preconditions = [{ behavior = "at", args = { place = { param = "item" } } }]
postconditions = [{ behavior = "holding", args = { item = { param = "item" } } }]
[[behaviors]]
name = "drop"
kind = "action"
template = "drop {item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
preconditions = [{ behavior = "holding", args = { item = { param = "item" } } }, { behavior = "at", args = { place = { param = "place" } } }]
postconditions = [{ behavior = "on", args = { item = { param = "item" }, place = { param = "place" } } }, { behavior = "holding", negated = true, args = { item = { param = "item" } } }]
"#;

/// The gripper at `x`; where the apple and the shelf are; what the gripper holds.
#[derive(Debug, Clone)]
pub struct Gripper {
    /// Where the gripper is.
    pub x: f64,
    /// The apple and the shelf, and where they are.
    pub places: Vec<(String, f64)>,
    /// What the gripper holds.
    pub held: Option<String>,
}

impl Gripper {
    fn x_of(&self, leaf: &Leaf, param: &str) -> Result<f64, WorldError> {
        let name = leaf.object(param).unwrap_or_default();
        let place = self.places.iter().find(|(n, _)| n == name).map(|p| p.1);
        place.ok_or(WorldError {
            message: format!("no {name:?} on the line"),
        })
    }
}

impl Robot for Gripper {
    fn holds(&self, c: &Leaf) -> Result<bool, WorldError> {
        let held = self.held.is_some() && self.held.as_deref() == c.object("item");
        Ok(match c.behavior.as_str() {
            "at" => (self.x_of(c, "place")? - self.x).abs() < 0.05,
            "holding" => held,
            _ => !held && (self.x_of(c, "item")? - self.x_of(c, "place")?).abs() < 0.05,
        })
    }

    fn act(&mut self, a: &Leaf, _running: bool) -> Result<ActionOutcome, WorldError> {
        let item = a.object("item").map(str::to_string);
        let at = |to: f64| (to - self.x).abs() < 0.05;
        match a.behavior.as_str() {
            "move" => {
                let step = a
                    .params
                    .get("speed")
                    .and_then(|v| v.numbers().pop())
                    .unwrap_or(0.2);
                let to = self.x_of(a, "place")?;
                self.x += (to - self.x).clamp(-step, step);
                if (to - self.x).abs() > 1e-9 {
                    return Ok(ActionOutcome::Running);
                }
            }
            "pick" if at(self.x_of(a, "item")?) => self.held = item,
            "drop" if at(self.x_of(a, "place")?) && self.held == item => {
                let x = self.x;
                self.held = None;
                self.places
                    .iter_mut()
                    .filter(|p| item == Some(p.0.clone()))
                    .for_each(|p| p.1 = x);
            }
            _ => return Ok(ActionOutcome::Failure("Out of reach".into())),
        }
        Ok(ActionOutcome::Success)
    }

    fn state(&self) -> WorldState {
        let at = |(n, x): &(String, f64)| ObjectState::at(n, [*x, 0.0, 0.0]);
        let objects = self.places.iter().map(at).collect();
        let base = BasePose {
            x: self.x,
            ..BasePose::default()
        };
        WorldState {
            base,
            objects,
            held: self.held.clone(),
        }
    }
}

/// The gripper at 0, the apple at 1 m and the shelf at 3 m, as a domain with its goal.
pub fn domain() -> Result<bt_assistant::SimpleDomain<Gripper>, CoreError> {
    let library = NodeLibrary::from_toml_str(LIBRARY)?;
    let goals = import(
        r#"s( "apple" on "shelf"? )"#,
        &library,
        Format::StringForm,
        &Origin::Code,
    )?;
    let places = vec![("apple".into(), 1.0), ("shelf".into(), 3.0)];
    let robot = Gripper {
        x: 0.0,
        places,
        held: None,
    };
    let domain = bt_assistant::SimpleDomain::new("gripper", library, robot);
    Ok(domain.goals(goals.tree).exclusive(&["at"]))
}

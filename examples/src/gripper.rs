//! The gripper of the `gripper` example: a robot of one's own on a line, in a
//! TOML library and one [`Robot`]; `bt_assistant::SimpleDomain` does the rest.

use bt_assistant::SimpleDomain;
use bt_core::prelude::*;
use std::collections::BTreeMap;

/// The gripper's behaviours, each named by its template's words (`drop on`).
pub const LIBRARY: &str = r#"
version = 1
[[conditions]]
template = "at {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]
[[conditions]]
template = "holding {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
[[conditions]]
template = "{item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
[[actions]]
template = "move to {place} {speed}"
params = [{ name = "place", type = { type = "object", domain = "any" } }, { name = "speed", type = { type = "float", lower = 0.1, upper = 1.0, step = 0.0, sigma = 0.2, default = 0.2 } }]
postconditions = ["at {place}"]
[[actions]]
template = "pick {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
preconditions = ["at {item}"]
postconditions = ["holding {item}"]
[[actions]]
template = "drop {item} on {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "container" } }]
preconditions = ["holding {item}", "at {place}"]
postconditions = ["{item} on {place}", "not holding {item}"]
"#;

/// A gripper on a line and the things on it.
#[derive(Debug, Clone)]
pub struct Gripper {
    /// Where the gripper is, metres.
    pub x: f64,
    /// Where the apple and the shelf are.
    pub places: BTreeMap<String, f64>,
    /// What the gripper holds.
    pub held: Option<String>,
}

impl Gripper {
    fn x_of(&self, leaf: &Leaf, param: &str) -> Result<f64, WorldError> {
        let name = leaf.object(param).unwrap_or_default();
        let x = self.places.get(name).copied();
        x.ok_or_else(|| WorldError::new(format!("no {name:?} on the line")))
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
            "move to" => {
                let (to, step) = (self.x_of(a, "place")?, a.number("speed").unwrap_or(0.2));
                self.x += (to - self.x).clamp(-step, step);
                if (to - self.x).abs() > 1e-9 {
                    return Ok(ActionOutcome::Running);
                }
            }
            "pick" if at(self.x_of(a, "item")?) => self.held = item,
            "drop on" if at(self.x_of(a, "place")?) && self.held == item => {
                self.held = None;
                self.places.insert(item.unwrap_or_default(), self.x);
            }
            _ => return Ok(ActionOutcome::Failure("Out of reach".into())),
        }
        Ok(ActionOutcome::Success)
    }

    fn state(&self) -> WorldState {
        let at = |(n, x): (&String, &f64)| ObjectState::at(n, [*x, 0.0, 0.0]);
        let objects = self.places.iter().map(at).collect();
        WorldState::new([self.x, 0.0, 0.0], objects, self.held.clone())
    }
}

/// The gripper at 0, the apple at 1 m and the shelf at 3 m, as a domain with its goal.
pub fn domain() -> Result<SimpleDomain<Gripper>, CoreError> {
    let library = NodeLibrary::from_toml_str(LIBRARY)?;
    let places = BTreeMap::from([("apple".into(), 1.0), ("shelf".into(), 3.0)]);
    let (x, held, goals) = (0.0, None, r#"s( "apple" on "shelf"? )"#);
    let domain = SimpleDomain::new("gripper", library, Gripper { x, places, held });
    domain.exclusive(&["at"]).goals_in_string_form(goals)
}

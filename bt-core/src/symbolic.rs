//! A planning world derived from the node library alone: what holds is the
//! start world's answer until an action changes it. An action whose preconditions hold
//! makes its postconditions true at once (false, for a negated postcondition) and
//! succeeds; otherwise it fails naming the precondition. The planner can then plan for any
//! robot whose library states its actions' pre- and postconditions, with no hand-written
//! planning world.

use crate::format::string::leaf_to_string;
use crate::library::NodeLibrary;
use crate::tree::{Leaf, NodeId};
use crate::world::{ActionOutcome, Conditions, World, WorldError};

/// What an action did to one condition instance.
#[derive(Debug, Clone, PartialEq)]
enum Change {
    /// It holds (or not) from now on.
    Set(Leaf, bool),
    /// It holds, and no other instance of its behaviour does (an exclusive behaviour).
    Only(Leaf),
}

/// The library's actions over a start world's conditions.
///
/// ```
/// use bt_core::prelude::*;
/// use bt_core::symbolic::SymbolicWorld;
/// use bt_core::world::Conditions;
/// /// At the start nothing holds.
/// struct Nothing;
/// impl Conditions for Nothing {
///     fn holds(&self, _: &Leaf) -> Result<bool, WorldError> { Ok(false) }
/// }
/// let lib = NodeLibrary::study();
/// let mut w = SymbolicWorld::new(lib.clone(), Nothing).exclusive(&["robot near"]);
/// let t = |s: &str| import(s, &lib, Format::StringForm, &Origin::Code).map(|i| i.tree.root().as_leaf().cloned().unwrap());
/// let (grasp, near) = (t(r#"grasp "cube"!"#)?, t(r#"robot near "cube"?"#)?);
/// // grasp needs robot near "cube": it fails, naming it, until move to "cube" ran.
/// assert!(matches!(w.start(NodeId(1), &grasp)?, ActionOutcome::Failure(m) if m.contains("robot near")));
/// w.start(NodeId(2), &t(r#"move to "cube" (0.0, 0.0) 0.0!"#)?)?;
/// assert!(w.holds(&near)?);
/// assert_eq!(w.start(NodeId(1), &grasp)?, ActionOutcome::Success);
/// assert!(w.holds(&t(r#"grasped "cube"?"#)?)?);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
#[derive(Debug, Clone)]
pub struct SymbolicWorld<S> {
    library: NodeLibrary,
    start: S,
    changes: Vec<Change>,
    exclusive: Vec<String>,
}

impl<S: Conditions> SymbolicWorld<S> {
    /// The world at the start: every condition as `start` answers it.
    pub fn new(library: NodeLibrary, start: S) -> Self {
        SymbolicWorld {
            library,
            start,
            changes: Vec::new(),
            exclusive: Vec::new(),
        }
    }

    /// Behaviours of which at most one instance holds (the robot is near one place, holds
    /// one object): making one true makes the others false.
    pub fn exclusive<T: AsRef<str>>(mut self, behaviours: &[T]) -> Self {
        self.exclusive = behaviours.iter().map(|b| b.as_ref().to_string()).collect();
        self
    }

    /// The start world.
    pub fn start_world(&self) -> &S {
        &self.start
    }

    fn words(&self, leaf: &Leaf) -> String {
        leaf_to_string(leaf, &self.library)
    }
}

impl<S: Conditions> Conditions for SymbolicWorld<S> {
    fn holds(&self, condition: &Leaf) -> Result<bool, WorldError> {
        for change in self.changes.iter().rev() {
            match change {
                Change::Set(l, v) if l == condition => return Ok(*v),
                Change::Only(l) if l.behavior == condition.behavior => return Ok(l == condition),
                _ => {}
            }
        }
        self.start.holds(condition)
    }
}

impl<S: Conditions> World for SymbolicWorld<S> {
    fn check(&mut self, _: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        self.holds(condition)
    }

    fn start(&mut self, _: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        let b = self
            .library
            .get(&action.behavior)
            .ok_or_else(|| WorldError {
                message: format!("no behaviour {:?} in the library", action.behavior),
            })?;
        let instance = |t: &crate::library::ConditionTemplate| {
            t.instantiate(&action.params).ok_or_else(|| WorldError {
                message: format!(
                    "{}: a condition of {:?} takes a parameter the action lacks",
                    self.words(action),
                    t.behavior
                ),
            })
        };
        for pre in &b.preconditions {
            let c = instance(pre)?;
            if self.holds(&c)? == pre.negated {
                let not = if pre.negated {
                    "still holds"
                } else {
                    "does not hold"
                };
                return Ok(ActionOutcome::Failure(format!(
                    "precondition {} {not}",
                    self.words(&c)
                )));
            }
        }
        let mut changes = Vec::new();
        for post in &b.postconditions {
            let c = instance(post)?;
            changes.push(if post.negated {
                Change::Set(c, false)
            } else if self.exclusive.contains(&c.behavior) {
                Change::Only(c)
            } else {
                Change::Set(c, true)
            });
        }
        self.changes.extend(changes);
        Ok(ActionOutcome::Success)
    }
}

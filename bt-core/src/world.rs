//! The leaf-execution interface a simulated world or a real robot implements.

use crate::blackboard::Value;
use crate::script::Script;
use crate::tree::{Leaf, NodeId};

/// What an action reports when started or continued.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ActionOutcome {
    /// Needs more ticks.
    Running,
    /// Done.
    Success,
    /// Cannot be done; the message is shown to users, the planner and the LLM, so keep its
    /// wording stable (docs/tasks.md lists the study's messages).
    Failure(String),
}

/// An error of the world itself (not a failing leaf): an unknown object, a broken robot link.
/// It stops the tick; a failing condition or action is not an error.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{message}")]
pub struct WorldError {
    /// What went wrong, naming the bad value.
    pub message: String,
}

impl WorldError {
    /// An error saying `message`.
    pub fn new(message: impl Into<String>) -> Self {
        WorldError {
            message: message.into(),
        }
    }
}

/// Executes leaves: the simulator, the planning world and real-robot adapters implement it.
/// Only `check` and `start` are required; `resume` defaults to starting again and `halt`
/// to doing nothing.
///
/// ```
/// use bt_core::prelude::*;
/// /// A robot whose every action takes three ticks and whose conditions never hold.
/// #[derive(Default)]
/// struct Slow { ticks: u32 }
/// impl World for Slow {
///     fn check(&mut self, _: NodeId, _: &Leaf) -> Result<bool, WorldError> { Ok(false) }
///     fn start(&mut self, id: NodeId, a: &Leaf) -> Result<ActionOutcome, WorldError> {
///         self.ticks = 0;
///         self.resume(id, a)
///     }
///     fn resume(&mut self, _: NodeId, _: &Leaf) -> Result<ActionOutcome, WorldError> {
///         self.ticks += 1;
///         Ok(if self.ticks == 3 { ActionOutcome::Success } else { ActionOutcome::Running })
///     }
/// }
/// let lib = NodeLibrary::study();
/// let tree = import(r#"s( grasp "bowl"! )"#, &lib, Format::StringForm, &Origin::Code)?.tree;
/// let mut exec = Executor::new(&tree, &lib)?;
/// let mut robot = Slow::default();
/// let roots: Vec<_> = (0..3).map(|_| exec.tick(&mut robot).map(|r| r.root)).collect::<Result<_, _>>()?;
/// assert_eq!(roots, [Some(Status::Running), Some(Status::Running), Some(Status::Success)]);
/// # Ok::<(), CoreError>(())
/// ```
pub trait World {
    /// Evaluates a condition leaf (a tree node, or an action's postcondition, which gets the
    /// action's id).
    fn check(&mut self, node: NodeId, condition: &Leaf) -> Result<bool, WorldError>;

    /// Starts an action that was not running.
    fn start(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError>;

    /// Continues a running action.
    fn resume(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.start(node, action)
    }

    /// Tells a running action that it was halted.
    fn halt(&mut self, node: NodeId, action: &Leaf) {
        let _ = (node, action);
    }

    /// What the leaf just checked, started or resumed writes to its output (and in/out)
    /// ports, by port name: the executor stores each value in the blackboard entry the
    /// port is bound to (`path="{path}"`), converted to that entry's type if it has one.
    /// Asked only of leaves with bound ports; a port that is not bound is ignored. None by
    /// default.
    fn outputs(&mut self, node: NodeId, leaf: &Leaf) -> Vec<(String, Value)> {
        let _ = (node, leaf);
        Vec::new()
    }

    /// A script over the blackboard that answers this call instead of the world (a dry
    /// run's leaf scripted by its effect on the entries, `docs/scripts.md`): the executor
    /// runs it in the leaf's scope, and its value is the answer, `true` / `false` or a
    /// status as text (`'RUNNING'`, `'SUCCESS'`, `'FAILURE'`). Asked before each check,
    /// start and resume of a leaf of the tree (not of an action's postconditions). None by
    /// default: the world answers.
    fn answer_script(&mut self, node: NodeId, leaf: &Leaf, call: Call) -> Option<Script> {
        let _ = (node, leaf, call);
        None
    }
}

/// Which call of a leaf [`World::answer_script`] is asked about.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    /// A condition is checked.
    Check,
    /// An action is started.
    Start,
    /// A running action is continued.
    Resume,
}

/// Condition checks that leave the world as it is: what a scorer may ask after a tick, so
/// that a robot's goal logic is written once (in its world) and scored from there.
pub trait Conditions {
    /// Whether `condition` holds now.
    fn holds(&self, condition: &Leaf) -> Result<bool, WorldError>;
}

/// The world's own condition checks as an observation carries them ([`Checks::none`] when
/// the world offers none).
#[derive(Clone, Copy, Default)]
pub struct Checks<'a>(pub Option<&'a dyn Conditions>);

impl Checks<'_> {
    /// No checks: the world offers none.
    pub fn none() -> Self {
        Checks(None)
    }

    /// Whether `condition` holds, if the world can tell (a check that errs tells nothing).
    pub fn holds(&self, condition: &Leaf) -> Option<bool> {
        self.0.and_then(|w| w.holds(condition).ok())
    }
}

impl std::fmt::Debug for Checks<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.0.is_some() {
            "Checks(world)"
        } else {
            "Checks(none)"
        })
    }
}

impl PartialEq for Checks<'_> {
    fn eq(&self, other: &Self) -> bool {
        match (self.0, other.0) {
            (None, None) => true,
            (Some(a), Some(b)) => std::ptr::addr_eq(a, b),
            _ => false,
        }
    }
}

impl<W: World + ?Sized> World for &mut W {
    fn check(&mut self, node: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        (**self).check(node, condition)
    }
    fn start(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        (**self).start(node, action)
    }
    fn resume(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        (**self).resume(node, action)
    }
    fn halt(&mut self, node: NodeId, action: &Leaf) {
        (**self).halt(node, action)
    }
    fn outputs(&mut self, node: NodeId, leaf: &Leaf) -> Vec<(String, Value)> {
        (**self).outputs(node, leaf)
    }
    fn answer_script(&mut self, node: NodeId, leaf: &Leaf, call: Call) -> Option<Script> {
        (**self).answer_script(node, leaf, call)
    }
}

impl<W: World + ?Sized> World for Box<W> {
    fn check(&mut self, node: NodeId, condition: &Leaf) -> Result<bool, WorldError> {
        (**self).check(node, condition)
    }
    fn start(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        (**self).start(node, action)
    }
    fn resume(&mut self, node: NodeId, action: &Leaf) -> Result<ActionOutcome, WorldError> {
        (**self).resume(node, action)
    }
    fn halt(&mut self, node: NodeId, action: &Leaf) {
        (**self).halt(node, action)
    }
    fn outputs(&mut self, node: NodeId, leaf: &Leaf) -> Vec<(String, Value)> {
        (**self).outputs(node, leaf)
    }
    fn answer_script(&mut self, node: NodeId, leaf: &Leaf, call: Call) -> Option<Script> {
        (**self).answer_script(node, leaf, call)
    }
}

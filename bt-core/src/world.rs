//! The leaf-execution interface a simulated world or a real robot implements.

use crate::tree::{Leaf, NodeId};

/// What an action reports when started or continued.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ActionOutcome {
    /// Needs more ticks.
    Running,
    /// Done.
    Success,
    /// Cannot be done; the message is shown to users, the planner and the LLM, so keep its
    /// wording stable (TASKS.md lists the study's messages).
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
}

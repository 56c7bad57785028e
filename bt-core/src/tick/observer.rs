//! Watching a run from outside while it ticks: every status change as it happens and a
//! chance to replace a node's tick, what BT.CPP's status-change loggers and its pre-tick
//! callbacks give Groot2's live monitor (breakpoints and fault injection).

use super::{Executor, Transition};
use crate::blackboard::Blackboard;
use crate::status::Status;
use std::sync::Arc;

/// Watches an [`Executor`] from inside its ticks. The calls come on the ticking thread;
/// an observer may block in [`TickObserver::pre_tick`] (a breakpoint pauses the run).
pub trait TickObserver: Send + Sync {
    /// Node `transition.index` changed status, in the order BT.CPP's loggers see it.
    fn transition(&self, transition: Transition) {
        let _ = transition;
    }

    /// Called before node `index` ticks while its status is not completed (BT.CPP's
    /// pre-tick callback): `Some(Success)` or `Some(Failure)` is the node's status without
    /// its tick running; anything else lets it tick.
    fn pre_tick(&self, index: usize, blackboard: &Blackboard) -> Option<Status> {
        let _ = (index, blackboard);
        None
    }

    /// A tick ended (the root returned).
    fn tick_done(&self, blackboard: &Blackboard) {
        let _ = blackboard;
    }
}

/// The observer an executor holds; its clones share it.
#[derive(Clone)]
pub(super) struct Observer(pub(super) Arc<dyn TickObserver>);

impl std::fmt::Debug for Observer {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Observer")
    }
}

impl Executor {
    /// Sets (or with `None` removes) the observer told about every transition and asked
    /// before every tick of a node; a clone of the executor keeps it.
    pub fn observe(&mut self, observer: Option<Arc<dyn TickObserver>>) {
        self.observer = observer.map(Observer);
        self.track();
    }

    /// Keeps the statuses the transitions are taken from while anyone wants them.
    pub(super) fn track(&mut self) {
        let wanted = self.recording || self.observer.is_some();
        if !wanted {
            self.logged = Vec::new();
        } else if self.logged.is_empty() {
            self.logged = self.state.clone();
        }
    }

    /// The observer's replacement for node `i`'s tick, if it has one.
    pub(super) fn replaced(&self, i: usize) -> Option<Status> {
        let o = self.observer.as_ref()?;
        if self.state[i].is_some_and(Status::is_completed) {
            return None;
        }
        o.0.pre_tick(i, &self.blackboard)
            .filter(|s| s.is_completed())
    }
}

//! The node status transitions of a run, in the order BT.CPP's `StatusChangeLogger` sees
//! them (what its `FileLogger2` and Groot2 record): every change of a node's status,
//! IDLE included, with a control or decorator going RUNNING when BT.CPP's sets itself
//! running, before its children run. Off unless asked for, so episodes pay nothing.

use super::*;

/// One node's status change. `index` is the node's pre-order position, which is BT.CPP's
/// node UID minus one (SubTrees counted where they stand, their tree after them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Transition {
    /// The node's pre-order index.
    pub index: usize,
    /// Its new status; `None` is IDLE.
    pub status: Option<Status>,
}

impl Executor {
    /// Starts (or stops) recording transitions; the record starts empty with every node
    /// IDLE as BT.CPP's logger sees it.
    pub fn record_transitions(&mut self, on: bool) {
        self.transitions.clear();
        self.recording = on;
        self.logged = Vec::new();
        self.track();
    }

    /// The transitions recorded since the last call, in order.
    pub fn take_transitions(&mut self) -> Vec<Transition> {
        std::mem::take(&mut self.transitions)
    }

    /// Sets node `i`'s status, recording the change.
    pub(super) fn set_state(&mut self, i: usize, s: Option<Status>) {
        self.state[i] = s;
        self.log(i, s);
    }

    /// Records that node `i`'s status is now `s` for the logger, if it changed.
    pub(super) fn log(&mut self, i: usize, s: Option<Status>) {
        if let Some(seen) = self.logged.get_mut(i)
            && *seen != s
        {
            *seen = s;
            let t = Transition {
                index: i,
                status: s,
            };
            if self.recording {
                self.transitions.push(t);
            }
            if let Some(o) = &self.observer {
                o.0.transition(t);
            }
        }
    }

    /// Before node `i`'s own tick: a control or decorator that BT.CPP sets RUNNING before
    /// its children run is logged RUNNING now (its state is stored after its tick).
    pub(super) fn log_running_first(&mut self, i: usize) {
        if self.logged.is_empty() {
            return;
        }
        let first = match self.node(i).kind {
            Kind::Control(_) | Kind::Nav2(_) | Kind::Delay(_) => true,
            // BT.CPP's SubTree sets itself RUNNING first only from IDLE (a completed one
            // that nobody reset goes RUNNING when its tick returns).
            Kind::SubTree => self.state[i].is_none(),
            Kind::Decorator(_) => self.set_running_before(i, self.counter[i]),
            // A loop sets itself RUNNING only when it ticks its child (loops.rs); Switch,
            // Precondition and the update checks never do.
            _ => false,
        };
        if first {
            self.log(i, Some(Status::Running));
        }
    }
}

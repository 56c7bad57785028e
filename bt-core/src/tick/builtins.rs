//! BT.CPP v4's other built-in controls and decorators, each as BT.CPP 4.8 ticks it:
//! `IfThenElse`, `WhileDoElse`, `ParallelAll`, `KeepRunningUntilFailure` and `RunOnce`,
//! and the `Script` / `ScriptCondition` leaves.

use super::*;

/// `RunOnce`'s memory in `counter`: not yet run, or the status its run returned.
const NOT_RUN: i64 = 0;
const RAN_SUCCESS: i64 = 1;
const RAN_FAILURE: i64 = 2;

impl Executor {
    /// A `Script` succeeds once its statements ran; a `ScriptCondition` holds when its value
    /// is true. A script that fails while it runs fails the tick, as BT.CPP throws.
    pub(super) fn script(&mut self, i: usize) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let f = self.node(i);
        let compiled = Arc::clone(&self.compiled);
        let leaf = compiled
            .leaves
            .get(f.leaf as usize)
            .ok_or_else(|| internal(i))?;
        let script = compiled.scripts[f.leaf as usize]
            .as_ref()
            .ok_or_else(|| internal(i))?;
        let fail = |message: String| CoreError::Leaf {
            node: f.id.to_string(),
            behavior: leaf.behavior.clone(),
            message,
        };
        let key = |k: &str| scope::stored_key(&compiled.scopes, f.scope, k);
        let value = script
            .run_scoped(&mut self.blackboard, &Default::default(), &key)
            .map_err(|e| fail(e.to_string()))?;
        if matches!(f.kind, Kind::Script) {
            return Ok(Status::Success);
        }
        let holds = crate::script::truth(&value)
            .ok_or_else(|| fail(format!("the value {value} is not true or false")))?;
        Ok(if holds {
            Status::Success
        } else {
            Status::Failure
        })
    }

    /// `IfThenElse`: `counter` holds the branch being run (0 = still at the condition).
    pub(super) fn if_then_else(
        &mut self,
        i: usize,
        w: &mut dyn World,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        if self.counter[i] == 0 {
            match self.tick_node(self.child(i, 0), w)? {
                Status::Running => return Ok(Status::Running),
                Status::Success => self.counter[i] = 1,
                Status::Failure if n == 3 => self.counter[i] = 2,
                Status::Failure => return Ok(Status::Failure),
                // BT.CPP throws "Something unexpected happened in IfThenElseNode".
                Status::Skipped => return Err(self.refused(i, "its condition was skipped")),
            }
        }
        let branch = self.child(i, self.counter[i] as usize);
        let s = self.tick_node(branch, w)?;
        if s != Status::Running {
            self.reset_children(i, w)?;
            self.counter[i] = 0;
        }
        Ok(s)
    }

    /// `WhileDoElse`: the condition every tick; the branch that no longer applies is halted.
    pub(super) fn while_do_else(
        &mut self,
        i: usize,
        w: &mut dyn World,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let s = match self.tick_node(self.child(i, 0), w)? {
            Status::Running => return Ok(Status::Running),
            Status::Success => {
                if n == 3 {
                    self.reset_child(self.child(i, 2), w)?;
                }
                self.tick_node(self.child(i, 1), w)?
            }
            Status::Failure if n == 3 => {
                self.reset_child(self.child(i, 1), w)?;
                self.tick_node(self.child(i, 2), w)?
            }
            Status::Failure => Status::Failure,
            // BT.CPP returns IDLE, which its parent refuses ("should not return IDLE").
            Status::Skipped => return Err(self.refused(i, "its condition was skipped")),
        };
        if s != Status::Running {
            self.reset_children(i, w)?;
        }
        Ok(s)
    }

    /// `ParallelAll`: completed children in `completed`, failures so far in `counter`.
    pub(super) fn parallel_all(
        &mut self,
        i: usize,
        w: &mut dyn World,
        max_failures: i32,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let threshold = if max_failures < 0 {
            (n as i64 + i64::from(max_failures) + 1).max(0)
        } else {
            i64::from(max_failures)
        };
        let first = self.node(i).first as usize;
        let mut skipped = 0;
        for k in 0..n {
            if self.completed[first + k] {
                continue;
            }
            match self.tick_node(self.child(i, k), w)? {
                Status::Success => self.completed[first + k] = true,
                Status::Failure => {
                    self.completed[first + k] = true;
                    self.counter[i] += 1;
                }
                Status::Running => {}
                Status::Skipped => skipped += 1,
            }
        }
        if skipped == n {
            return Ok(Status::Skipped);
        }
        let done = self.completed[first..first + n]
            .iter()
            .filter(|c| **c)
            .count();
        if skipped + done < n {
            return Ok(Status::Running);
        }
        let failed = self.counter[i] >= threshold;
        self.reset_children(i, w)?;
        self.clear_parallel(i);
        Ok(if failed {
            Status::Failure
        } else {
            Status::Success
        })
    }

    /// `KeepRunningUntilFailure`: a success restarts the child; a skip returns the node's
    /// own status, which it set to Running.
    pub(super) fn keep_running(
        &mut self,
        i: usize,
        w: &mut dyn World,
    ) -> Result<Status, CoreError> {
        let c = self.child(i, 0);
        match self.tick_node(c, w)? {
            Status::Failure => {
                self.reset_child(c, w)?;
                Ok(Status::Failure)
            }
            Status::Success => {
                self.reset_child(c, w)?;
                Ok(Status::Running)
            }
            Status::Running | Status::Skipped => Ok(Status::Running),
        }
    }

    /// `RunOnce`: its memory survives halts, as BT.CPP's `already_ticked_` does.
    pub(super) fn run_once(
        &mut self,
        i: usize,
        w: &mut dyn World,
        then_skip: bool,
    ) -> Result<Status, CoreError> {
        match self.counter[i] {
            NOT_RUN => {}
            _ if then_skip => return Ok(Status::Skipped),
            RAN_SUCCESS => return Ok(Status::Success),
            _ => return Ok(Status::Failure),
        }
        let c = self.child(i, 0);
        let s = self.tick_node(c, w)?;
        if s.is_completed() {
            self.counter[i] = if s == Status::Success {
                RAN_SUCCESS
            } else {
                RAN_FAILURE
            };
            self.reset_child(c, w)?;
        }
        Ok(s)
    }

    /// Whether a node that returned Skipped from its own tick had set itself Running first,
    /// as every BT.CPP control and decorator does, except `RunOnce` skipping after its run.
    pub(super) fn set_running_before(&self, i: usize, counter_before: i64) -> bool {
        // BT.CPP's Precondition, Switch, loops and update decorators do not set themselves
        // Running before they return Skipped.
        !matches!(
            self.node(i).kind,
            Kind::Decorator(Decorator::RunOnce { .. }) if counter_before != NOT_RUN
        ) && !matches!(
            self.node(i).kind,
            Kind::Precondition(..) | Kind::Switch(_) | Kind::Loop(_) | Kind::Updated(..)
        )
    }

    pub(super) fn refused(&self, i: usize, message: &str) -> CoreError {
        CoreError::Invalid {
            path: format!("node {}", self.node(i).id),
            message: message.to_string(),
        }
    }
}

//! The control nodes and decorators of [`Executor`], each as BT.CPP v4 ticks it: the
//! reactive Sequence and Fallback, the memory variants, Parallel, the decorators and
//! Repeat; and halting and resetting nodes (BT.CPP's `haltNode`, `resetChild`).

use super::*;

impl Executor {
    /// BT.CPP `haltNode`: resets the node's memory, halts running descendants, then runs
    /// the node's `_onHalted` script.
    pub(super) fn halt_node(&mut self, i: usize, w: &mut dyn World) -> Result<(), CoreError> {
        match self.node(i).kind {
            Kind::Action => {
                if self.state[i] == Some(Status::Running) {
                    let id = self.node(i).id;
                    // A bound leaf whose entry went away is halted with what it was given.
                    if let Ok(leaf) = self
                        .resolved(i)
                        .or_else(|_| self.leaf_of(i).map(Cow::Borrowed))
                    {
                        w.halt(id, &leaf);
                    }
                    self.report.halted.push(i);
                }
            }
            Kind::Condition
            | Kind::Script
            | Kind::ScriptCondition
            | Kind::Fixed(_)
            | Kind::SetBlackboard
            | Kind::UnsetBlackboard
            | Kind::WasUpdated => {}
            // BT.CPP's update decorators remember the write count they saw over a halt, and
            // do not halt their child.
            Kind::Updated(..) => self.counter[i] &= !1,
            Kind::Sleep => self.counter[i] = 0,
            Kind::Control(c) => {
                self.reset_children(i, w)?;
                if matches!(c, Control::Parallel { .. } | Control::ParallelAll { .. }) {
                    self.clear_parallel(i);
                } else if c != Control::SequenceStar {
                    // BT.CPP's SequenceWithMemory keeps its place when halted; all others reset.
                    self.counter[i] = 0;
                }
            }
            Kind::Nav2(_)
            | Kind::SubTree
            | Kind::Switch(_)
            | Kind::Precondition(..)
            | Kind::Loop(_)
            | Kind::Delay(_) => {
                self.reset_children(i, w)?;
                self.counter[i] = 0;
            }
            Kind::Decorator(d) => {
                self.reset_children(i, w)?;
                // BT.CPP's RunOnce remembers its run over a halt.
                if !matches!(d, Decorator::RunOnce { .. }) {
                    self.counter[i] = 0;
                }
            }
        }
        self.set_state(i, None);
        self.on_halted(i)
    }

    /// BT.CPP `haltChild`/`resetChild`: halt if running, then back to IDLE.
    pub(super) fn reset_child(&mut self, c: usize, w: &mut dyn World) -> Result<(), CoreError> {
        if self.state[c] == Some(Status::Running) {
            self.halt_node(c, w)?;
        }
        self.set_state(c, None);
        Ok(())
    }

    pub(super) fn reset_children(&mut self, i: usize, w: &mut dyn World) -> Result<(), CoreError> {
        for k in 0..self.child_count(i) {
            self.reset_child(self.child(i, k), w)?;
        }
        Ok(())
    }

    pub(super) fn reactive(
        &mut self,
        i: usize,
        w: &mut dyn World,
        sequence: bool,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let mut all_skipped = true;
        for k in 0..n {
            let c = self.child(i, k);
            let s = self.tick_node(c, w)?;
            all_skipped &= s == Status::Skipped;
            match s {
                Status::Running => {
                    for j in 0..n {
                        if j != k {
                            self.reset_child(self.child(i, j), w)?;
                        }
                    }
                    return Ok(Status::Running);
                }
                Status::Failure if sequence => {
                    self.reset_children(i, w)?;
                    return Ok(Status::Failure);
                }
                Status::Success if !sequence => {
                    self.reset_children(i, w)?;
                    return Ok(Status::Success);
                }
                // So that it can be skipped again next time.
                Status::Skipped => self.reset_child(c, w)?,
                _ => {}
            }
        }
        self.reset_children(i, w)?;
        Ok(if all_skipped {
            Status::Skipped
        } else if sequence {
            Status::Success
        } else {
            Status::Failure
        })
    }

    /// A memory control's place: the current child and how many children it skipped
    /// (BT.CPP forgets the skipped count when the node starts from IDLE).
    fn place(&mut self, i: usize) -> (usize, i64) {
        let base = self.child_count(i) as i64 + 1;
        if self.state[i].is_none() {
            self.counter[i] %= base;
        }
        let c = self.counter[i].max(0);
        ((c % base) as usize, c / base)
    }

    fn set_place(&mut self, i: usize, idx: usize, skipped: i64) {
        self.counter[i] = idx as i64 + (self.child_count(i) as i64 + 1) * skipped;
    }

    pub(super) fn sequence_memory(
        &mut self,
        i: usize,
        w: &mut dyn World,
        keep_on_failure: bool,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let (mut idx, mut skipped) = self.place(i);
        while idx < n {
            let c = self.child(i, idx);
            let prev = self.state[c];
            match self.tick_node(c, w)? {
                Status::Running => {
                    self.set_place(i, idx, skipped);
                    return Ok(Status::Running);
                }
                Status::Success if keep_on_failure && prev.is_none() && idx + 1 < n => {
                    // BT.CPP's SequenceWithMemory yields after a child that completed in one
                    // tick and asks to be woken up at once (measured with behaviortreepy).
                    self.set_place(i, idx + 1, skipped);
                    self.wake_up = true;
                    return Ok(Status::Running);
                }
                Status::Failure => {
                    if keep_on_failure {
                        for j in idx..n {
                            self.reset_child(self.child(i, j), w)?;
                        }
                        self.set_place(i, idx, skipped);
                    } else {
                        self.reset_children(i, w)?;
                        self.set_place(i, 0, skipped);
                    }
                    return Ok(Status::Failure);
                }
                Status::Success => idx += 1,
                Status::Skipped => {
                    idx += 1;
                    skipped += 1;
                }
            }
        }
        self.reset_children(i, w)?;
        self.counter[i] = 0;
        Ok(if skipped == n as i64 {
            Status::Skipped
        } else {
            Status::Success
        })
    }

    pub(super) fn fallback_memory(
        &mut self,
        i: usize,
        w: &mut dyn World,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let (mut idx, mut skipped) = self.place(i);
        while idx < n {
            let c = self.child(i, idx);
            match self.tick_node(c, w)? {
                Status::Running => {
                    self.set_place(i, idx, skipped);
                    return Ok(Status::Running);
                }
                Status::Success => {
                    self.reset_children(i, w)?;
                    self.set_place(i, 0, skipped);
                    return Ok(Status::Success);
                }
                Status::Failure => idx += 1,
                Status::Skipped => {
                    idx += 1;
                    skipped += 1;
                }
            }
        }
        self.reset_children(i, w)?;
        self.counter[i] = 0;
        Ok(if skipped == n as i64 {
            Status::Skipped
        } else {
            Status::Failure
        })
    }

    pub(super) fn parallel(
        &mut self,
        i: usize,
        w: &mut dyn World,
        st: i32,
        ft: i32,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let threshold = |t: i32| {
            if t < 0 {
                (n as i64 + t as i64 + 1).max(0) as usize
            } else {
                t as usize
            }
        };
        let (need_success, need_failure) = (threshold(st), threshold(ft));
        let mut skipped = 0;
        for k in 0..n {
            let slot = self.node(i).first as usize + k;
            if !self.completed[slot] {
                let c = self.child(i, k);
                match self.tick_node(c, w)? {
                    Status::Running => {}
                    Status::Skipped => skipped += 1,
                    s => {
                        self.completed[slot] = true;
                        // Successes and failures are kept in `counter` as success + n * failure.
                        self.counter[i] += if s == Status::Success {
                            1
                        } else {
                            n as i64 + 1
                        };
                    }
                }
            }
            let (successes, failures) = self.parallel_counts(i);
            // With a negative threshold BT.CPP counts skipped children as successes.
            if successes >= need_success || (st < 0 && successes + skipped >= need_success) {
                self.clear_parallel(i);
                self.reset_children(i, w)?;
                return Ok(Status::Success);
            }
            if n - failures < need_success || failures == need_failure {
                self.clear_parallel(i);
                self.reset_children(i, w)?;
                return Ok(Status::Failure);
            }
        }
        Ok(if skipped == n {
            Status::Skipped
        } else {
            Status::Running
        })
    }

    pub(super) fn parallel_counts(&self, i: usize) -> (usize, usize) {
        let n = self.child_count(i) as i64;
        let failures = (self.counter[i] / (n + 1)) as usize;
        let successes = (self.counter[i] % (n + 1)) as usize;
        (successes, failures)
    }

    pub(super) fn clear_parallel(&mut self, i: usize) {
        let f = self.node(i);
        let slots = f.first as usize..(f.first + f.count) as usize;
        self.completed[slots].iter_mut().for_each(|c| *c = false);
        self.counter[i] = 0;
    }

    pub(super) fn decorator(
        &mut self,
        i: usize,
        w: &mut dyn World,
        d: Decorator,
    ) -> Result<Status, CoreError> {
        let c = self.child(i, 0);
        match d {
            Decorator::Inverter => {
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w)?;
                }
                Ok(match s {
                    Status::Success => Status::Failure,
                    Status::Failure => Status::Success,
                    other => other,
                })
            }
            Decorator::ForceSuccess | Decorator::ForceFailure => {
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w)?;
                    return Ok(if d == Decorator::ForceSuccess {
                        Status::Success
                    } else {
                        Status::Failure
                    });
                }
                Ok(s)
            }
            Decorator::Repeat { cycles } => self.repeat(i, c, w, cycles, Status::Success),
            Decorator::RetryUntilSuccessful { attempts } => {
                self.repeat(i, c, w, attempts, Status::Failure)
            }
            Decorator::KeepRunningUntilFailure => self.keep_running(i, w),
            Decorator::RunOnce { then_skip } => self.run_once(i, w, then_skip),
            Decorator::Timeout { ticks } => {
                if self.state[i] != Some(Status::Running) {
                    self.counter[i] = 0;
                }
                self.counter[i] += 1;
                if self.counter[i] > ticks as i64 {
                    self.reset_child(c, w)?;
                    self.counter[i] = 0;
                    return Ok(Status::Failure);
                }
                let s = self.tick_node(c, w)?;
                if s.is_completed() {
                    self.reset_child(c, w)?;
                    self.counter[i] = 0;
                }
                Ok(s)
            }
        }
    }

    /// Repeat (`again` = Success) and RetryUntilSuccessful (`again` = Failure).
    pub(super) fn repeat(
        &mut self,
        i: usize,
        c: usize,
        w: &mut dyn World,
        limit: i32,
        again: Status,
    ) -> Result<Status, CoreError> {
        let more = |count: i64| limit == -1 || count < limit as i64;
        let mut count = self.counter[i];
        while more(count) {
            let prev = self.state[c];
            let s = self.tick_node(c, w)?;
            if s == Status::Running {
                self.counter[i] = count;
                return Ok(Status::Running);
            }
            self.reset_child(c, w)?;
            if s == Status::Skipped {
                // BT.CPP skips the decorator too and keeps its count.
                self.counter[i] = count;
                return Ok(Status::Skipped);
            }
            if s != again {
                self.counter[i] = 0;
                return Ok(s);
            }
            count += 1;
            if prev.is_none() && more(count) {
                // BT.CPP yields after each cycle and asks to be woken up at once.
                self.counter[i] = count;
                self.wake_up = true;
                return Ok(Status::Running);
            }
        }
        self.counter[i] = 0;
        Ok(if again == Status::Success {
            Status::Success
        } else {
            Status::Failure
        })
    }
}

//! Nav2's own controls and its rate decorator, ticked as Nav2 (nav2_behavior_tree's
//! plugins) does, so that its shipped navigators run in a dry run: `PipelineSequence`,
//! `RecoveryNode`, `RoundRobin` and `RateController` (against the executor's clock of one
//! tick per [`MSEC_PER_TICK`] ms). Other custom nodes cannot be ticked: their semantics are
//! the robot's code. docs/interop.md, "Nav2's nodes".

use super::*;
use crate::format::xml::MSEC_PER_TICK;
use crate::tree::{Custom, CustomCategory};

/// A Nav2 node the executor knows, with its ports read.
#[derive(Debug, Clone, Copy)]
pub(super) enum Nav2 {
    Pipeline,
    Recovery { retries: i64 },
    RoundRobin { wrap_around: bool },
    Rate { period_s: f64 },
}

impl Nav2 {
    /// The Nav2 node `c` is, or why it cannot be ticked.
    pub(super) fn of(c: &Custom) -> Result<Nav2, String> {
        let port = |name: &str| c.port(name).map(str::trim);
        let literal = |name: &str, v: &str| match v.starts_with('{') {
            true => Err(format!(
                "{name}=\"{v}\" of <{}> is a blackboard entry: only a literal value can be ticked",
                c.model_id
            )),
            false => Ok(()),
        };
        let node = match (c.model_id.as_str(), c.category) {
            ("PipelineSequence", CustomCategory::Control) => Nav2::Pipeline,
            ("RecoveryNode", CustomCategory::Control) => {
                let retries = match port("number_of_retries") {
                    None => 1,
                    Some(v) => {
                        literal("number_of_retries", v)?;
                        v.parse::<i64>().map_err(|_| {
                            format!("number_of_retries=\"{v}\" of <RecoveryNode> is not an integer")
                        })?
                    }
                };
                Nav2::Recovery { retries }
            }
            ("RoundRobin", CustomCategory::Control) => {
                let wrap_around = match port("wrap_around") {
                    None | Some("false" | "0") => false,
                    Some("true" | "1") => true,
                    Some(v) => {
                        literal("wrap_around", v)?;
                        return Err(format!(
                            "wrap_around=\"{v}\" of <RoundRobin> is not true or false"
                        ));
                    }
                };
                Nav2::RoundRobin { wrap_around }
            }
            ("RateController", CustomCategory::Decorator) => {
                let hz = match port("hz") {
                    None => 1.0,
                    Some(v) => {
                        literal("hz", v)?;
                        v.parse::<f64>()
                            .ok()
                            .filter(|h| h.is_finite() && *h > 0.0)
                            .ok_or_else(|| {
                                format!("hz=\"{v}\" of <RateController> is not a positive number")
                            })?
                    }
                };
                Nav2::Rate { period_s: 1.0 / hz }
            }
            (id, _) => {
                return Err(format!(
                    "custom {} <{id}> cannot be ticked: betr knows the semantics of \
                     BT.CPP's built-ins and of Nav2's PipelineSequence, RecoveryNode, \
                     RoundRobin and RateController only",
                    c.category.element().to_lowercase()
                ));
            }
        };
        Ok(node)
    }
}

impl Executor {
    pub(super) fn nav2(
        &mut self,
        i: usize,
        w: &mut dyn World,
        n: Nav2,
    ) -> Result<Status, CoreError> {
        match n {
            Nav2::Pipeline => self.pipeline(i, w),
            Nav2::Recovery { retries } => self.recovery(i, w, retries),
            Nav2::RoundRobin { wrap_around } => self.round_robin(i, w, wrap_around),
            Nav2::Rate { period_s } => self.rate(i, w, period_s),
        }
    }

    /// Ticks every child in order each tick; a running child before the last one ticked
    /// does not stop it, a running child at or after it does.
    fn pipeline(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        let n = self.child_count(i);
        let mut skipped = 0;
        for k in 0..n {
            match self.tick_node(self.child(i, k), w)? {
                Status::Failure => {
                    self.reset_children(i, w)?;
                    self.counter[i] = 0;
                    return Ok(Status::Failure);
                }
                Status::Skipped => skipped += 1,
                Status::Running if k as i64 >= self.counter[i] => {
                    self.counter[i] = k as i64;
                    return Ok(Status::Running);
                }
                _ => {}
            }
        }
        self.reset_children(i, w)?;
        self.counter[i] = 0;
        Ok(if skipped == n {
            Status::Skipped
        } else {
            Status::Success
        })
    }

    /// Two children: the first, and when it fails the second (the recovery) before the
    /// first again, up to `retries` recoveries. The counter packs the current child and the
    /// recoveries done.
    fn recovery(&mut self, i: usize, w: &mut dyn World, retries: i64) -> Result<Status, CoreError> {
        let (mut current, mut done) = (self.counter[i] % 2, self.counter[i] / 2);
        let halt = |e: &mut Executor, w: &mut dyn World| -> Result<(), CoreError> {
            e.reset_children(i, w)?;
            e.counter[i] = 0;
            Ok(())
        };
        while done <= retries {
            let c = self.child(i, current as usize);
            let s = self.tick_node(c, w)?;
            match (current, s) {
                (_, Status::Running) => {
                    self.counter[i] = current + 2 * done;
                    return Ok(Status::Running);
                }
                (0, Status::Skipped) => {
                    halt(self, w)?;
                    return Ok(Status::Skipped);
                }
                (0, Status::Success) => {
                    halt(self, w)?;
                    return Ok(Status::Success);
                }
                (0, _) if done < retries => {
                    self.reset_child(c, w)?;
                    current = 1;
                }
                (0, _) | (_, Status::Failure) => {
                    halt(self, w)?;
                    return Ok(Status::Failure);
                }
                (_, Status::Skipped) => {
                    // A skipped recovery is no recovery: Failure, and it does not count.
                    self.reset_child(c, w)?;
                    self.counter[i] = 2 * done;
                    return Ok(Status::Failure);
                }
                (_, _) => {
                    self.reset_child(c, w)?;
                    done += 1;
                    current = 0;
                }
            }
        }
        halt(self, w)?;
        Ok(Status::Failure)
    }

    /// Ticks one child at a time, moving on after each completion and keeping its place
    /// across ticks: Success at the first child that succeeds, Failure once every child
    /// failed since the last success (or, without `wrap_around`, at the end of the list).
    /// The counter packs the place and the failures counted.
    fn round_robin(
        &mut self,
        i: usize,
        w: &mut dyn World,
        wrap: bool,
    ) -> Result<Status, CoreError> {
        let n = self.child_count(i) as i64;
        let (mut current, mut failed) = (self.counter[i] % n, self.counter[i] / n);
        let mut skipped = 0;
        let mut at_end = false;
        while failed + skipped < n {
            let s = self.tick_node(self.child(i, current as usize), w)?;
            if s != Status::Running {
                current += 1;
                if current == n {
                    if wrap {
                        current = 0;
                    } else {
                        match s {
                            Status::Skipped => skipped += 1,
                            Status::Failure => failed += 1,
                            _ => {}
                        }
                        at_end = true;
                    }
                }
            }
            if at_end {
                break;
            }
            match s {
                Status::Success => {
                    self.reset_children(i, w)?;
                    self.counter[i] = current;
                    return Ok(Status::Success);
                }
                Status::Failure => failed += 1,
                Status::Skipped => skipped += 1,
                _ => {
                    self.counter[i] = current + n * failed;
                    return Ok(Status::Running);
                }
            }
        }
        self.reset_children(i, w)?;
        self.counter[i] = 0;
        Ok(if skipped == n {
            Status::Skipped
        } else {
            Status::Failure
        })
    }

    /// Ticks its child when it starts, while the child runs, and once a period has passed
    /// since it started or its child last succeeded; Running in between. The counter
    /// holds the tick the period started at.
    fn rate(&mut self, i: usize, w: &mut dyn World, period_s: f64) -> Result<Status, CoreError> {
        let now = self.report.tick as i64;
        let c = self.child(i, 0);
        let starting = !matches!(
            self.state[i],
            Some(Status::Running | Status::Success | Status::Failure)
        );
        if starting {
            self.counter[i] = now;
        }
        let elapsed = (now - self.counter[i]) as f64 * f64::from(MSEC_PER_TICK) / 1000.0;
        if starting || self.state[c] == Some(Status::Running) || elapsed >= period_s {
            let s = self.tick_node(c, w)?;
            if s == Status::Success {
                self.counter[i] = now;
            }
            return Ok(s);
        }
        Ok(Status::Running)
    }
}

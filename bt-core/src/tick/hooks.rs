//! Pre- and post-conditions (`_skipIf`, `_onSuccess`, ...) as BT.CPP's `executeTick` and
//! `haltNode` run them (docs/scripts.md has the order).

use super::Executor;
use crate::blackboard::Value;
use crate::error::CoreError;
use crate::script::{Script, truth};
use crate::status::Status;
use crate::tree::{Hook, Node};
use crate::world::World;

/// One node's hook scripts, parsed, by [`Hook::index`].
#[derive(Debug)]
pub(super) struct HookScripts([Option<Script>; 8]);

impl HookScripts {
    /// The node's hooks, parsed; `None` when one does not parse (validation says which).
    pub(super) fn parse(n: &Node) -> Option<HookScripts> {
        let mut scripts: [Option<Script>; 8] = Default::default();
        for (hook, code) in n.hooks() {
            scripts[hook.index()] = Some(Script::parse(code).ok()?);
        }
        Some(HookScripts(scripts))
    }
}

impl Executor {
    /// Runs hook `hook` of node `i`, if it has one; its value.
    fn run_hook(&mut self, i: usize, hook: Hook) -> Result<Option<Value>, CoreError> {
        let f = self.node(i);
        let Some(hooks) = self.compiled.hooks.get(f.hooks as usize) else {
            return Ok(None);
        };
        let Some(script) = &hooks.0[hook.index()] else {
            return Ok(None);
        };
        let fail = |message: String| CoreError::Leaf {
            node: f.id.to_string(),
            behavior: hook.attribute().to_string(),
            message,
        };
        let compiled = &self.compiled;
        let key = |k: &str| super::scope::stored_key(&compiled.scopes, f.scope, k);
        let value = script
            .run_scoped(&mut self.blackboard, &Default::default(), &key)
            .map_err(|e| fail(e.to_string()))?;
        Ok(Some(value))
    }

    /// Hook `hook` of node `i` read as a boolean, as BT.CPP casts it; `None` without one.
    fn hook_holds(&mut self, i: usize, hook: Hook) -> Result<Option<bool>, CoreError> {
        let Some(value) = self.run_hook(i, hook)? else {
            return Ok(None);
        };
        match truth(&value) {
            Some(b) => Ok(Some(b)),
            None => Err(CoreError::Leaf {
                node: self.node(i).id.to_string(),
                behavior: hook.attribute().to_string(),
                message: format!("the value {value} is not true or false"),
            }),
        }
    }

    /// BT.CPP's `checkPreConditions`: from IDLE, `_failureIf`, `_successIf`, `_skipIf` (when
    /// true) and `_while` (when false) decide the status without a tick, checked in that
    /// order; while running, a false `_while` halts the node and skips it. `None`: tick it.
    pub(super) fn pre_conditions(
        &mut self,
        i: usize,
        w: &mut dyn World,
    ) -> Result<Option<Status>, CoreError> {
        match self.state[i] {
            None => {
                for (hook, when_true) in [
                    (Hook::FailureIf, Status::Failure),
                    (Hook::SuccessIf, Status::Success),
                    (Hook::SkipIf, Status::Skipped),
                ] {
                    if self.hook_holds(i, hook)? == Some(true) {
                        return Ok(Some(when_true));
                    }
                }
                if self.hook_holds(i, Hook::While)? == Some(false) {
                    return Ok(Some(Status::Skipped));
                }
                Ok(None)
            }
            Some(Status::Running) => {
                if self.hook_holds(i, Hook::While)? == Some(false) {
                    self.halt_node(i, w)?;
                    return Ok(Some(Status::Skipped));
                }
                Ok(None)
            }
            Some(_) => Ok(None),
        }
    }

    /// BT.CPP's `checkPostConditions`: `_onSuccess` or `_onFailure`, then `_post`.
    pub(super) fn post_conditions(&mut self, i: usize, s: Status) -> Result<(), CoreError> {
        let first = if s == Status::Success {
            Hook::OnSuccess
        } else {
            Hook::OnFailure
        };
        self.run_hook(i, first)?;
        self.run_hook(i, Hook::Post)?;
        Ok(())
    }

    /// The `_onHalted` script of node `i`, after it was halted.
    pub(super) fn on_halted(&mut self, i: usize) -> Result<(), CoreError> {
        self.run_hook(i, Hook::OnHalted).map(|_| ())
    }
}

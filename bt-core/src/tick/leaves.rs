//! Leaves ticked against the [`World`]: conditions and actions (with an action's library
//! postconditions checked first), and the calls a world answers with a script over the
//! blackboard ([`World::answer_script`]).

use super::*;

impl Executor {
    /// A condition leaf: the world's check (or its answering script), then its outputs.
    pub(super) fn condition(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let id = self.node(i).id;
        if let Some(s) = self.answered(i, w, Call::Check)? {
            return Ok(s);
        }
        let leaf = self.resolved(i)?;
        let ok = w.check(id, &leaf).map_err(|e| leaf_error(id, &leaf, e))?;
        let values = self.outputs_of(i, w, &leaf);
        self.write_outputs(i, values)?;
        Ok(if ok { Status::Success } else { Status::Failure })
    }

    pub(super) fn action(&mut self, i: usize, w: &mut dyn World) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let prev = self.state[i];
        if let Some(done) = prev.filter(|s| s.is_completed()) {
            // BT.CPP's StatefulActionNode returns a completed status that nobody reset.
            return Ok(done);
        }
        let call = if prev == Some(Status::Running) {
            Call::Resume
        } else {
            Call::Start
        };
        if let Some(s) = self.answered(i, w, call)? {
            return Ok(s);
        }
        let f = self.node(i);
        let compiled = Arc::clone(&self.compiled);
        let leaf = self.resolved(i)?;
        let post = match &compiled.bound[f.leaf as usize] {
            Some(bound) => Cow::Owned(bound.postconditions(&leaf)),
            None => Cow::Borrowed(&compiled.post[f.leaf as usize]),
        };
        let leaf = &*leaf;
        if !post.is_empty() {
            let mut all = true;
            for (cond, negated) in post.iter() {
                let holds = w.check(f.id, cond).map_err(|e| leaf_error(f.id, cond, e))?;
                if holds == *negated {
                    all = false;
                    break;
                }
            }
            if all {
                if prev == Some(Status::Running) {
                    w.halt(f.id, leaf);
                    self.report.halted.push(i);
                }
                return Ok(Status::Success);
            }
        }
        let out = if call == Call::Resume {
            w.resume(f.id, leaf)
        } else {
            w.start(f.id, leaf)
        };
        let out = out.map_err(|e| leaf_error(f.id, leaf, e))?;
        let values = self.outputs_of(i, w, leaf);
        self.write_outputs(i, values)?;
        Ok(match out {
            ActionOutcome::Running => {
                self.report.running_action = Some(i);
                Status::Running
            }
            ActionOutcome::Success => Status::Success,
            ActionOutcome::Failure(message) => {
                self.report.failures.push(ActionFailure {
                    index: i,
                    id: f.id,
                    message,
                });
                Status::Failure
            }
        })
    }

    /// The status of leaf `i` when the world answers this call with a script
    /// ([`World::answer_script`]), run in the leaf's scope: `true` / `false` are Success /
    /// Failure, a status's name is that status (a condition cannot be Running). Then the
    /// leaf's outputs are written as after any call.
    pub(super) fn answered(
        &mut self,
        i: usize,
        w: &mut dyn World,
        call: Call,
    ) -> Result<Option<Status>, CoreError> {
        let f = self.node(i);
        let script = {
            let leaf = self
                .compiled
                .leaves
                .get(f.leaf as usize)
                .ok_or_else(|| internal(i))?;
            w.answer_script(f.id, leaf, call)
        };
        let Some(script) = script else {
            return Ok(None);
        };
        let compiled = Arc::clone(&self.compiled);
        let leaf = &compiled.leaves[f.leaf as usize];
        let error = |message: String| CoreError::Leaf {
            node: f.id.to_string(),
            behavior: leaf.behavior.clone(),
            message,
        };
        let fail = |what: String| {
            let answers = if call == Call::Check {
                "true or false"
            } else {
                "true, false or 'SUCCESS' / 'FAILURE' / 'RUNNING'"
            };
            error(format!("its answering script gave {what}, not {answers}"))
        };
        let key = |k: &str| scope::stored_key(&compiled.scopes, f.scope, k);
        let value = script
            .run_scoped(&mut self.blackboard, &Default::default(), &key)
            .map_err(|e| error(format!("its answering script failed: {e}")))?;
        let named = match &value {
            crate::blackboard::Value::Str(s) => s.as_str(),
            _ => "",
        };
        let status = match (named, crate::script::truth(&value)) {
            ("SUCCESS", _) | (_, Some(true)) => Status::Success,
            ("FAILURE", _) | (_, Some(false)) => Status::Failure,
            ("RUNNING", _) if call != Call::Check => Status::Running,
            (s, _) if !s.is_empty() => return Err(fail(format!("the value {s:?}"))),
            _ => return Err(fail(format!("the value {value}"))),
        };
        let values = self.outputs_of(i, w, leaf);
        self.write_outputs(i, values)?;
        match status {
            Status::Running => self.report.running_action = Some(i),
            Status::Failure if call != Call::Check => self.report.failures.push(ActionFailure {
                index: i,
                id: f.id,
                message: "its answering script gave FAILURE".into(),
            }),
            _ => {}
        }
        Ok(Some(status))
    }
}

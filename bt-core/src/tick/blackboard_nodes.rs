//! BT.CPP's built-ins that work on the blackboard's text, ticked as BT.CPP 4.8 does:
//! `SetBlackboard`, `UnsetBlackboard`, `Switch2`..`Switch6` (a value matched as a string,
//! an integer or a number, as its `CheckStringEquality`) and `Precondition`.

use super::scope::{braced, own_key, stored_key};
use super::*;
use crate::blackboard::Value;
use crate::tree::Custom;

/// The executor's kind of one of BT.CPP's text-port custom nodes, `None` for any other.
pub(super) fn builtin_kind(
    c: &Custom,
    children: usize,
    texts: &mut Vec<Vec<String>>,
    scripts: &mut Vec<Script>,
) -> Option<Result<Kind, String>> {
    let port = |name: &str| c.port(name).map(str::to_string);
    if let Some(n) = c
        .model_id
        .strip_prefix("Switch")
        .and_then(|n| n.parse::<usize>().ok())
    {
        if !(2..=6).contains(&n) {
            return None;
        }
        if children != n + 1 {
            return Some(Err(format!(
                "<Switch{n}> has {children} children, needs {} (the cases and a default)",
                n + 1
            )));
        }
        let mut ports = vec![port("variable").unwrap_or_default()];
        ports.extend((1..=n).map(|k| port(&format!("case_{k}")).unwrap_or_default()));
        texts.push(ports);
        return Some(Ok(Kind::Switch(texts.len() as u32 - 1)));
    }
    if c.model_id == "Delay" {
        let text = port("delay_msec").unwrap_or_default();
        return Some(match text.trim().parse::<u32>() {
            Ok(ms) => Ok(Kind::Delay(ms)),
            Err(_) => Err(format!(
                "delay_msec=\"{text}\" of <Delay> is not a literal number of milliseconds"
            )),
        });
    }
    if c.model_id != "Precondition" {
        return None;
    }
    let Some(code) = port("if") else {
        return Some(Err("<Precondition> needs its script in the port if".into()));
    };
    let otherwise = match status_port(c, "else", Status::Failure) {
        Ok(s) => s,
        Err(e) => return Some(Err(e)),
    };
    Some(match Script::parse(&code) {
        Ok(s) => {
            scripts.push(s);
            Ok(Kind::Precondition(scripts.len() as u32 - 1, otherwise))
        }
        Err(e) => Err(format!("if=\"{code}\" of <Precondition>: {e}")),
    })
}

/// The status a custom node's port `name` names (BT.CPP's `convertFromString<NodeStatus>`),
/// `default` when it is not set.
pub(super) fn status_port(c: &Custom, name: &str, default: Status) -> Result<Status, String> {
    Ok(match c.port(name).map(str::trim) {
        None => default,
        Some("SUCCESS") => Status::Success,
        Some("FAILURE") => Status::Failure,
        Some("RUNNING") => Status::Running,
        Some("SKIPPED") => Status::Skipped,
        Some(v) => {
            return Err(format!(
                "{name}=\"{v}\" of <{}> is not a status",
                c.model_id
            ));
        }
    })
}

/// The first integer of `s` (`-` allowed, as `std::from_chars`), and the first number.
pub(super) fn int_prefix(s: &str) -> Option<i64> {
    let digits = s.strip_prefix('-').unwrap_or(s);
    let n = digits.len()
        - digits
            .trim_start_matches(|c: char| c.is_ascii_digit())
            .len();
    let end = n + (s.len() - digits.len());
    (n > 0).then(|| s[..end].parse().ok()).flatten()
}

fn real_prefix(s: &str) -> Option<f64> {
    (1..=s.len())
        .rev()
        .filter(|&k| s.is_char_boundary(k))
        .find_map(|k| {
            s[..k]
                .parse::<f64>()
                .ok()
                .filter(|_| !s[..k].starts_with('+'))
        })
}

/// BT.CPP's `CheckStringEquality` (without enums).
fn same_text(a: &str, b: &str) -> bool {
    a == b
        || matches!((int_prefix(a), int_prefix(b)), (Some(x), Some(y)) if x == y)
        || matches!((real_prefix(a), real_prefix(b)), (Some(x), Some(y)) if (x - y).abs() <= f64::from(f32::EPSILON))
}

impl Executor {
    /// A port's text: a literal, or the entry `{key}` names as text (`None` when missing).
    fn port_text(&self, i: usize, text: &str) -> Option<String> {
        match braced(text) {
            Some(key) => {
                let key = stored_key(&self.compiled.scopes, self.node(i).scope, key);
                self.blackboard.get(&key).map(Value::to_string)
            }
            None => Some(text.to_string()),
        }
    }

    pub(super) fn text_param(&self, i: usize, name: &str) -> Result<String, CoreError> {
        let leaf = self.leaf_of(i)?;
        // A port written `{key}` was read as a binding: its text is the key in braces.
        if let Some(key) = leaf.bindings.get(name) {
            return Ok(format!("{{{key}}}"));
        }
        match leaf.params.get(name) {
            Some(crate::value::ParamValue::Text(t)) => Ok(t.clone()),
            _ => Err(self.refused_at(i, &format!("missing port [{name}]"))),
        }
    }

    fn refused_at(&self, i: usize, message: &str) -> CoreError {
        CoreError::Leaf {
            node: self.node(i).id.to_string(),
            behavior: self
                .leaf_of(i)
                .map_or_else(|_| String::new(), |l| l.behavior.clone()),
            message: message.to_string(),
        }
    }

    /// Writes `value` (a literal, or a copy of the entry `{key}`) into `output_key`; a
    /// literal given to a number entry is read as a number of its type.
    pub(super) fn set_blackboard(&mut self, i: usize) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let scope = self.node(i).scope;
        let output = self.text_param(i, "output_key")?;
        let output = self
            .port_text(i, &output)
            .ok_or_else(|| self.refused_at(i, "missing port [output_key]"))?;
        let dst = stored_key(&self.compiled.scopes, scope, &output);
        let value = self.text_param(i, "value")?;
        let out = match braced(&value) {
            Some(src) => {
                let src = stored_key(&self.compiled.scopes, scope, src);
                self.blackboard
                    .get(&src)
                    .cloned()
                    .ok_or_else(|| self.refused_at(i, "Can't find the port referred by [value]"))?
            }
            None => Value::Str(value),
        };
        let out = match (self.blackboard.get(&dst), out) {
            (None, v) => v,
            (Some(Value::Int(_)), Value::Str(s)) => Value::Int(s.trim().parse().map_err(|_| {
                self.refused_at(i, &format!("Can't convert string [{s}] to an integer"))
            })?),
            (Some(Value::Double(_)), Value::Str(s)) => {
                Value::Double(s.trim().parse().map_err(|_| {
                    self.refused_at(i, &format!("Can't convert string [{s}] to a double"))
                })?)
            }
            (Some(old), v) => v.converted_like(old).map_err(|m| self.refused_at(i, &m))?,
        };
        self.blackboard.set(&dst, out);
        Ok(Status::Success)
    }

    /// Removes `key` from the node's own scope (an entry of a parent stays).
    pub(super) fn unset_blackboard(&mut self, i: usize) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let key = self.text_param(i, "key")?;
        let key = self
            .port_text(i, &key)
            .ok_or_else(|| self.refused_at(i, "missing input port [key]"))?;
        if let Some(own) = own_key(&self.compiled.scopes, self.node(i).scope, &key) {
            self.blackboard.remove(&own);
        }
        Ok(Status::Success)
    }

    /// Ticks the child of the first case equal to the variable (else the last child),
    /// halting the one that ran before if the case changed. `counter` holds the running
    /// child plus one.
    pub(super) fn switch(
        &mut self,
        i: usize,
        w: &mut dyn World,
        ports: u32,
    ) -> Result<Status, CoreError> {
        let texts = &self.compiled.texts[ports as usize];
        let cases = texts.len() - 1;
        let mut matched = cases;
        if let Some(variable) = self.port_text(i, &texts[0]) {
            for (k, case) in texts[1..].iter().enumerate() {
                if self
                    .port_text(i, case)
                    .is_some_and(|v| same_text(&variable, &v))
                {
                    matched = k;
                    break;
                }
            }
        }
        let running = self.counter[i] - 1;
        if running >= 0 && running as usize != matched {
            self.reset_child(self.child(i, running as usize), w)?;
        }
        let s = self.tick_node(self.child(i, matched), w)?;
        match s {
            Status::Skipped => self.counter[i] = 0,
            Status::Running => self.counter[i] = matched as i64 + 1,
            _ => {
                self.reset_children(i, w)?;
                self.counter[i] = 0;
            }
        }
        Ok(s)
    }

    /// Milliseconds of the executor's clock (a tick is `format::xml::MSEC_PER_TICK` ms) since the
    /// tick `counter[i] - 1`.
    fn elapsed_ms(&self, i: usize) -> u64 {
        let start = (self.counter[i] - 1).max(0) as u64;
        self.report.tick.saturating_sub(start) * u64::from(crate::format::xml::MSEC_PER_TICK)
    }

    /// `Delay`: Running from its start until `ms` passed, then its child's status until
    /// that completes. `counter` holds the start tick plus one.
    pub(super) fn delay(
        &mut self,
        i: usize,
        w: &mut dyn World,
        ms: u32,
    ) -> Result<Status, CoreError> {
        if self.counter[i] == 0 {
            self.counter[i] = self.report.tick as i64 + 1;
        }
        if self.elapsed_ms(i) < u64::from(ms) {
            return Ok(Status::Running);
        }
        let c = self.child(i, 0);
        let s = self.tick_node(c, w)?;
        if s.is_completed() {
            self.counter[i] = 0;
            self.reset_child(c, w)?;
        }
        Ok(s)
    }

    /// `Sleep`: Running until `msec` passed since it started, then Success.
    pub(super) fn sleep(&mut self, i: usize) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let text = self.text_param(i, "msec")?;
        let ms: u64 = self
            .port_text(i, &text)
            .and_then(|t| t.trim().parse().ok())
            .ok_or_else(|| {
                self.refused_at(i, &format!("msec={text:?} is not a number of milliseconds"))
            })?;
        if self.state[i] != Some(Status::Running) {
            if ms == 0 {
                return Ok(Status::Success);
            }
            self.counter[i] = self.report.tick as i64 + 1;
        }
        if self.elapsed_ms(i) >= ms {
            self.counter[i] = 0;
            return Ok(Status::Success);
        }
        Ok(Status::Running)
    }

    /// Ticks its child while it runs if the script held when it started; else returns
    /// `otherwise`. `counter` is 1 while the child runs.
    pub(super) fn precondition(
        &mut self,
        i: usize,
        w: &mut dyn World,
        script: u32,
        otherwise: Status,
    ) -> Result<Status, CoreError> {
        if self.counter[i] == 0 {
            let compiled = Arc::clone(&self.compiled);
            let scope = self.node(i).scope;
            let key = |k: &str| stored_key(&compiled.scopes, scope, k);
            let value = compiled.custom_scripts[script as usize]
                .run_scoped(&mut self.blackboard, &Default::default(), &key)
                .map_err(|e| self.refused_at(i, &format!("if: {e}")))?;
            let holds = crate::script::truth(&value).ok_or_else(|| {
                self.refused_at(i, &format!("if: the value {value} is not true or false"))
            })?;
            if !holds {
                return Ok(otherwise);
            }
            self.counter[i] = 1;
        }
        let c = self.child(i, 0);
        let s = self.tick_node(c, w)?;
        if s.is_completed() {
            self.reset_child(c, w)?;
            self.counter[i] = 0;
        }
        Ok(s)
    }
}

//! BT.CPP's queue loops and update checks, ticked as BT.CPP 4.8 does: `LoopInt`,
//! `LoopDouble`, `LoopString` and `LoopBool` (a decorator that pops one item of its queue
//! into `value` and ticks its child once per item, one item a tick), and
//! `SkipUnlessUpdated`, `WaitValueUpdate` (decorators) and `WasEntryUpdated` (a leaf) that
//! look at how often an entry was written since they last looked
//! ([`crate::blackboard::Blackboard::writes`]).
//!
//! A queue is either literal (`queue="1;2;3"`, read when the executor is built) or an entry
//! (`queue="{q}"`). BT.CPP keeps the latter as a typed deque that a text written into it
//! (`q := '1;2;3'`) is parsed into; betr's blackboard keeps the text and pops its first item
//! in place, which ticks the same (docs/interop.md, "Loops and updates").

use super::blackboard_nodes::{int_prefix, status_port};
use super::scope::{braced, stored_key};
use super::*;
use crate::blackboard::Value;
use crate::tree::Custom;

/// The items of a loop's queue.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Item {
    Int,
    Double,
    Str,
    Bool,
}

impl Item {
    fn of(model_id: &str) -> Option<Item> {
        Some(match model_id {
            "LoopInt" => Item::Int,
            "LoopDouble" => Item::Double,
            "LoopString" => Item::Str,
            "LoopBool" => Item::Bool,
            _ => return None,
        })
    }

    /// One item of a queue's text, as BT.CPP's `convertFromString` of the item type reads it.
    fn parse(self, text: &str) -> Result<Value, String> {
        match self {
            Item::Str => Ok(Value::Str(text.to_string())),
            Item::Int => int_prefix(text)
                .filter(|i| i32::try_from(*i).is_ok())
                .map(Value::Int)
                .ok_or_else(|| format!("[{text}] is not an integer")),
            Item::Double => stod(text)
                .map(Value::Double)
                .ok_or_else(|| format!("[{text}] is not a number")),
            Item::Bool => crate::format::xml::btcpp_bool(text)
                .map(|b| Value::Int(i64::from(b)))
                .ok_or_else(|| format!("[{text}] is not true or false")),
        }
    }

    /// A queue's text split at `;` (a trailing `;` adds no empty item), each item parsed.
    fn queue(self, text: &str) -> Result<Vec<Value>, String> {
        split(text).map(|part| self.parse(part)).collect()
    }
}

/// BT.CPP's `splitString(text, ';')`.
fn split(text: &str) -> impl Iterator<Item = &str> {
    let body = text.strip_suffix(';').unwrap_or(text);
    body.split(';').filter(move |_| !text.is_empty())
}

/// `std::stod`: leading blanks skipped, the longest prefix that is a number.
fn stod(text: &str) -> Option<f64> {
    let s = text.trim_start();
    (1..=s.len())
        .rev()
        .filter(|&k| s.is_char_boundary(k))
        .find_map(|k| s[..k].parse::<f64>().ok())
}

/// A loop as the executor runs it.
#[derive(Debug)]
pub(super) struct LoopSpec {
    item: Item,
    /// The literal queue; `None` when `queue` names an entry.
    literal: Option<Vec<Value>>,
    /// The entry `queue="{key}"` names.
    key: String,
    /// The entry `value="{key}"` names, if any.
    value: Option<String>,
    if_empty: Status,
}

/// The executor's kind of a loop or an update decorator, `None` for any other custom node.
pub(super) fn loop_kind(
    c: &Custom,
    loops: &mut Vec<LoopSpec>,
    texts: &mut Vec<Vec<String>>,
) -> Option<Result<Kind, String>> {
    if let Some(status) = match c.model_id.as_str() {
        "SkipUnlessUpdated" => Some(Status::Skipped),
        "WaitValueUpdate" => Some(Status::Running),
        _ => None,
    } {
        return Some(match c.port("entry").filter(|e| !e.is_empty()) {
            Some(entry) => {
                texts.push(vec![entry.to_string()]);
                Ok(Kind::Updated(status, texts.len() as u32 - 1))
            }
            None => Err(format!("<{}> needs the port entry", c.model_id)),
        });
    }
    let item = Item::of(&c.model_id)?;
    let queue = c.port("queue").unwrap_or_default();
    let (literal, key) = match braced(queue) {
        Some(key) => (None, key.to_string()),
        None => match item.queue(queue) {
            Ok(q) => (Some(q), String::new()),
            Err(e) => {
                return Some(Err(format!(
                    "queue=\"{queue}\" of <{}>: item {e}",
                    c.model_id
                )));
            }
        },
    };
    let if_empty = match status_port(c, "if_empty", Status::Success) {
        Ok(s) => s,
        Err(e) => return Some(Err(e)),
    };
    let value = c.port("value").and_then(braced).map(str::to_string);
    loops.push(LoopSpec {
        item,
        literal,
        key,
        value,
        if_empty,
    });
    Some(Ok(Kind::Loop(loops.len() as u32 - 1)))
}

/// `counter` of an update decorator: the write count it last saw, times two, plus one
/// while its child runs.
const CHILD_RUNNING: i64 = 1;

impl Executor {
    /// The entry an update node names in its `entry` port (`{key}` or a bare key).
    fn entry_key(&self, i: usize, text: &str) -> String {
        let key = braced(text).unwrap_or(text.trim());
        stored_key(&self.compiled.scopes, self.node(i).scope, key)
    }

    /// Whether entry `key` was written since node `i` last looked (BT.CPP compares
    /// sequence ids: a new entry counts as updated); remembers what it saw. `counter`
    /// keeps the count in its upper bits.
    fn was_updated(&mut self, i: usize, key: &str) -> bool {
        let Some(now) = self.blackboard.writes(key) else {
            return false;
        };
        let seen = (self.counter[i] >> 1) as u64;
        self.counter[i] = ((now as i64) << 1) | (self.counter[i] & CHILD_RUNNING);
        now != seen
    }

    /// The `WasEntryUpdated` leaf.
    pub(super) fn was_entry_updated(&mut self, i: usize) -> Result<Status, CoreError> {
        self.report.ticked.push(i);
        let text = self.text_param(i, "entry")?;
        let key = self.entry_key(i, &text);
        Ok(if self.was_updated(i, &key) {
            Status::Success
        } else {
            Status::Failure
        })
    }

    /// `SkipUnlessUpdated` / `WaitValueUpdate`: a running child goes on; else the child is
    /// ticked only if the entry was written since the last look, `otherwise` returned if not.
    pub(super) fn updated(
        &mut self,
        i: usize,
        w: &mut dyn World,
        otherwise: Status,
        entry: u32,
    ) -> Result<Status, CoreError> {
        let c = self.child(i, 0);
        if self.counter[i] & CHILD_RUNNING == 0 {
            let key = self.entry_key(i, &Arc::clone(&self.compiled).texts[entry as usize][0]);
            if !self.was_updated(i, &key) {
                return Ok(otherwise);
            }
        }
        let s = self.tick_node(c, w)?;
        self.counter[i] = (self.counter[i] & !CHILD_RUNNING) | i64::from(s == Status::Running);
        Ok(s)
    }

    /// A loop: while its child is not running, pops the next item into `value`; with no
    /// item left returns `if_empty`; else ticks the child and returns Failure if it failed,
    /// Running otherwise. `counter` is 1 while the child runs.
    pub(super) fn queue_loop(
        &mut self,
        i: usize,
        w: &mut dyn World,
        slot: u32,
    ) -> Result<Status, CoreError> {
        let compiled = Arc::clone(&self.compiled);
        let spec = &compiled.loops[slot as usize];
        let slot = slot as usize;
        if self.state[i].is_none() {
            self.counter[i] = 0;
            if let Some(q) = &spec.literal {
                self.queues[slot] = q.clone();
            }
        }
        let running = self.counter[i] == 1;
        let mut popped = None;
        if !running {
            popped = match &spec.literal {
                Some(_) => (!self.queues[slot].is_empty()).then(|| self.queues[slot].remove(0)),
                None => self.pop_entry(i, spec)?,
            };
        }
        if let (Some(v), Some(key)) = (&popped, &spec.value) {
            let key = stored_key(&compiled.scopes, self.node(i).scope, key);
            let v = match self.blackboard.get(&key) {
                // A text entry takes the item's type (BT.CPP's entries set from text are
                // not typed yet).
                None | Some(Value::Str(_)) => v.clone(),
                Some(old) => v
                    .clone()
                    .converted_like(old)
                    .map_err(|m| self.refused(i, &format!("value=\"{{{key}}}\": {m}")))?,
            };
            self.blackboard.set(&key, v);
        }
        if popped.is_none() && !running {
            return Ok(spec.if_empty);
        }
        let c = self.child(i, 0);
        if self.state[i].is_none() {
            self.log(i, Some(Status::Running));
        }
        let s = self.tick_node(c, w)?;
        self.counter[i] = i64::from(s == Status::Running);
        if s.is_completed() {
            self.reset_child(c, w)?;
        }
        Ok(if s == Status::Failure {
            Status::Failure
        } else {
            Status::Running
        })
    }

    /// Pops the first item of the queue entry a loop names, in place.
    fn pop_entry(&mut self, i: usize, spec: &LoopSpec) -> Result<Option<Value>, CoreError> {
        let key = stored_key(&self.compiled.scopes, self.node(i).scope, &spec.key);
        let text = match self.blackboard.get(&key) {
            Some(Value::Str(s)) => s.clone(),
            Some(v) => v.to_string(),
            None => {
                return Err(self.refused(
                    i,
                    &format!("queue=\"{{{}}}\": the entry {key} holds no queue", spec.key),
                ));
            }
        };
        let mut items = split(&text);
        let Some(first) = items.next() else {
            return Ok(None);
        };
        let value = spec
            .item
            .parse(first)
            .map_err(|e| self.refused(i, &format!("queue \"{text}\": item {e}")))?;
        let rest: Vec<&str> = items.collect();
        self.blackboard
            .replace_in_place(&key, Value::Str(rest.join(";")));
        Ok(Some(value))
    }
}

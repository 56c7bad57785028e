//! Groot2's hooks: a breakpoint pauses the run before a node ticks until Groot2 unlocks
//! it (with the status the node then returns, or none to let it tick); a replace hook
//! answers for the node at once (fault injection). As in BT.CPP's `Groot2Publisher`,
//! every hook acts before the tick (position 1 is stored like position 0 but is never
//! found by unlock or remove), a hook fires only while the node's status is not completed,
//! and losing the heartbeat disables every hook (docs/monitor.md).

use super::Shared;
use bt_core::blackboard::Blackboard;
use bt_core::status::Status;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::atomic::Ordering;
use std::sync::{Arc, Condvar, Mutex, MutexGuard, PoisonError};
use std::time::Duration;

/// A hook as Groot2 sends and dumps it (fields in the order BT.CPP's JSON writes them).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct HookSpec {
    desired_status: String,
    enabled: bool,
    /// 0: breakpoint, 1: replace.
    mode: u8,
    once: bool,
    /// 0: before the tick, 1: after it.
    position: u8,
    uid: u16,
}

const BREAKPOINT: u8 = 0;
const BEFORE: u8 = 0;

/// The statuses a hook may be given, as BT.CPP converts their names.
fn status_name(name: &str) -> Result<Option<Status>, String> {
    Ok(Some(match name {
        "IDLE" => return Ok(None),
        "RUNNING" => Status::Running,
        "SUCCESS" => Status::Success,
        "FAILURE" => Status::Failure,
        "SKIPPED" => Status::Skipped,
        other => return Err(format!("not a node status: {other:?}")),
    }))
}

#[derive(Debug)]
struct HookState {
    spec: HookSpec,
    /// Unlocked since the run last stopped here.
    ready: bool,
}

/// One node's hook; the ticking thread waits on it.
#[derive(Debug)]
pub(super) struct Hook {
    state: Mutex<HookState>,
    wakeup: Condvar,
}

impl Hook {
    fn lock(&self) -> MutexGuard<'_, HookState> {
        self.state.lock().unwrap_or_else(PoisonError::into_inner)
    }
}

/// The hooks by node UID.
#[derive(Debug, Default)]
pub(super) struct Hooks(Mutex<BTreeMap<u16, Arc<Hook>>>);

impl Hooks {
    fn map(&self) -> MutexGuard<'_, BTreeMap<u16, Arc<Hook>>> {
        self.0.lock().unwrap_or_else(PoisonError::into_inner)
    }

    fn get(&self, position: u8, uid: u16) -> Option<Arc<Hook>> {
        (position == BEFORE).then(|| self.map().get(&uid).cloned())?
    }

    /// `I`: one hook or an array of them, each updating the node's hook or making one.
    /// Hooks on UIDs the tree does not have are ignored, as BT.CPP does.
    pub(super) fn insert(&self, json: &str, nodes: usize) -> Result<(), String> {
        let value: serde_json::Value =
            serde_json::from_str(json).map_err(|e| format!("hook JSON: {e}"))?;
        let list = match value {
            serde_json::Value::Array(items) => items,
            one => vec![one],
        };
        let mut specs = Vec::with_capacity(list.len());
        for item in list {
            let spec: HookSpec =
                serde_json::from_value(item).map_err(|e| format!("hook JSON: {e}"))?;
            status_name(&spec.desired_status)?;
            specs.push(spec);
        }
        for spec in specs {
            if let Some(hook) = self.get(spec.position, spec.uid) {
                let mut h = hook.lock();
                let was_breakpoint = h.spec.mode == BREAKPOINT;
                h.spec = spec;
                if was_breakpoint && h.spec.mode != BREAKPOINT {
                    h.ready = true;
                    hook.wakeup.notify_all();
                }
            } else if (1..=nodes).contains(&usize::from(spec.uid)) {
                let hook = Arc::new(Hook {
                    state: Mutex::new(HookState { spec, ready: false }),
                    wakeup: Condvar::new(),
                });
                let uid = hook.lock().spec.uid;
                // BT.CPP would leave a run paused on a replaced hook waiting for ever.
                if let Some(old) = self.map().insert(uid, hook) {
                    old.lock().spec.enabled = false;
                    old.wakeup.notify_all();
                }
            }
        }
        Ok(())
    }

    /// `U`: lets a paused run go on; the node returns `desired_status` if it is SUCCESS or
    /// FAILURE and ticks otherwise.
    pub(super) fn unlock(&self, json: &str) -> Result<(), String> {
        #[derive(Deserialize)]
        struct Unlock {
            uid: u16,
            desired_status: String,
            position: u8,
            remove_when_done: bool,
        }
        let u: Unlock = serde_json::from_str(json).map_err(|e| format!("unlock JSON: {e}"))?;
        let hook = self
            .get(u.position, u.uid)
            .ok_or_else(|| "Node ID not found".to_string())?;
        let mut h = hook.lock();
        h.spec.desired_status = match u.desired_status.as_str() {
            "SUCCESS" | "FAILURE" => u.desired_status,
            _ => "SKIPPED".into(),
        };
        h.spec.once |= u.remove_when_done;
        if h.spec.mode == BREAKPOINT {
            h.ready = true;
            hook.wakeup.notify_all();
        }
        Ok(())
    }

    /// `R`: removes a node's hook; a run paused there goes on with the node ticking.
    pub(super) fn remove(&self, json: &str) -> Result<(), String> {
        #[derive(Deserialize)]
        struct Remove {
            uid: u16,
            position: u8,
        }
        let r: Remove = serde_json::from_str(json).map_err(|e| format!("remove JSON: {e}"))?;
        if r.position != BEFORE {
            return Err("Node ID not found".into());
        }
        let hook = self
            .map()
            .remove(&r.uid)
            .ok_or_else(|| "Node ID not found".to_string())?;
        release(&hook);
        Ok(())
    }

    /// `A`: removes every hook.
    pub(super) fn remove_all(&self) {
        let all = std::mem::take(&mut *self.map());
        all.values().for_each(|h| release(h));
    }

    /// `X` and the heartbeat: enables or disables every hook; a disabled breakpoint lets a
    /// paused run go on.
    pub(super) fn enable_all(&self, enabled: bool) {
        for hook in self.map().values() {
            hook.lock().spec.enabled = enabled;
            hook.wakeup.notify_all();
        }
    }

    /// `D`: every hook as JSON.
    pub(super) fn dump(&self) -> String {
        let specs: Vec<HookSpec> = self.map().values().map(|h| h.lock().spec.clone()).collect();
        serde_json::to_string(&specs).unwrap_or_else(|_| "[]".into())
    }
}

/// A removed breakpoint releases a run paused on it.
fn release(hook: &Hook) {
    let mut h = hook.lock();
    if h.spec.mode == BREAKPOINT {
        h.spec.enabled = false;
        hook.wakeup.notify_all();
    }
}

impl Shared {
    /// Node `index` is about to tick: its hook, if enabled, says what it returns. A
    /// breakpoint tells Groot2 (`N` on the PUB socket) and waits to be unlocked.
    pub(super) fn hit(&self, index: usize, blackboard: &Blackboard) -> Option<Status> {
        let uid = u16::try_from(index + 1).ok()?;
        let hook = self.hooks.get(BEFORE, uid)?;
        let mut h = hook.lock();
        if !h.spec.enabled {
            return None;
        }
        self.announce(uid);
        if h.spec.mode == BREAKPOINT {
            // What Groot2 reads while the run is paused is the blackboard of this moment.
            self.snapshot(blackboard);
            while !h.ready && h.spec.enabled && !self.stop.load(Ordering::Relaxed) {
                h = hook
                    .wakeup
                    .wait_timeout(h, Duration::from_millis(50))
                    .unwrap_or_else(PoisonError::into_inner)
                    .0;
            }
            h.ready = false;
            if !h.spec.enabled || self.stop.load(Ordering::Relaxed) {
                return None;
            }
        }
        let (once, desired) = (h.spec.once, status_name(&h.spec.desired_status));
        // The map is locked before a hook everywhere else.
        drop(h);
        if once {
            let mut map = self.hooks.map();
            if map.get(&uid).is_some_and(|mine| Arc::ptr_eq(mine, &hook)) {
                map.remove(&uid);
            }
        }
        desired.ok().flatten()
    }
}

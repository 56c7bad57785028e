//! The dry run behind `cargo run --example tick`: a tree ticked with scripted leaf outcomes
//! instead of a robot, each tick recorded as the root status, the leaf calls in order and
//! the blackboard entries that changed.

use anyhow::Context;
use bt_core::blackboard::Value;
use bt_core::format::xml::MSEC_PER_TICK;
use bt_core::prelude::*;
use bt_core::testing::ScriptedWorld;
use bt_core::tick::Executor;
use bt_monitor::btlog::{BtLog, Recorder};
use bt_monitor::groot::Groot2Publisher;
use serde::Serialize;
use std::collections::BTreeMap;

/// One leaf call of a tick.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Call {
    /// `check`, `start`, `resume` or `halt`.
    pub call: &'static str,
    /// The leaf's id.
    pub node: u32,
    /// `#id "name" leaf-in-the-string-form`.
    pub label: String,
}

/// What one tick did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TickLine {
    /// The tick, from 1.
    pub tick: u64,
    /// The root's status, as BT.CPP prints it.
    pub root: &'static str,
    /// The leaf calls, in order.
    pub calls: Vec<Call>,
    /// Entries set or changed by the tick, as BT.CPP prints them.
    pub changed: BTreeMap<String, String>,
    /// Entries the tick removed.
    pub removed: Vec<String>,
}

/// `text` as a status of a leaves file (`SUCCESS`, `FAILURE`, `RUNNING`, any case).
pub fn parse_status(text: &str, key: &str) -> anyhow::Result<Status> {
    match text.to_ascii_uppercase().as_str() {
        "SUCCESS" => Ok(Status::Success),
        "FAILURE" => Ok(Status::Failure),
        "RUNNING" => Ok(Status::Running),
        _ => anyhow::bail!("leaf {key:?}: {text:?} is not SUCCESS, FAILURE or RUNNING"),
    }
}

/// One leaf of a leaves file: the statuses its calls return in turn, or those and what it
/// writes to its output ports after each call (`{"status": [...], "outputs": {"path":
/// "p1"}}`: integers, numbers and strings), or a script over the blackboard that answers
/// each call (`{"script": "tries += 1; tries >= 3 ? 'SUCCESS' : 'RUNNING'"}`).
#[derive(Debug, Clone, PartialEq, serde::Deserialize)]
#[serde(untagged)]
pub enum LeafScript {
    /// The statuses alone.
    Statuses(Vec<String>),
    /// Statuses or a script, and port values.
    Full {
        /// The statuses its calls return in turn.
        #[serde(default)]
        status: Vec<String>,
        /// Instead of statuses: a script over the blackboard that answers each call (its
        /// value `true` / `false`, or `'RUNNING'` / `'SUCCESS'` / `'FAILURE'`).
        #[serde(default)]
        script: Option<String>,
        /// Port name to the value written after each call.
        #[serde(default)]
        outputs: BTreeMap<String, serde_json::Value>,
    },
}

impl From<Vec<String>> for LeafScript {
    fn from(statuses: Vec<String>) -> Self {
        LeafScript::Statuses(statuses)
    }
}

/// A JSON value of a leaves file as a blackboard value.
fn json_value(key: &str, port: &str, v: &serde_json::Value) -> anyhow::Result<Value> {
    Ok(match v {
        serde_json::Value::Number(n) if n.is_i64() => Value::Int(n.as_i64().unwrap_or_default()),
        serde_json::Value::Number(n) => Value::Double(n.as_f64().unwrap_or_default()),
        serde_json::Value::String(s) => Value::Str(s.clone()),
        other => anyhow::bail!(
            "leaf {key:?}: output {port:?} is {other}, not an integer, a number or a string"
        ),
    })
}

/// The world of the dry run: each scripted leaf of the file found in the tree.
pub fn scripted_world(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    leaves: &BTreeMap<String, LeafScript>,
    conditions: Status,
) -> anyhow::Result<ScriptedWorld> {
    let mut world = ScriptedWorld::for_tree(tree);
    for n in tree.root().preorder() {
        if n.as_leaf().is_some_and(|l| l.kind == LeafKind::Condition) {
            world = world.script(n.id(), &[conditions]);
        }
    }
    for (key, script) in leaves {
        let (statuses, answer, outputs) = match script {
            LeafScript::Statuses(s) => (s, None, &BTreeMap::new()),
            LeafScript::Full {
                status,
                script,
                outputs,
            } => (status, script.as_deref(), outputs),
        };
        anyhow::ensure!(
            statuses.is_empty() != answer.is_none(),
            "leaf {key:?}: give either \"status\" (a list) or \"script\", not both or neither"
        );
        let answer = answer
            .map(|code| {
                bt_core::script::Script::parse(code)
                    .map_err(|e| anyhow::anyhow!("leaf {key:?}: script {code:?}: {e}"))
            })
            .transpose()?;
        let outputs: Vec<(String, Value)> = outputs
            .iter()
            .map(|(port, v)| Ok((port.clone(), json_value(key, port, v)?)))
            .collect::<anyhow::Result<_>>()?;
        let statuses: Vec<Status> = statuses
            .iter()
            .map(|s| parse_status(s, key))
            .collect::<Result<_, _>>()?;
        let mut found = false;
        for n in tree.root().preorder() {
            let Some(leaf) = n
                .as_leaf()
                .filter(|l| !bt_core::library::builtin::is_builtin(&l.behavior))
            else {
                continue;
            };
            let model = library.get(&leaf.behavior).map(|b| b.model_id.as_str());
            let by_id = key.strip_prefix('#') == Some(n.id().0.to_string().as_str());
            if n.name() == Some(key.as_str()) || by_id || model == Some(key.as_str()) {
                if leaf.kind == LeafKind::Condition && statuses.contains(&Status::Running) {
                    anyhow::bail!("leaf {key:?}: a condition cannot return RUNNING");
                }
                world = match &answer {
                    Some(script) => world.answer(n.id(), script.clone()),
                    None => world.script(n.id(), &statuses),
                };
                if !outputs.is_empty() {
                    world = world.outputs(n.id(), outputs.clone());
                }
                found = true;
            }
        }
        anyhow::ensure!(
            found,
            "{key:?} of the leaves file names no leaf of the tree that the world runs (BT.CPP's \
             own leaves, Script or AlwaysSuccess say, run without it)"
        );
    }
    Ok(world)
}

/// `KEY=VALUE` as a blackboard entry: an integer, a double, else a string.
pub fn entry(text: &str) -> anyhow::Result<(String, Value)> {
    let (key, value) = text
        .split_once('=')
        .with_context(|| format!("--set {text:?}: expected KEY=VALUE"))?;
    let value = match (value.parse::<i64>(), value.parse::<f64>()) {
        (Ok(i), _) => Value::Int(i),
        (_, Ok(x)) => Value::Double(x),
        _ => Value::Str(value.to_string()),
    };
    Ok((key.to_string(), value))
}

/// Ticks `tree` in `world` until the root succeeds or fails, or `ticks` ticks ran, with the
/// blackboard holding `entries` at the start.
pub fn dry_run(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    world: &mut ScriptedWorld,
    entries: &[(String, Value)],
    ticks: u64,
) -> anyhow::Result<Vec<TickLine>> {
    dry_run_watched(tree, library, world, entries, ticks, Watch::default()).map(|(l, _)| l)
}

/// Who watches a dry run besides its caller.
#[derive(Default)]
pub struct Watch<'a> {
    /// Log the run as BT.CPP's FileLogger2 does, starting at this time (microseconds since
    /// the Unix epoch; one tick is 200 ms).
    pub log_start: Option<i64>,
    /// Groot2's live monitor: it sees every transition as it happens and its breakpoints
    /// and replace hooks act on the run.
    pub groot: Option<&'a Groot2Publisher>,
    /// Asked before each tick, with its number; `false` ends the run (stepping by hand).
    pub before_tick: Option<&'a mut dyn FnMut(u64) -> bool>,
    /// Told each tick's line as soon as the tick ran.
    pub after_tick: Option<&'a mut dyn FnMut(&TickLine)>,
}

/// [`dry_run`] with `watch`; the FileLogger2 log too when `watch.log_start` is given.
pub fn dry_run_watched(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    world: &mut ScriptedWorld,
    entries: &[(String, Value)],
    ticks: u64,
    mut watch: Watch<'_>,
) -> anyhow::Result<(Vec<TickLine>, Option<BtLog>)> {
    let mut exec = Executor::new(tree, library)?;
    let mut log = watch
        .log_start
        .map(|start| Recorder::new(tree, library, &mut exec, start));
    exec.observe(watch.groot.map(Groot2Publisher::observer));
    for (key, value) in entries {
        exec.blackboard_mut().set(key, value.clone());
    }
    if let Some(groot) = watch.groot {
        groot.publish_blackboard(exec.blackboard());
    }
    let label = |id: NodeId| -> String {
        let node = tree.find(id);
        let name = node.and_then(Node::name).map(|n| format!(" {n:?}"));
        let leaf = node
            .and_then(Node::as_leaf)
            .map(|l| bt_core::format::string::leaf_to_string(l, library));
        format!(
            "#{}{} {}",
            id.0,
            name.unwrap_or_default(),
            leaf.unwrap_or_default()
        )
    };
    let mut before: BTreeMap<String, Value> = BTreeMap::new();
    let mut lines = Vec::new();
    for n in 1..=ticks {
        if let Some(gate) = watch.before_tick.as_mut()
            && !gate(n)
        {
            break;
        }
        let first_call = world.calls.len();
        let report = exec.tick(world)?;
        let (tick, root) = (report.tick, report.root.unwrap_or(Status::Failure));
        if let Some(log) = &mut log {
            let transitions = exec.take_transitions();
            log.add(&transitions, (tick - 1) * u64::from(MSEC_PER_TICK) * 1000);
        }
        let calls = world.calls[first_call..]
            .iter()
            .map(|c| {
                let (call, id) = c.parts();
                Call {
                    call,
                    node: id.0,
                    label: label(id),
                }
            })
            .collect();
        let now: BTreeMap<String, Value> = exec
            .blackboard()
            .entries()
            .map(|(k, v)| (k.to_string(), v.clone()))
            .collect();
        let changed = now
            .iter()
            .filter(|(k, v)| before.get(*k) != Some(v))
            .map(|(k, v)| (k.clone(), v.to_string()))
            .collect();
        let removed = before
            .keys()
            .filter(|k| !now.contains_key(*k))
            .cloned()
            .collect();
        let line = TickLine {
            tick,
            root: root.as_btcpp(),
            calls,
            changed,
            removed,
        };
        if let Some(tell) = watch.after_tick.as_mut() {
            tell(&line);
        }
        lines.push(line);
        before = now;
        if root.is_completed() {
            break;
        }
    }
    Ok((lines, log.map(Recorder::finish)))
}

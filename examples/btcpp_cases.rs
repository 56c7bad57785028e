//! Writes tick-semantics cases for the check against BehaviorTree.CPP itself
//! (`.ci/btcpp_compare.py`): random trees with scripted leaves, script leaves and pre- and
//! post-conditions, as XML, with our per-tick root status, leaf calls and blackboard.
//!
//! `cargo run --example btcpp_cases -- OUT.json [--trees N] [--seed S]`

#![allow(
    clippy::print_stdout,
    clippy::print_stderr,
    reason = "a command-line example reports on the terminal"
)]

use bt_core::blackboard::Value;
use bt_core::format::xml::{XmlOptions, to_string as to_xml};
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, random_tree, scripted_library};
use bt_core::tree::{Custom, CustomCategory, CustomPort, Hook, NodeKind, SubTree};
use bt_examples::cli::{self, SeedArg};
use rand::{RngExt, SeedableRng};
use serde_json::json;

const TICKS: usize = 8;

/// Statements of the `Script` leaves (over `x`, an integer, and `y`, a string, both set
/// before the first tick).
const SCRIPT_ACTIONS: [&str; 7] = [
    "x := x + 1",
    "x -= 2",
    "y := y .. 'a'",
    "x := 0",
    "y = 'b'",
    "z := x + 3",
    "q := '1;2;3'",
];
/// Expressions of the `ScriptCondition` leaves.
const SCRIPT_CONDITIONS: [&str; 4] = ["x > 2", "x < 1", "x == 3 || y == 'b'", "y == 'aa'"];

/// Every node but the root, in pre-order, that an edit may replace (not a custom node,
/// which trees keep as they are).
fn below_root(tree: &BehaviorTree) -> Vec<NodeId> {
    tree.root()
        .preorder()
        .iter()
        .skip(1)
        .filter(|n| !matches!(n.kind(), NodeKind::Custom(_)))
        .map(|n| n.id())
        .collect()
}

/// BT.CPP's blackboard built-ins: a `Precondition` over a random node, a `SwitchN` in
/// place of a control node of 3 to 7 children (over `y`).
fn blackboard_builtins(rng: &mut impl rand::Rng, tree: &mut BehaviorTree) -> anyhow::Result<()> {
    let ids = below_root(tree);
    if !ids.is_empty() && rng.random_bool(0.3) {
        let id = ids[rng.random_range(0..ids.len())];
        if let Some(inner) = tree.find(id).cloned() {
            let code = SCRIPT_CONDITIONS[rng.random_range(0..SCRIPT_CONDITIONS.len())];
            let otherwise = ["FAILURE", "SUCCESS", "SKIPPED"][rng.random_range(0..3)];
            let c = Custom::new(
                "Precondition",
                CustomCategory::Decorator,
                [("if", code), ("else", otherwise)],
            );
            tree.replace(id, Node::custom(c, vec![inner]))?;
        }
    }
    let ids = below_root(tree);
    if !ids.is_empty() && rng.random_bool(0.35) {
        let id = ids[rng.random_range(0..ids.len())];
        if let Some(inner) = tree.find(id).cloned() {
            tree.replace(id, Node::custom(loop_or_update(rng), vec![inner]))?;
        }
    }
    let controls: Vec<NodeId> = tree
        .root()
        .preorder()
        .iter()
        .filter(|n| {
            matches!(n.kind(), NodeKind::Control(_)) && (3..=7).contains(&n.children().len())
        })
        .map(|n| n.id())
        .collect();
    if !controls.is_empty() && rng.random_bool(0.4) {
        let id = controls[rng.random_range(0..controls.len())];
        if let Some(n) = tree.find(id).cloned() {
            let cases = n.children().len() - 1;
            // Over the string y: BT.CPP refuses a Switch's string port on the integer x.
            let values = ["a", "aa", "b", "", "1"];
            let texts: Vec<(String, String)> =
                std::iter::once(("variable".to_string(), "{y}".to_string()))
                    .chain((1..=cases).map(|k| {
                        (
                            format!("case_{k}"),
                            values[rng.random_range(0..values.len())].to_string(),
                        )
                    }))
                    .collect();
            let c = Custom::new(
                &format!("Switch{cases}"),
                CustomCategory::Control,
                texts.iter().map(|(a, b)| (a.as_str(), b.as_str())),
            );
            tree.replace(id, Node::custom(c, n.children().to_vec()))?;
        }
    }
    Ok(())
}

/// A loop over a literal queue of one of the four item types (each writing its own entry,
/// as BT.CPP types an entry by the first port that names it), or an integer loop over the
/// entry `q` that scripts fill; or a decorator that ticks its child only after `x`, `y` or
/// `z` was written.
fn loop_or_update(rng: &mut impl rand::Rng) -> Custom {
    let empty = ["SUCCESS", "FAILURE", "SKIPPED"][rng.random_range(0..3)];
    let literal = |rng: &mut dyn rand::Rng, pool: &[&str]| {
        let n = rng.random_range(0..4);
        (0..n)
            .map(|_| pool[rng.random_range(0..pool.len())])
            .collect::<Vec<_>>()
            .join(";")
    };
    let (id, queue, value) = match rng.random_range(0..7) {
        0 => ("LoopInt", literal(rng, &["1", "-2", "30"]), "{vi}"),
        1 => ("LoopDouble", literal(rng, &["0.5", "2", "-1.25"]), "{vd}"),
        2 => ("LoopString", literal(rng, &["a", "", "b c"]), "{vs}"),
        3 => ("LoopBool", literal(rng, &["1", "false", "True"]), "{vb}"),
        4 => ("LoopInt", "{q}".to_string(), "{vi}"),
        k => {
            let entry = ["{x}", "{y}", "{z}", "y"][rng.random_range(0..4)];
            let id = if k == 5 {
                "SkipUnlessUpdated"
            } else {
                "WaitValueUpdate"
            };
            return Custom::new(id, CustomCategory::Decorator, [("entry", entry)]);
        }
    };
    Custom::new(
        id,
        CustomCategory::Decorator,
        [
            ("queue", queue.as_str()),
            ("if_empty", empty),
            ("value", value),
        ],
    )
}

/// A SubTree over `x` and `y`: each mapped to the parent's entry, the root's, left out or
/// set to a literal; autoremapped or not.
fn random_scope(rng: &mut impl rand::Rng) -> SubTree {
    let mut ports = Vec::new();
    for (key, literal) in [("x", "1"), ("y", "s")] {
        let value = match rng.random_range(0..6) {
            0 => format!("{{{key}}}"),
            1 => "{=}".to_string(),
            2 => format!("{{@{key}}}"),
            3 => literal.to_string(),
            _ => continue,
        };
        ports.push(CustomPort {
            name: key.to_string(),
            value,
        });
    }
    SubTree {
        id: "S".into(),
        ports,
        autoremap: rng.random_bool(0.5),
    }
}

fn has_timeout(n: &Node) -> bool {
    matches!(n.kind(), NodeKind::Decorator(Decorator::Timeout { .. }))
        || n.children().iter().any(has_timeout)
}

/// Tick-semantics cases for the check against BehaviorTree.CPP.
#[derive(Debug, clap::Parser)]
#[command(name = "btcpp_cases")]
struct Args {
    /// The JSON file to write.
    out: String,
    /// Random trees to write.
    #[arg(long, default_value_t = 60)]
    trees: u64,
    #[command(flatten)]
    seed: SeedArg,
}

fn run() -> anyhow::Result<()> {
    let (a, _) = cli::parse::<Args>(&[("seed", "7")]);
    let (out, count, seed) = (&a.out, a.trees, a.seed.seed);
    let library = scripted_library();
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    let mut cases = Vec::new();
    while cases.len() < count as usize {
        let size = rng.random_range(3..14);
        let tree = random_tree(&mut rng, &library, &["x"], size);
        // BT.CPP's Timeout runs on wall-clock time; ours counts ticks. Not comparable.
        if has_timeout(tree.root()) {
            continue;
        }
        let mut tree = tree;
        // Up to two nodes become SubTrees of their own, in random scopes.
        for _ in 0..2 {
            let ids = below_root(&tree);
            if ids.is_empty() || !rng.random_bool(0.4) {
                continue;
            }
            let id = ids[rng.random_range(0..ids.len())];
            if let Some(inner) = tree.find(id).cloned() {
                tree.replace(id, Node::subtree(random_scope(&mut rng), inner))?;
            }
        }
        blackboard_builtins(&mut rng, &mut tree)?;
        let mut scripts = serde_json::Map::new();
        let mut world = ScriptedWorld::new();
        for n in tree.clone().root().preorder() {
            if let Some(leaf) = n.as_leaf() {
                // A quarter of the leaves become BT.CPP's Script / ScriptCondition, which run
                // over the blackboard (compared after every tick) instead of a script of
                // statuses.
                if leaf.kind == LeafKind::Action && rng.random_bool(0.08) {
                    // Literals only: BT.CPP 4.8 stores a copied entry ({y}) as an Any
                    // inside an Any, which its own getters then refuse.
                    let set = Leaf::set_blackboard("z", ["1", "b"][rng.random_range(0..2)]);
                    let unset = Leaf::unset_blackboard(["z", "y"][rng.random_range(0..2)]);
                    let updated =
                        Leaf::was_entry_updated(["x", "{y}", "{z}"][rng.random_range(0..3)]);
                    let leaf = match rng.random_range(0..10) {
                        0..6 => set,
                        6..8 => unset,
                        _ => updated,
                    };
                    tree.replace(n.id(), Node::leaf(leaf))?;
                    continue;
                }
                if leaf.kind == LeafKind::Action && rng.random_bool(0.08) {
                    let fixed = if rng.random_bool(0.5) {
                        "always success"
                    } else {
                        "always failure"
                    };
                    tree.replace(n.id(), Node::leaf(Leaf::action(fixed, [])))?;
                    continue;
                }
                if rng.random_bool(0.25) {
                    let condition = leaf.kind == LeafKind::Condition;
                    let pool = if condition {
                        &SCRIPT_CONDITIONS[..]
                    } else {
                        &SCRIPT_ACTIONS[..]
                    };
                    let code = pool[rng.random_range(0..pool.len())];
                    let script = if condition {
                        Leaf::script_condition(code)
                    } else {
                        Leaf::script(code)
                    };
                    tree.replace(n.id(), Node::leaf(script))?;
                    continue;
                }
                let name = format!("L{}", n.id().0);
                tree.set_name(n.id(), Some(&name))?;
                let choices: &[Status] = if leaf.kind == LeafKind::Condition {
                    &[Status::Success, Status::Failure]
                } else {
                    &[
                        Status::Success,
                        Status::Failure,
                        Status::Running,
                        Status::Running,
                    ]
                };
                let script: Vec<Status> = (0..12)
                    .map(|_| choices[rng.random_range(0..choices.len())])
                    .collect();
                scripts.insert(
                    name,
                    json!(script.iter().map(|s| s.as_btcpp()).collect::<Vec<_>>()),
                );
                world = world.script(n.id(), &script);
            }
        }
        // A third of the nodes get one or two pre- or post-condition scripts.
        for n in tree.clone().root().preorder() {
            if rng.random_bool(0.35) {
                for _ in 0..rng.random_range(1..3) {
                    let hook = Hook::ALL[rng.random_range(0..Hook::ALL.len())];
                    let pool = if hook.is_pre() {
                        &SCRIPT_CONDITIONS[..]
                    } else {
                        &SCRIPT_ACTIONS[..]
                    };
                    let code = pool[rng.random_range(0..pool.len())];
                    tree.set_hook(n.id(), hook, Some(code))?;
                }
            }
        }
        let mut exec = Executor::new(&tree, &library)?;
        exec.record_transitions(true);
        exec.blackboard_mut().set("x", Value::Int(0));
        exec.blackboard_mut().set("y", Value::Str(String::new()));
        let mut ticks = Vec::new();
        for _ in 0..TICKS {
            let before = world.calls.len();
            // A tick BT.CPP refuses too (an IfThenElse whose condition was skipped) ends
            // the case; the comparison expects BT.CPP to throw at the same tick.
            let Ok(report) = exec.tick(&mut world) else {
                ticks.push(json!({ "error": true }));
                break;
            };
            let root = report.root.map(Status::as_btcpp);
            let calls: Vec<String> = world.calls[before..]
                .iter()
                .map(|c| {
                    let (verb, id) = c.parts();
                    format!("{verb} L{}", id.0)
                })
                .collect();
            // The root's entries: a SubTree's own ones (`S#4/z`) live in its blackboard. BT.CPP
            // turns the queue `q` of a loop into a deque it cannot print: not compared.
            let blackboard: serde_json::Map<String, serde_json::Value> = exec
                .blackboard()
                .entries()
                .filter(|(k, _)| !k.contains('#') && *k != "q")
                .map(|(k, v)| (k.to_string(), v.to_string().into()))
                .collect();
            ticks.push(json!({ "root": root, "calls": calls, "blackboard": blackboard }));
        }
        // Every status change, as BT.CPP's FileLogger2 writes them (node UID, status code),
        // up to the halt that ends the case; none when a tick or the halt failed.
        let ended = !ticks.iter().any(|t| t.get("error").is_some());
        let transitions = (ended && exec.halt(&mut world).is_ok()).then(|| {
            exec.take_transitions()
                .iter()
                .map(|t| json!([t.index + 1, bt_monitor::btlog::status_code(t.status)]))
                .collect::<Vec<_>>()
        });
        let opts = XmlOptions {
            ports: false,
            ..XmlOptions::default()
        };
        cases.push(json!({
            "string_form": export(&tree, &library, Format::StringForm),
            "xml": to_xml(&tree, &library, &opts),
            "scripts": scripts,
            "ticks": ticks,
            "transitions": transitions,
            "uid_xml": to_xml(&tree, &library, &XmlOptions { uids: true, ..opts.clone() }),
        }));
    }
    // Trees of the study's library, with ports and node model, to check BT.CPP parses them.
    let study = NodeLibrary::study();
    let objects = ["red cube", "blue cube", "bowl"];
    let mut model_files: Vec<String> = (0..20)
        .map(|_| {
            export(
                &random_tree(&mut rng, &study, &objects, 10),
                &study,
                Format::Xml,
            )
        })
        .collect();
    // A BT.CPP 3 file, read with its v3 names and written as v4: BT.CPP 4 must load that.
    let v3 = include_str!("trees/v3_retry.xml");
    let origin = Origin::Text("examples/trees/v3_retry.xml".into());
    let converted = import(v3, &study, Format::Xml, &origin)?.tree;
    model_files.push(export(&converted, &study, Format::Xml));
    // The study's skills inside BT.CPP's own nodes (Script, RunOnce, IfThenElse, a hook).
    let scripted = include_str!("trees/cubes_scripted.xml");
    let origin = Origin::Text("examples/trees/cubes_scripted.xml".into());
    let scripted = import(scripted, &study, Format::Xml, &origin)?.tree;
    model_files.push(export(&scripted, &study, Format::Xml));
    let doc = json!({ "cases": cases, "study_xml": model_files });
    std::fs::write(out, serde_json::to_string_pretty(&doc)?)?;
    Ok(())
}

fn main() {
    bt_examples::cli::main("btcpp_cases", run);
}

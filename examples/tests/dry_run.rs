//! The dry run of `cargo run --example tick`: scripted leaves by name, id or model ID, the
//! blackboard's changes per tick, and refusals that name the bad entry.

#![allow(clippy::unwrap_used, clippy::panic, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::prelude::*;
use bt_examples::dry_run::{LeafScript, TickLine, dry_run, entry, parse_status, scripted_world};
use std::collections::BTreeMap;

fn leaves(pairs: &[(&str, &[&str])]) -> BTreeMap<String, LeafScript> {
    pairs
        .iter()
        .map(|(k, v)| {
            let statuses: Vec<String> = v.iter().map(|s| s.to_string()).collect();
            (k.to_string(), statuses.into())
        })
        .collect()
}

fn run(
    tree: &BehaviorTree,
    pairs: &[(&str, &[&str])],
    entries: &[(String, Value)],
) -> Vec<TickLine> {
    let lib = NodeLibrary::study();
    let mut world = scripted_world(tree, &lib, &leaves(pairs), Status::Failure).unwrap();
    dry_run(tree, &lib, &mut world, entries, 10).unwrap()
}

fn calls(line: &TickLine) -> Vec<String> {
    line.calls
        .iter()
        .map(|c| format!("{} #{}", c.call, c.node))
        .collect()
}

#[test]
fn the_scripted_cubes_tree_runs_dry() {
    let lib = NodeLibrary::study();
    let text = include_str!("../trees/cubes_scripted.xml");
    let tree = import(text, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let lines = run(
        &tree,
        &[
            ("Grasp", &["RUNNING", "SUCCESS"]),
            ("#7", &["FAILURE", "FAILURE", "SUCCESS"]),
        ],
        &[],
    );
    // Every grasp runs one tick, then succeeds; the green cube is "in the bowl" at tick 3.
    let roots: Vec<&str> = lines.iter().map(|l| l.root).collect();
    assert_eq!(roots, ["RUNNING", "RUNNING", "RUNNING", "SUCCESS"]);
    assert_eq!(
        calls(&lines[0]),
        [
            "check #7",
            "check #10",
            "check #13",
            "start #14",
            "start #15"
        ]
    );
    // The Grasp bound to {first} is shown with its port.
    assert_eq!(lines[0].calls[4].label, "#15 grasp {first}!");
    let set = [("attempts", "0"), ("first", "green cube")];
    assert_eq!(
        lines[0].changed,
        BTreeMap::from(set.map(|(k, v)| (k.to_string(), v.to_string())))
    );
    // Nothing changes the blackboard afterwards: the Script ran once.
    assert!(
        lines[1..]
            .iter()
            .all(|l| l.changed.is_empty() && l.removed.is_empty())
    );
}

#[test]
fn hooks_and_entries_show_in_the_changes() {
    let lib = NodeLibrary::study();
    let text = r#"_onFailure "fails += 1" s( grasp "red cube"! )"#;
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let entries = vec![entry("fails=0").unwrap(), entry("mode=fast").unwrap()];
    let lines = run(&tree, &[("#1", &["FAILURE"])], &entries);
    assert_eq!(lines.len(), 1, "the root failed at once");
    assert_eq!(lines[0].root, "FAILURE");
    assert_eq!(lines[0].changed["fails"], "1");
    assert_eq!(lines[0].changed["mode"], "fast");
    assert_eq!(entry("x=2.5").unwrap().1, Value::Double(2.5));
}

#[test]
fn bad_leaves_files_are_refused_by_name() {
    let lib = NodeLibrary::study();
    let tree = import(
        r#"s( grasped "red cube"? grasp "red cube"! script "x := 1"! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let refused = |pairs: &[(&str, &[&str])]| {
        scripted_world(&tree, &lib, &leaves(pairs), Status::Failure)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    assert!(
        refused(&[("Lid", &["SUCCESS"])]).contains(r#""Lid" of the leaves file names no leaf"#)
    );
    // BT.CPP's own leaves run without the world.
    assert!(refused(&[("#3", &["SUCCESS"])]).contains("names no leaf"));
    assert!(refused(&[("Grasped", &["RUNNING"])]).contains("a condition cannot return RUNNING"));
    assert!(
        refused(&[("Grasp", &["DONE"])]).contains(r#""DONE" is not SUCCESS, FAILURE or RUNNING"#)
    );
    assert!(parse_status("running", "k").is_ok());
    assert!(
        entry("novalue")
            .unwrap_err()
            .to_string()
            .contains("expected KEY=VALUE")
    );
}

/// The README's Nav2 navigator: its nodes inferred, ComputePathToPose writing its output
/// ports from the leaves file, one recovery, SUCCESS at tick 4.
#[test]
fn the_nav2_navigator_runs_dry_with_output_ports() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/..");
    let path = format!(
        "{root}/bt-core/tests/corpus/nav2/nav2_HEAD_navigate_to_pose_w_replanning_and_recovery_ed2c2b5a.xml"
    );
    let (tree, lib, _, _) =
        bt_examples::read_tree_inferring(std::path::Path::new(&path), &NodeLibrary::study(), false)
            .unwrap();
    let text = include_str!("../trees/nav2_leaves.json");
    let leaves: BTreeMap<String, LeafScript> = serde_json::from_str(text).unwrap();
    let mut world = scripted_world(&tree, &lib, &leaves, Status::Failure).unwrap();
    let lines = dry_run(&tree, &lib, &mut world, &[], 6).unwrap();
    let roots: Vec<&str> = lines.iter().map(|l| l.root).collect();
    assert_eq!(roots, ["RUNNING", "RUNNING", "RUNNING", "SUCCESS"]);
    assert_eq!(
        lines[0].changed.get("path").map(String::as_str),
        Some("path-1")
    );
    assert!(
        calls(&lines[2]).contains(&"start #24".to_string()),
        "the recovery ran"
    );
}

/// The README's patrol: LoopString feeds `{waypoint}` to GoTo, which a script over the
/// blackboard answers (the kitchen fails once and is retried in the same tick).
#[test]
fn the_patrol_runs_dry_with_a_script_answering_its_leaf() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/trees/patrol.xml");
    let (tree, lib, _, warnings) =
        bt_examples::read_tree_inferring(std::path::Path::new(root), &NodeLibrary::study(), false)
            .unwrap();
    assert!(
        warnings.iter().any(|w| w.contains("<GoTo>")),
        "{warnings:?}"
    );
    let leaves: BTreeMap<String, LeafScript> =
        serde_json::from_str(include_str!("../trees/patrol_leaves.json")).unwrap();
    let mut world = scripted_world(&tree, &lib, &leaves, Status::Failure).unwrap();
    let lines = dry_run(&tree, &lib, &mut world, &[], 10).unwrap();
    let rows: Vec<String> = lines
        .iter()
        .map(|l| {
            let changed: Vec<String> = l.changed.iter().map(|(k, v)| format!("{k}={v}")).collect();
            format!("{} {:?} {}", l.root, calls(l), changed.join(" "))
        })
        .collect();
    assert_eq!(
        rows,
        [
            r#"RUNNING ["start #4"] tries=1 waypoint=dock"#,
            r#"RUNNING ["start #4", "start #4"] tries=3 waypoint=kitchen"#,
            r#"RUNNING ["start #4"] tries=4 waypoint=door"#,
            r#"SUCCESS [] report=visited 3 waypoints in 4 tries"#,
        ]
    );
}

#[test]
fn a_leaf_takes_statuses_or_a_script_but_not_both() {
    let lib = NodeLibrary::study();
    let tree = import(
        r#"grasp "red cube"!"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .unwrap()
    .tree;
    let refused = |json: &str| {
        let leaves: BTreeMap<String, LeafScript> = serde_json::from_str(json).unwrap();
        scripted_world(&tree, &lib, &leaves, Status::Failure)
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    assert!(
        refused(r#"{"Grasp": {"status": ["SUCCESS"], "script": "true"}}"#)
            .contains("either \"status\" (a list) or \"script\"")
    );
    assert!(refused(r#"{"Grasp": {"outputs": {}}}"#).contains("not both or neither"));
    assert!(refused(r#"{"Grasp": {"script": "x :="}}"#).contains(r#"leaf "Grasp": script "x :=""#));
    assert_eq!(refused(r#"{"Grasp": {"script": "true"}}"#), "");
}

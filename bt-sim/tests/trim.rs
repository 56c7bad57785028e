//! The study's trim (`BehaviorTree::trimmed`): single-child chains collapse, nested nodes of
//! one kind merge, locked and named nodes stay, and a trimmed tree does in the simulator
//! what the untrimmed one did (the same net score; only the length term changes).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_sim::TaskSimulator;

fn parse(text: &str, lib: &NodeLibrary) -> BehaviorTree {
    import(text, lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree
}

fn string(t: &BehaviorTree, lib: &NodeLibrary) -> String {
    export(t, lib, Format::StringForm)
}

#[track_caller]
fn check(before: &str, after: &str) {
    let lib = NodeLibrary::study();
    let t = parse(before, &lib);
    assert_eq!(
        string(&t.trimmed(), &lib),
        string(&parse(after, &lib), &lib),
        "{before}"
    );
}

#[test]
fn trims_as_the_study_does() {
    let g = r#"grasp "red cube"!"#;
    let c = r#"grasped "red cube"?"#;
    for (before, after) in [
        // One child: the child takes its place, whole chains at once.
        (format!("f( {c} s( {g} ) )"), format!("f( {c} {g} )")),
        (format!("s( {c} f( s( {g} ) ) )"), format!("s( {c} {g} )")),
        // A root with one leaf stays (the root is a control node); one control child rises.
        (format!("s( {g} )"), format!("s( {g} )")),
        (format!("s( f( {c} {g} ) )"), format!("f( {c} {g} )")),
        // The same kind under itself merges; the other kind does not.
        (
            format!("s( {c} s( idle! {g} ) )"),
            format!("s( {c} idle! {g} )"),
        ),
        (
            format!("s( {c} f( idle! {g} ) )"),
            format!("s( {c} f( idle! {g} ) )"),
        ),
        // Memory and parallel nodes are left alone.
        (format!("s( {c} sm( {g} ) )"), format!("s( {c} sm( {g} ) )")),
        // Already tidy.
        (
            format!("f( {c} s( idle! {g} ) )"),
            format!("f( {c} s( idle! {g} ) )"),
        ),
    ] {
        check(&before, &after);
    }
}

#[test]
fn keeps_locked_and_named_nodes_and_ids() {
    let lib = NodeLibrary::study();
    let mut t = parse(
        r#"f( grasped "red cube"? s( s( grasp "red cube"! ) ) )"#,
        &lib,
    );
    // Ids: 0 f, 1 grasped, 2 s, 3 s, 4 grasp.
    t.set_locked(NodeId(3), true).unwrap();
    let trimmed = t.trimmed();
    assert_eq!(
        string(&trimmed, &lib),
        r#"f( grasped "red cube"? s( grasp "red cube"! ) )"#,
        "the locked s stays, the unlocked one above it goes"
    );
    assert!(trimmed.find(NodeId(3)).unwrap().is_locked());
    assert!(trimmed.find(NodeId(2)).is_none());
    assert_eq!(trimmed.find(NodeId(4)).unwrap().id(), NodeId(4));
    let mut named = parse(r#"f( grasped "red cube"? s( grasp "red cube"! ) )"#, &lib);
    named.set_name(NodeId(2), Some("pick")).unwrap();
    assert_eq!(named.trimmed(), named, "a named node is the user's");
}

#[test]
fn a_trimmed_tree_scores_the_same_net_score() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = sim.library().clone();
    let path = format!(
        "{}/../bt-sim/tasks/solutions/cubes_and_bowl.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    let tidy = std::fs::read_to_string(path).unwrap();
    // Wrap every action of the reference solution in a one-child fallback inside a one-child
    // sequence: the chains GP's deletions leave behind.
    let mut untidy = parse(&tidy, &lib);
    let actions: Vec<NodeId> = untidy
        .root()
        .preorder()
        .iter()
        .filter(|n| n.as_leaf().is_some_and(|l| l.kind == LeafKind::Action))
        .map(|n| n.id())
        .collect();
    for id in actions {
        let leaf = untidy.find(id).unwrap().clone();
        let wrapped = Node::sequence(vec![Node::fallback(vec![leaf])]);
        untidy.replace(id, wrapped).unwrap();
    }
    let trimmed = untidy.trimmed();
    assert_eq!(string(&trimmed, &lib), string(&parse(&tidy, &lib), &lib));
    let score = |t: &BehaviorTree| sim.episode(t, &mut sim.scorer(None)).unwrap();
    let (before, after) = (score(&untidy), score(&trimmed));
    assert!(after.reaches_goals() && before.reaches_goals());
    assert_eq!(before.metrics["net_score"], after.metrics["net_score"]);
    assert_eq!(before.ticks, after.ticks);
    assert!(
        after.value > before.value,
        "fewer nodes, a smaller length penalty"
    );
}

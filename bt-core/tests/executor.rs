//! Compiling a tree into an executor: equal leaves share one entry and are
//! checked once, yet the executor refuses exactly what validation refuses, with the same
//! first error, and reports the tree's size, depth and its distinct leaves in pre-order.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_core::tick::Executor;

fn grasped(object: &str) -> Node {
    Node::leaf(Leaf::condition(
        "grasped",
        [("target_object", ParamValue::Object(object.into()))],
    ))
}

fn idle() -> Node {
    Node::leaf(Leaf::action("idle", []))
}

fn place_at(dx: f64) -> Node {
    Node::leaf(Leaf::action(
        "place at",
        [
            ("target_object", ParamValue::Object("red cube".into())),
            ("offset", ParamValue::Vec3([dx, 0.0, 0.0])),
        ],
    ))
}

/// Compiles `root` and compares with validation: the same verdict and first message; when
/// valid, the size, depth and the ids of the first node of each distinct leaf.
#[track_caller]
fn check(root: Node, distinct_first_ids: &[u32]) {
    let library = NodeLibrary::study();
    let tree = BehaviorTree::new(root).unwrap();
    let compiled = Executor::new(&tree, &library);
    match bt_core::validate::validate(&tree, &library) {
        Err(expected) => {
            let got = compiled.expect_err("the executor refuses an invalid tree");
            assert_eq!(got.to_string(), expected.to_string());
        }
        Ok(()) => {
            let exec = compiled.unwrap();
            assert_eq!(exec.len(), tree.size());
            assert_eq!(exec.depth(), tree.depth());
            let firsts: Vec<u32> = exec.distinct_leaves().map(|(id, _)| id.0).collect();
            assert_eq!(firsts, distinct_first_ids);
            for (id, leaf) in exec.distinct_leaves() {
                let node = tree.root().preorder().into_iter().find(|n| n.id() == id);
                assert_eq!(node.and_then(Node::as_leaf), Some(leaf));
            }
        }
    }
}

#[test]
fn equal_leaves_share_an_entry_and_validation_is_unchanged() {
    let wide = |n: usize| {
        Node::sequence(
            (0..n)
                .map(|_| Node::fallback(vec![grasped("red cube"), idle()]))
                .collect(),
        )
    };
    // Ids are pre-order: s = 0, then f, grasped, idle per fallback.
    check(wide(1), &[2, 3]);
    check(wide(50), &[2, 3]);
    check(
        Node::sequence(vec![
            grasped("red cube"),
            grasped("blue cube"),
            grasped("red cube"),
        ]),
        &[1, 2],
    );
    // Equal numbers are one leaf, different ones two.
    check(
        Node::sequence(vec![place_at(0.05), place_at(0.05), place_at(-0.05)]),
        &[1, 3],
    );
    check(
        Node::fallback(vec![Node::decorator(
            Decorator::Inverter,
            Node::sequence(vec![idle()]),
        )]),
        &[3],
    );
    check(idle(), &[0]);
    // An invalid leaf repeated: the first occurrence in pre-order is named.
    check(
        Node::sequence(vec![idle(), place_at(f64::NAN), place_at(f64::NAN)]),
        &[],
    );
    check(
        Node::sequence(vec![
            grasped("red cube"),
            grasped(""),
            Node::sequence(vec![grasped("")]),
        ]),
        &[],
    );
    // An unknown behaviour; a condition that is an action in the library, given twice
    // (structural errors never get this far: `BehaviorTree::new` refuses them).
    check(
        Node::sequence(vec![idle(), Node::leaf(Leaf::action("fly", []))]),
        &[],
    );
    let idle_condition = || Node::leaf(Leaf::condition("idle", []));
    check(
        Node::sequence(vec![idle(), idle(), idle_condition(), idle_condition()]),
        &[],
    );
}

#[test]
fn each_node_keeps_its_own_id_when_leaves_are_shared() {
    // Two equal conditions scripted differently: each tick reports per node, not per leaf.
    let library = bt_core::testing::scripted_library();
    let tree = import(
        "f( c? c? a! )",
        &library,
        Format::StringForm,
        &Origin::Text("case".into()),
    )
    .unwrap()
    .tree;
    let mut world = bt_core::testing::ScriptedWorld::new()
        .script(NodeId(1), &[Status::Failure])
        .script(NodeId(2), &[Status::Success]);
    let mut exec = Executor::new(&tree, &library).unwrap();
    assert_eq!(exec.distinct_leaves().count(), 2);
    let report = exec.tick(&mut world).unwrap();
    assert_eq!(report.root, Some(Status::Success));
    assert_eq!(report.statuses[1], Some(Status::Failure));
    assert_eq!(report.statuses[2], Some(Status::Success));
    assert_eq!(report.statuses[3], None);
}

#[test]
fn a_reset_executor_ticks_as_a_new_one() {
    // After one tick the memory sequence waits at its second action (counter) and the
    // Parallel has seen its last child succeed (completed): a reset must forget both.
    let library = bt_core::testing::scripted_library();
    let text = "p:2:1( sm( a! a! ) a! )";
    let tree = import(
        text,
        &library,
        Format::StringForm,
        &Origin::Text("case".into()),
    )
    .unwrap()
    .tree;
    let run = |exec: &mut Executor| {
        let mut world = bt_core::testing::ScriptedWorld::new()
            .script(NodeId(2), &[Status::Success])
            .script(NodeId(3), &[Status::Running])
            .script(NodeId(4), &[Status::Success]);
        let report = exec.tick(&mut world).unwrap().clone();
        (report, world.calls.len())
    };
    let mut exec = Executor::new(&tree, &library).unwrap();
    let first = run(&mut exec);
    assert_eq!(first.0.ticked, vec![2, 3, 4]);
    exec.reset();
    assert_eq!(exec.report().tick, 0);
    assert_eq!(run(&mut exec), first);
}

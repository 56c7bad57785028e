//! An observer watches a run from inside its ticks: it sees each transition as it happens,
//! the same ones the record keeps, is asked before every node ticks, and its SUCCESS or
//! FAILURE replaces that tick (what Groot2's breakpoints and replace hooks need).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Blackboard;
use bt_core::prelude::*;
use bt_core::testing::{LeafCall, ScriptedWorld, scripted_library};
use bt_core::tick::{TickObserver, Transition};
use std::sync::{Arc, Mutex};

#[derive(Default)]
struct Watcher {
    seen: Mutex<Vec<Transition>>,
    asked: Mutex<Vec<usize>>,
    ticks: Mutex<usize>,
    /// The node whose tick is replaced, and by what.
    replace: Option<(usize, Status)>,
}

impl TickObserver for Watcher {
    fn transition(&self, t: Transition) {
        self.seen.lock().unwrap().push(t);
    }
    fn pre_tick(&self, index: usize, _: &Blackboard) -> Option<Status> {
        self.asked.lock().unwrap().push(index);
        self.replace.filter(|(i, _)| *i == index).map(|(_, s)| s)
    }
    fn tick_done(&self, _: &Blackboard) {
        *self.ticks.lock().unwrap() += 1;
    }
}

fn run(text: &str, replace: Option<(usize, Status)>) -> (Arc<Watcher>, Executor, ScriptedWorld) {
    let lib = scripted_library();
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    let watcher = Arc::new(Watcher {
        replace,
        ..Watcher::default()
    });
    exec.observe(Some(watcher.clone()));
    exec.record_transitions(true);
    let mut world = ScriptedWorld::new().script(NodeId(2), &[Status::Running, Status::Success]);
    for _ in 0..2 {
        exec.tick(&mut world).unwrap();
    }
    (watcher, exec, world)
}

#[test]
fn the_observer_sees_what_the_record_keeps_as_it_happens() {
    let (watcher, mut exec, _) = run("s( c? a! )", None);
    let recorded = exec.take_transitions();
    assert!(!recorded.is_empty());
    assert_eq!(*watcher.seen.lock().unwrap(), recorded);
    // Asked before each node's tick, in tick order: both ticks run the whole sequence.
    assert_eq!(*watcher.asked.lock().unwrap(), [0, 1, 2, 0, 1, 2]);
    assert_eq!(*watcher.ticks.lock().unwrap(), 2);
}

#[test]
fn a_replacement_status_stands_for_the_tick() {
    let check = |replace: (usize, Status), root: Status, calls: &[LeafCall]| {
        let (_, exec, world) = run("s( c? a! )", Some(replace));
        assert_eq!(exec.report().root, Some(root), "{replace:?}");
        assert_eq!(world.calls, calls, "{replace:?}");
    };
    let c = LeafCall::Check(NodeId(1));
    let (start, resume) = (LeafCall::Start(NodeId(2)), LeafCall::Resume(NodeId(2)));
    // a! replaced by FAILURE: never started.
    check(
        (2, Status::Failure),
        Status::Failure,
        &[c.clone(), c.clone()],
    );
    // The Sequence replaced: nothing under it runs.
    check((0, Status::Success), Status::Success, &[]);
    // RUNNING or SKIPPED do not replace: the node ticks.
    check(
        (2, Status::Running),
        Status::Success,
        &[c.clone(), start, c, resume],
    );
}

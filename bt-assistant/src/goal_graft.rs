//! The goal subtrees one tree has and another lacks: what a parameter part moving to the
//! structure part's best takes along (`[together] keep_goals`, docs/together.md).
//!
//! Why: GP shortens its trees by dropping a goal's subtree while no parameters make it
//! work yet (two_settings' white knife); a parameter search that moves to such a tree could
//! never reach that goal again.

use crate::together::Expansion;
use bt_core::goals::goal_conditions;
use bt_core::prelude::*;

/// A goal condition up to its numbers: behaviour, kind and the objects it names (GP moves
/// a condition's offsets; the goal it stands for is the same).
type GoalKey = (String, LeafKind, Vec<(String, String)>);

fn goal_key(leaf: &Leaf) -> GoalKey {
    let objects = leaf
        .params
        .iter()
        .filter_map(|(k, v)| match v {
            ParamValue::Object(o) => Some((k.clone(), o.clone())),
            _ => None,
        })
        .collect();
    (leaf.behavior.clone(), leaf.kind, objects)
}

fn keys(tree: &BehaviorTree) -> Vec<GoalKey> {
    goal_conditions(tree)
        .iter()
        .filter_map(|id| tree.find(*id).and_then(Node::as_leaf))
        .map(goal_key)
        .collect()
}

/// `target` with every root-level Fallback of `donor` whose goal condition `target` has
/// not appended to `target`'s root Sequence, in `donor`'s order; `target` as it is when
/// its root is no Sequence or nothing is missing. With `expand`, each appended subtree's
/// unguarded conditions are expanded first ([`guarded`]).
pub(crate) fn with_missing_goals(
    target: &BehaviorTree,
    donor: &BehaviorTree,
    expand: Option<&Expansion<'_>>,
) -> BehaviorTree {
    let root = target.root();
    if !matches!(root.kind(), NodeKind::Control(Control::Sequence)) {
        return target.clone();
    }
    let have = keys(target);
    let mut out = target.clone();
    for top in donor.root().children() {
        let goal = match top.kind() {
            NodeKind::Control(Control::Fallback) => top.children().first().and_then(Node::as_leaf),
            _ => None,
        };
        let Some(goal) = goal else { continue };
        if have.contains(&goal_key(goal)) {
            continue;
        }
        let end = out.root().children().len();
        if out.insert(root.id(), end, top.clone()).is_err() {
            return target.clone();
        }
        if let Some(expand) = expand {
            out = guarded(out, end, expand);
        }
    }
    out
}

/// Root child `index` of `tree` with each condition that stands unguarded in a Sequence
/// (not the left child of a Fallback, not under a decorator) replaced by its expansion.
///
/// Why: a goal subtree planned in its own place relies on the state the subtrees before
/// it left: the planned white fork's `robot near "white fork"?` held after the green
/// knife's place, and fails at once after GP's white knife (two_settings, seed 3), so no
/// parameter could make the appended subtree work; with the drive to the fork in front
/// of it, the parameter search has something to tune (docs/together.md).
fn guarded(tree: BehaviorTree, index: usize, expand: &Expansion<'_>) -> BehaviorTree {
    let Some(top) = tree.root().children().get(index) else {
        return tree;
    };
    let mut targets = Vec::new();
    for n in top.preorder() {
        let Some(leaf) = n.as_leaf().filter(|l| l.kind == LeafKind::Condition) else {
            continue;
        };
        let in_sequence = tree
            .parent_of(n.id())
            .and_then(|(p, _)| tree.find(p))
            .is_some_and(|p| {
                matches!(
                    p.kind(),
                    NodeKind::Control(
                        Control::Sequence | Control::SequenceWithMemory | Control::SequenceStar
                    )
                )
            });
        if in_sequence && let Some(sub) = expand(leaf) {
            targets.push((n.id(), sub));
        }
    }
    let mut out = tree.clone();
    for (id, sub) in targets {
        if out.replace(id, sub).is_err() {
            return tree;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::with_missing_goals;
    use bt_core::prelude::*;

    fn tree(text: &str) -> BehaviorTree {
        let origin = Origin::Text("the test".into());
        bt_core::format::string::from_str(text, &NodeLibrary::study(), &origin).expect("a tree")
    }

    #[test]
    fn goals_the_target_lacks_are_appended_and_no_other() {
        let lib = NodeLibrary::study();
        let show = |t: &BehaviorTree| bt_core::format::string::to_string(t, &lib);
        let planned = "s( f( \"a\" in \"bowl\"? s( grasp \"a\"! place \"a\" in \"bowl\"! ) ) \
                       f( \"b\" in \"bowl\"? s( grasp \"b\"! place \"b\" in \"bowl\"! ) ) )";
        let check = |target: &str, want: &str| {
            let got = with_missing_goals(&tree(target), &tree(planned), None);
            assert_eq!(show(&got), show(&tree(want)), "target {target}");
        };
        // b's subtree was dropped: it comes back at the end.
        check(
            "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) )",
            "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) \
             f( \"b\" in \"bowl\"? s( grasp \"b\"! place \"b\" in \"bowl\"! ) ) )",
        );
        // Both goals there (in another order): nothing added.
        check(
            "s( f( \"b\" in \"bowl\"? grasp \"b\"! ) f( \"a\" in \"bowl\"? grasp \"a\"! ) )",
            "s( f( \"b\" in \"bowl\"? grasp \"b\"! ) f( \"a\" in \"bowl\"? grasp \"a\"! ) )",
        );
        // A root that is no Sequence is left as it is.
        check(
            "f( \"a\" in \"bowl\"? grasp \"a\"! )",
            "f( \"a\" in \"bowl\"? grasp \"a\"! )",
        );
    }

    #[test]
    fn a_subtree_taken_along_gets_its_unguarded_conditions_expanded() {
        let lib = NodeLibrary::study();
        let show = |t: &BehaviorTree| bt_core::format::string::to_string(t, &lib);
        // Drives to whatever a `robot near` names; other conditions have no achiever here.
        let expand = |leaf: &Leaf| -> Option<Node> {
            let ParamValue::Object(o) = leaf.params.values().next()? else {
                return None;
            };
            (leaf.behavior == "robot near").then(|| {
                let sub = format!("f( robot near \"{o}\"? move to \"{o}\" (0.0, 0.5) -1.57! )");
                tree(&sub).root().clone()
            })
        };
        let donor = "s( f( \"a\" in \"bowl\"? place \"a\" in \"bowl\"! ) \
                     f( \"b\" in \"bowl\"? s( f( grasped \"b\"? s( robot near \"b\"? grasp \"b\"! ) ) \
                     robot near \"bowl\"? place \"b\" in \"bowl\"! ) ) )";
        let check = |target: &str, want: &str| {
            let got = with_missing_goals(&tree(target), &tree(donor), Some(&expand));
            assert_eq!(show(&got), show(&tree(want)), "target {target}");
        };
        // Both `robot near` of b's subtree stood in a Sequence: each gets its drive; the
        // left child of a Fallback (`grasped "b"?`) and the target's own tree stay.
        check(
            "s( f( \"a\" in \"bowl\"? s( robot near \"a\"? place \"a\" in \"bowl\"! ) ) )",
            "s( f( \"a\" in \"bowl\"? s( robot near \"a\"? place \"a\" in \"bowl\"! ) ) \
             f( \"b\" in \"bowl\"? s( f( grasped \"b\"? s( \
             f( robot near \"b\"? move to \"b\" (0.0, 0.5) -1.57! ) grasp \"b\"! ) ) \
             f( robot near \"bowl\"? move to \"bowl\" (0.0, 0.5) -1.57! ) \
             place \"b\" in \"bowl\"! ) ) )",
        );
        // Nothing taken along: nothing expanded.
        check(
            "s( f( \"b\" in \"bowl\"? grasp \"b\"! ) f( \"a\" in \"bowl\"? grasp \"a\"! ) )",
            "s( f( \"b\" in \"bowl\"? grasp \"b\"! ) f( \"a\" in \"bowl\"? grasp \"a\"! ) )",
        );
    }
}

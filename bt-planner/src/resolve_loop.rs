//! The plan-resolve loop: plan; when an action fails in the planning world, ask a resolver
//! for the missing preconditions, insert them before the failing action, plan again; at
//! most `rounds` rounds, or until the resolver adds nothing new.

use crate::error::PlanError;
use crate::planner::{Plan, Planner, achieves};
use bt_core::format::string::leaf_to_string;
use bt_core::goals::{PlanFailure, Rejected, Resolver};
use bt_core::grammar::locks_kept;
use bt_core::prelude::*;

/// One round of resolution, for users who want to see why the tree looks as it does.
#[derive(Debug, Clone, PartialEq)]
pub struct Round {
    /// 1-based round number.
    pub round: usize,
    /// The failing action (string form).
    pub action: String,
    /// Its failure message.
    pub message: String,
    /// Conditions inserted before it (string form).
    pub inserted: Vec<String>,
    /// Lines of the resolver's answer that were refused, with reasons.
    pub rejected: Vec<Rejected>,
}

/// The outcome of planning with resolution.
#[derive(Debug, Clone, PartialEq)]
pub struct Resolved {
    /// The final tree (the seed when locked nodes could not be kept).
    pub tree: BehaviorTree,
    /// The last plan.
    pub plan: Plan,
    /// Every resolution round.
    pub rounds: Vec<Round>,
    /// Why the seed was returned unchanged, if it was.
    pub kept_seed: Option<String>,
}

/// Plans `seed`, resolving failed actions with `resolver` (none: plain planning).
/// `held` reads the held object from a world after a tick; `goals` are the goal conditions
/// in the string form, passed on to the resolver.
#[allow(
    clippy::too_many_arguments,
    reason = "each argument is one independent role"
)]
pub fn plan_and_resolve<W: World>(
    planner: &Planner<'_>,
    seed: &BehaviorTree,
    make_world: &mut dyn FnMut() -> W,
    held: &dyn Fn(&W) -> Option<String>,
    mut resolver: Option<&mut dyn Resolver>,
    scene: &SceneInfo,
    goals: &[String],
) -> Result<Resolved, PlanError> {
    let library = planner.library();
    let mut rounds = Vec::new();
    // (failing action, condition) pairs already inserted: the planner may turn an inserted
    // condition into its action, so the tree alone does not show it was tried.
    let mut tried: Vec<(String, String)> = Vec::new();
    let mut plan = planner.plan(seed, make_world)?;
    for round in 1..=planner.params().rounds {
        let (Some(failure), Some(resolver)) = (plan.failure.clone(), resolver.as_deref_mut())
        else {
            break;
        };
        if plan.status == Some(Status::Success) {
            break;
        }
        // Replay the tree once to see what the robot holds when the action fails.
        let mut world = make_world();
        Executor::new(&plan.tree, library)?.tick(&mut world)?;
        let question = PlanFailure {
            action: failure.action.clone(),
            message: failure.message.clone(),
            held: held(&world),
            goals: goals.to_vec(),
        };
        let proposal = resolver
            .resolve(&question, scene)
            .map_err(|e| PlanError::Resolver {
                round,
                message: e.to_string(),
            })?;
        let action = leaf_to_string(&failure.action, library);
        let fresh: Vec<Node> = proposal
            .conditions
            .iter()
            .filter(|c| {
                condition_text(c, library)
                    .is_none_or(|t| !tried.iter().any(|(a, done)| *a == action && *done == t))
            })
            .cloned()
            .collect();
        let at = insertion_point(&plan.tree, failure.id, &question, &fresh, library);
        let (tree, inserted) = insert_before(&plan.tree, at, &fresh, library)?;
        tried.extend(inserted.iter().map(|t| (action.clone(), t.clone())));
        rounds.push(Round {
            round,
            action,
            message: failure.message,
            inserted: inserted.clone(),
            rejected: proposal.rejected,
        });
        if inserted.is_empty() {
            break; // nothing new: more rounds would ask the same question
        }
        plan = planner.plan(&tree, make_world)?;
    }
    if !locks_kept(&plan.tree, seed) {
        let reason = "the plan could not keep every locked node in order at its depth".to_string();
        return Ok(Resolved {
            tree: seed.clone(),
            plan,
            rounds,
            kept_seed: Some(reason),
        });
    }
    Ok(Resolved {
        tree: plan.tree.clone(),
        plan,
        rounds,
        kept_seed: None,
    })
}

fn condition_text(node: &Node, library: &NodeLibrary) -> Option<String> {
    match node.kind() {
        NodeKind::Leaf(l) if l.kind == LeafKind::Condition => Some(leaf_to_string(l, library)),
        NodeKind::Decorator(Decorator::Inverter) => node
            .children()
            .first()
            .and_then(Node::as_leaf)
            .map(|l| format!("~{}", leaf_to_string(l, library))),
        _ => None,
    }
}

/// Where the resolver's conditions go: before the failing action (the study's rule), except
/// when the robot holds an object at the failure and every condition is about another
/// object and needs the hand (a grasp, or an action needing something grasped, in the
/// library): then before the top-level subtree the action belongs to (the lid must come off
/// the bin before the paper is picked up, not while it is held). Inserted before the action,
/// such a condition fails with "Another object was already grasped" round after round
/// (measured on lidded_bin: six nested copies, no goal).
fn insertion_point(
    tree: &BehaviorTree,
    id: NodeId,
    failure: &PlanFailure,
    conditions: &[Node],
    library: &NodeLibrary,
) -> NodeId {
    let Some(held) = failure.held.as_deref() else {
        return id;
    };
    let leaves: Vec<&Leaf> = conditions
        .iter()
        .filter_map(|c| {
            c.as_leaf()
                .or_else(|| c.children().first().and_then(Node::as_leaf))
        })
        .collect();
    let about_held = leaves
        .iter()
        .any(|l| l.params.values().any(|v| v.as_object() == Some(held)));
    // Needs the hand: a grasp, or achieved by an action that needs something grasped.
    let needs_hand = |l: &&Leaf| {
        l.behavior == "grasped"
            || library.achievers(&l.behavior).iter().any(|a| {
                a.preconditions
                    .iter()
                    .any(|p| p.behavior == "grasped" && !p.negated)
            })
    };
    if about_held || leaves.is_empty() || !leaves.iter().all(needs_hand) {
        return id;
    }
    // The ancestor whose parent is the root: the goal's subtree.
    let root = tree.root().id();
    let mut node = id;
    while let Some((parent, _)) = tree.parent_of(node) {
        if parent == root {
            return node;
        }
        node = parent;
    }
    id
}

/// Inserts the new `conditions` (leaves or negated leaves) before node `id`, skipping any
/// its Sequence already has or the action right before achieves; returns the tree and what
/// was inserted.
fn insert_before(
    tree: &BehaviorTree,
    id: NodeId,
    conditions: &[Node],
    library: &NodeLibrary,
) -> Result<(BehaviorTree, Vec<String>), PlanError> {
    let mut t = tree.clone();
    let Some((parent, index)) = t.parent_of(id) else {
        return Ok((t, Vec::new()));
    };
    // Inside a locked node nothing is inserted: the user's subtree is kept as it is.
    if t.is_protected(parent) || t.is_protected(id) {
        return Ok((t, Vec::new()));
    }
    let parent_is_sequence = t
        .find(parent)
        .is_some_and(|p| matches!(p.kind(), NodeKind::Control(Control::Sequence)));
    let present: Vec<String> = if parent_is_sequence {
        t.find(parent)
            .map(|p| {
                p.children()
                    .iter()
                    .filter_map(|c| condition_text(c, library))
                    .collect()
            })
            .unwrap_or_default()
    } else {
        Vec::new()
    };
    // What the action right before achieves holds there too: inserting it would be
    // expanded into a second copy of that action (measured on two_settings: `move to
    // "white plate"` twice in a row).
    let before = index
        .checked_sub(1)
        .and_then(|i| t.find(parent)?.children().get(i)?.as_leaf().cloned())
        .filter(|l| parent_is_sequence && l.kind == LeafKind::Action);
    let new: Vec<(&Node, String)> = conditions
        .iter()
        .filter_map(|c| condition_text(c, library).map(|s| (c, s)))
        .filter(|(_, s)| !present.contains(s))
        .filter(|(c, _)| {
            !before
                .as_ref()
                .zip(c.as_leaf())
                .is_some_and(|(a, cl)| achieves(library, a, cl))
        })
        .collect();
    if new.is_empty() {
        return Ok((t, Vec::new()));
    }
    let inserted: Vec<String> = new.iter().map(|(_, s)| s.clone()).collect();
    if parent_is_sequence {
        for (k, (node, _)) in new.iter().enumerate() {
            t.insert(parent, index + k, (*node).clone())?;
        }
    } else {
        let action = t
            .find(id)
            .cloned()
            .ok_or_else(|| CoreError::Edit(format!("no node {id}")))?;
        let mut children: Vec<Node> = new.iter().map(|(n, _)| (*n).clone()).collect();
        children.push(action);
        t.replace(id, Node::sequence(children))?;
    }
    Ok((t, inserted))
}

//! Talking to the assistant while editing (issue 12, item 7), offline: a small rule set
//! turns a sentence into goal reordering ("move the red cube first"), locks ("don't touch
//! the glass"), a parameter kept ("keep the knife's angle") or a nudged goal ("put the fork
//! a bit further left"). A language model for the rest is future work.

use bt_core::goals::SceneInfo;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};

/// How far "a bit" moves a goal, metres.
pub const NUDGE: f64 = 0.05;

/// What a sentence asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum Request {
    /// Achieve the goal of `object` before the others.
    First {
        /// The object.
        object: String,
    },
    /// Lock what concerns `object` (its goal's subtree).
    Keep {
        /// The object.
        object: String,
    },
    /// Lock the actions that set `object`'s angle.
    KeepAngle {
        /// The object.
        object: String,
    },
    /// Move `object`'s goal by `offset` (world frame, metres).
    Nudge {
        /// The object.
        object: String,
        /// The planar shift.
        offset: [f64; 2],
    },
}

/// The scene object a sentence names (the longest name it contains).
fn object_in(text: &str, scene: &SceneInfo) -> Option<String> {
    scene
        .objects
        .iter()
        .map(|o| o.name.as_str())
        .filter(|n| text.contains(&n.to_lowercase()))
        .max_by_key(|n| n.len())
        .map(str::to_string)
}

/// The request in `text`, or why it is not understood.
pub fn parse(text: &str, scene: &SceneInfo) -> Result<Request, String> {
    let t = text.to_lowercase().replace(['\'', '’'], " ");
    let object =
        object_in(&t, scene).ok_or_else(|| format!("{text:?} names no object of the scene"))?;
    let has = |words: &[&str]| words.iter().any(|w| t.contains(w));
    if has(&[" first", "before the others", "start with"]) {
        return Ok(Request::First { object });
    }
    if has(&["angle", "rotation", "orientation", "turn"]) && has(&["keep", "don t change", "leave"])
    {
        return Ok(Request::KeepAngle { object });
    }
    if has(&["don t touch", "do not touch", "keep", "leave", "lock"]) {
        return Ok(Request::Keep { object });
    }
    let [rx, ry] = scene.right;
    let [fx, fy] = scene.front;
    let direction = if has(&[" left"]) {
        Some([-rx, -ry])
    } else if has(&[" right"]) {
        Some([rx, ry])
    } else if has(&["front", "closer", "nearer"]) {
        Some([fx, fy])
    } else if has(&["behind", "back", "further away", "farther"]) {
        Some([-fx, -fy])
    } else {
        None
    };
    match direction {
        Some([x, y]) if x.hypot(y) > 0.0 => {
            let n = x.hypot(y);
            Ok(Request::Nudge {
                object,
                offset: [NUDGE * x / n, NUDGE * y / n],
            })
        }
        _ => Err(format!(
            "{text:?}: understood are \"... X first\", \"don't touch X\", \"keep X's angle\" \
             and \"put X a bit further left / right / in front / behind\""
        )),
    }
}

/// The object a goal condition or a leaf acts on.
pub(crate) fn target(leaf: &Leaf) -> Option<&str> {
    leaf.params
        .get("target_object")
        .and_then(ParamValue::as_object)
}

/// Whether any leaf of `node`'s subtree acts on `object`.
fn concerns(node: &Node, object: &str) -> bool {
    node.preorder()
        .iter()
        .any(|n| n.as_leaf().and_then(target) == Some(object))
}

/// The goals with `object`'s goal first; `None` when no goal concerns it.
pub(crate) fn first(goals: &BehaviorTree, object: &str) -> Option<BehaviorTree> {
    let kids = goals.root().children();
    let k = kids.iter().position(|c| concerns(c, object))?;
    let mut order: Vec<usize> = (0..kids.len()).collect();
    order.remove(k);
    order.insert(0, k);
    let mut out = goals.clone();
    out.reorder_children(goals.root().id(), &order).ok()?;
    Some(out)
}

/// The goals with `object`'s `at pos` goal moved by `offset`.
pub(crate) fn nudged(
    goals: &BehaviorTree,
    object: &str,
    offset: [f64; 2],
    library: &NodeLibrary,
) -> Option<BehaviorTree> {
    let node = goals.root().preorder().into_iter().find(|n| {
        n.as_leaf()
            .is_some_and(|l| l.behavior == "at pos" && target(l) == Some(object))
    })?;
    let ParamValue::Vec3(mut v) = node.as_leaf()?.params.get("offset")?.clone() else {
        return None;
    };
    v[0] = ((v[0] + offset[0]) * 1000.0).round() / 1000.0;
    v[1] = ((v[1] + offset[1]) * 1000.0).round() / 1000.0;
    let mut out = goals.clone();
    out.set_param(library, node.id(), "offset", ParamValue::Vec3(v))
        .ok()?;
    Some(out)
}

/// `tree` with every root-level subtree about `object` locked (only its actions with an
/// angle when `angle_only`); the ids locked.
pub(crate) fn locked(
    tree: &BehaviorTree,
    object: &str,
    angle_only: bool,
) -> (BehaviorTree, Vec<NodeId>) {
    let mut out = tree.clone();
    let ids: Vec<NodeId> = if angle_only {
        tree.root()
            .preorder()
            .into_iter()
            .filter(|n| {
                n.as_leaf().is_some_and(|l| {
                    l.kind == LeafKind::Action
                        && target(l) == Some(object)
                        && l.params.contains_key("angle")
                })
            })
            .map(Node::id)
            .collect()
    } else {
        tree.root()
            .children()
            .iter()
            .filter(|c| concerns(c, object))
            .map(Node::id)
            .collect()
    };
    for id in &ids {
        let _ = out.set_locked(*id, true);
    }
    (out, ids)
}

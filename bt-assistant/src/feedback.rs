//! Talking to the assistant while editing: a sentence becomes goal
//! reordering ("move the red cube first"), locks ("don't touch the glass"), a parameter
//! kept ("keep the knife's angle") or a nudged goal ("put the fork a bit further left").
//! A language model reads it when one is configured ([`feedback_request`],
//! [`read_answer`]); a small offline rule set ([`parse`]) covers the same four kinds.

use bt_core::goals::SceneInfo;
use bt_core::prelude::*;
use bt_core::text::clip;
use serde::{Deserialize, Serialize};

/// How far "a bit" moves a goal, metres.
pub(crate) const NUDGE: f64 = 0.05;

/// What a sentence asks for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "kind", rename_all = "snake_case")]
#[non_exhaustive]
pub enum FeedbackRequest {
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
pub fn parse_feedback(text: &str, scene: &SceneInfo) -> Result<FeedbackRequest, String> {
    let t = text.to_lowercase().replace(['\'', '’'], " ");
    let object = object_in(&t, scene)
        .ok_or_else(|| format!("{:?} names no object of the scene", clip(text)))?;
    let has = |words: &[&str]| words.iter().any(|w| t.contains(w));
    if has(&[" first", "before the others", "start with"]) {
        return Ok(FeedbackRequest::First { object });
    }
    if has(&["angle", "rotation", "orientation", "turn"]) && has(&["keep", "don t change", "leave"])
    {
        return Ok(FeedbackRequest::KeepAngle { object });
    }
    if has(&["don t touch", "do not touch", "keep", "leave", "lock"]) {
        return Ok(FeedbackRequest::Keep { object });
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
            Ok(FeedbackRequest::Nudge {
                object,
                offset: [NUDGE * x / n, NUDGE * y / n],
            })
        }
        _ => Err(format!(
            "{:?}: understood are \"... X first\", \"don't touch X\", \"keep X's angle\" \
             and \"put X a bit further left / right / in front / behind\"",
            clip(text)
        )),
    }
}

/// The request asking a language model what `text` wants, given the goals (string form).
#[cfg(feature = "llm")]
#[cfg(feature = "llm")]
pub(crate) fn feedback_request(
    text: &str,
    goals: &[String],
    scene: &SceneInfo,
) -> bt_llm::ChatRequest {
    let objects: Vec<String> = scene
        .objects
        .iter()
        .map(|o| format!("\"{}\"", o.name))
        .collect();
    let [rx, ry] = scene.right;
    let [fx, fy] = scene.front;
    let user = format!(
        "A person editing a robot's behaviour tree says: {text:?}\n\
Objects: {}\nGoals, in order: {}\nRight is the direction ({rx}, {ry}); towards the viewer is ({fx}, {fy}).\n\n\
Say what they want as one JSON object, one of:\n\
{{\"kind\": \"first\", \"object\": O}}  achieve O's goal before the others\n\
{{\"kind\": \"keep\", \"object\": O}}  do not change what the tree does with O\n\
{{\"kind\": \"keep_angle\", \"object\": O}}  do not change O's angle\n\
{{\"kind\": \"nudge\", \"object\": O, \"offset\": [dx, dy]}}  move O's goal by (dx, dy) metres; \"a bit\" is {NUDGE} m\n\
O is an object name from the list. Answer with the JSON object only.",
        objects.join(", "),
        if goals.is_empty() {
            "none yet".to_string()
        } else {
            goals.join(" ")
        }
    );
    bt_llm::ChatRequest {
        messages: vec![
            bt_llm::Message::system(
                "You turn a person's feedback on a robot program into one structured request.",
            ),
            bt_llm::Message::user(user),
        ],
        temperature: bt_llm::TEMPERATURE,
    }
}

/// The request in a model's answer: the first JSON object in it, of a known kind, naming an
/// object of the scene, with a finite offset of at most 0.5 m; or why not.
#[cfg(feature = "llm")]
pub(crate) fn read_answer(answer: &str, scene: &SceneInfo) -> Result<FeedbackRequest, String> {
    let clipped = bt_core::text::clip(answer);
    let (Some(a), Some(b)) = (answer.find('{'), answer.rfind('}')) else {
        return Err(format!("no JSON object in the answer: {clipped}"));
    };
    let request: FeedbackRequest = serde_json::from_str(answer.get(a..=b).unwrap_or_default())
        .map_err(|e| format!("{e} in the answer: {clipped}"))?;
    let object = match &request {
        FeedbackRequest::First { object }
        | FeedbackRequest::Keep { object }
        | FeedbackRequest::KeepAngle { object }
        | FeedbackRequest::Nudge { object, .. } => object,
    };
    if !scene.objects.iter().any(|o| o.name == *object) {
        return Err(format!(
            "the answer names {object:?}, which is not in the scene"
        ));
    }
    if let FeedbackRequest::Nudge { offset, .. } = &request
        && !offset.iter().all(|v| v.is_finite() && v.abs() <= 0.5)
    {
        return Err(format!(
            "the answer's offset {offset:?} is not a nudge (at most 0.5 m)"
        ));
    }
    Ok(request)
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

//! What the words between two objects say: the phrase lists of the offline goal parser and
//! the goal each relation gives (docs/algorithms.md, "Goal translator").

use super::words::{distance, has_any, rotation};
use super::{DEFAULT_DISTANCE, at_pos, obj};
use bt_core::goals::{SceneInfo, SceneObject};
use bt_core::prelude::*;

pub(super) const LEFT: [&str; 1] = ["left"];
pub(super) const RIGHT: [&str; 1] = ["right"];
pub(super) const BEHIND: [&str; 6] = [
    "behind",
    "far side",
    "at the back of",
    "in back of",
    "beyond",
    "other side",
];
pub(super) const FRONT: [&str; 3] = ["in front of", "front", "near side"];
pub(super) const BESIDE: [&str; 2] = ["beside", "next to"];
pub(super) const UNDER: [&str; 4] = ["under", "below", "beneath", "underneath"];
pub(super) const ABOVE: [&str; 1] = ["above"];
pub(super) const ON: [&str; 6] = ["on", "onto", "on top of", "atop", "upon", "on top"];
pub(super) const IN: [&str; 4] = ["in", "into", "inside", "within"];
pub(super) const OFF: [&str; 3] = ["off", "away from", "from"];
pub(super) const TOWER: [&str; 9] = [
    "tower",
    "stack",
    "pile",
    "on top of each other",
    "at the bottom",
    "at the base",
    "at the very top",
    "highest",
    "lowest",
];
pub(super) const GRASP: [&str; 7] = [
    "hold",
    "holding",
    "grasp",
    "grasped",
    "pick up",
    "grab",
    "picked up",
];
pub(super) const NEAR: [&str; 6] = [
    "near",
    "go to",
    "drive to",
    "move to",
    "robot at",
    "go over to",
];
pub(super) const PRONOUNS: [&str; 7] = [
    "which", "that one", "this one", "its", "their", "it", "that",
];

/// Words that say the objects named stay as they are: no goal.
pub(super) const LEFT_AS_IS: [&str; 7] = [
    "where it is",
    "where they are",
    "stays put",
    "stay put",
    "as it is",
    "as they are",
    "stays where",
];

/// Whether `words` hold a relation between two objects (on, under, left of, in...).
pub(super) fn relation_words(words: &str) -> bool {
    [
        &ON[..],
        &UNDER,
        &ABOVE,
        &IN,
        &LEFT,
        &RIGHT,
        &BEHIND,
        &FRONT,
        &BESIDE,
    ]
    .iter()
    .any(|list| has_any(words, list))
}

/// What the words between two objects say.
pub(super) enum Relation {
    /// A goal; `stacking` when one object ends up on (or under) the other.
    Goal { leaf: Leaf, stacking: bool },
    /// "take the green cube off the blue cube": a step, not a goal.
    Removal,
    /// No relation read, with the reason.
    None(String),
}

/// Words that keep a named object out of the goal that follows.
pub(super) const LEFT_ALONE: [&str; 6] = ["leave", "alone", "stay", "not", "except", "keep"];

pub(super) fn inside(a: &str, b: &str) -> Leaf {
    Leaf::condition(
        "in",
        [("target_object", obj(a)), ("relative_object", obj(b))],
    )
}

pub(super) fn stack_height(a: &SceneObject, b: &SceneObject) -> f64 {
    a.half_extents[2] + b.half_extents[2]
}

/// A direction on the floor ("left of", "behind"...) in the words, as an offset.
pub(super) fn direction(words: &str, scene: &SceneInfo, d: f64) -> Option<[f64; 3]> {
    let (r, f) = (scene.right, scene.front);
    let dir = |v: [f64; 2], s: f64| [s * v[0] * d, s * v[1] * d, 0.0];
    if has_any(words, &BEHIND) {
        Some(dir(f, -1.0))
    } else if has_any(words, &FRONT) {
        Some(dir(f, 1.0))
    } else if has_any(words, &LEFT) {
        Some(dir(r, -1.0))
    } else if has_any(words, &RIGHT) || has_any(words, &BESIDE) {
        Some(dir(r, 1.0))
    } else {
        None
    }
}

/// The relation of `a` to `b` given the words between them and, for "the plate's left",
/// the words after `b`.
pub(super) fn relation(
    between: &str,
    tail: &str,
    clause: &str,
    a: &SceneObject,
    b: &SceneObject,
    scene: &SceneInfo,
) -> Relation {
    let d = distance(clause);
    let yaw = rotation(clause).unwrap_or(0.0);
    let goal = |leaf, stacking| Relation::Goal { leaf, stacking };
    let possessive = tail.strip_prefix("'s ").unwrap_or("");
    let words = format!("{between} {possessive}");
    if let Some(off) = direction(&words, scene, d.unwrap_or(DEFAULT_DISTANCE)) {
        return goal(at_pos(&a.name, &b.name, off, yaw), false);
    }
    if has_any(between, &UNDER) {
        if !b.movable {
            return Relation::None(format!("{:?} cannot be moved onto {:?}", b.name, a.name));
        }
        return goal(
            at_pos(&b.name, &a.name, [0.0, 0.0, stack_height(b, a)], 0.0),
            true,
        );
    }
    if has_any(between, &ABOVE) {
        let up = d.unwrap_or_else(|| stack_height(a, b));
        return goal(at_pos(&a.name, &b.name, [0.0, 0.0, up], yaw), true);
    }
    if has_any(between, &OFF) {
        return Relation::Removal;
    }
    if has_any(between, &IN) {
        if !b.container {
            return Relation::None(format!("{:?} is not a container", b.name));
        }
        return goal(inside(&a.name, &b.name), false);
    }
    if has_any(between, &ON) {
        return goal(
            at_pos(&a.name, &b.name, [0.0, 0.0, stack_height(a, b)], yaw),
            true,
        );
    }
    if has_any(between, &["at"]) {
        return goal(at_pos(&a.name, &b.name, [0.0; 3], yaw), false);
    }
    // "get the ball to the goal area", "paper: green bin", "paper green".
    let plain = between.trim().trim_matches([':', '-', ' ']).trim();
    if b.container && (plain.is_empty() || has_any(between, &["to", "over to", "goes to"])) {
        return goal(inside(&a.name, &b.name), false);
    }
    Relation::None(
        "no relation between the two objects (in, on, under, left of, right of, behind, in front of, beside)"
            .into(),
    )
}

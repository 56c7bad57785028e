//! Headings ("set the table:", "into the green bin:", "a tower on the pad, bottom to top:"):
//! what the words before a colon say about the clauses after it.

use super::at_pos;
use super::goal_parser::Reading;
use super::relations::{IN, ON, TOWER, stack_height};
use super::words::{has_any, mentions, rotation};
use bt_core::goals::SceneInfo;
use bt_core::prelude::*;

/// Splits off a heading: the words before a colon when they name no movable object (and
/// are not just an object's name, as in "green bin: paper"). Returns the body and the
/// heading.
pub(super) fn without_heading<'t>(
    text: &'t str,
    aliases: &[(String, usize)],
    scene: &SceneInfo,
) -> (&'t str, Option<&'t str>) {
    let Some((head, rest)) = text.split_once(':') else {
        return (text, None);
    };
    let lower = head.to_lowercase();
    let named = mentions(&lower, aliases);
    let label_only = !named.is_empty() && {
        let mut left = lower.clone();
        for m in named.iter().rev() {
            left.replace_range(m.start..m.end, "");
        }
        left.split_whitespace().all(|w| w == "the")
    };
    if label_only || named.iter().any(|m| scene.objects[m.object].movable) {
        (text, None)
    } else {
        (rest, Some(head.trim()))
    }
}

impl Reading<'_> {
    /// Reads a heading for the body: one fixed object named is the container the bare
    /// names go in ("into the green bin:"), the tower's support ("a tower on the pad:") or
    /// what "its" means ("the plate is the centre:"); a rotation for "all" ("all cutlery
    /// turned half a turn:") is returned, to turn every "at pos" goal at the end.
    pub(super) fn heading(&mut self, head: &str, aliases: &[(String, usize)]) -> Option<f64> {
        let lower = head.to_lowercase();
        let named = mentions(&lower, aliases);
        let mut read = "ignored";
        if let [m] = named.as_slice() {
            let o = &self.scene.objects[m.object];
            if o.container && has_any(&lower, &IN) {
                self.holds = Some(m.object);
                read = "the container of the names after it";
            } else if has_any(&lower, &TOWER) || has_any(&lower, &ON) {
                self.base = Some(m.object);
                self.tower = true;
                read = "the support of the tower";
            } else {
                self.last_relative = Some(m.object);
                read = "what the pronouns after it refer to";
            }
        }
        let turn = rotation(&lower)
            .filter(|_| has_any(&lower, &["all", "each", "every", "both", "everything"]));
        if turn.is_some() {
            read = "a rotation of every goal";
        }
        self.p.reasoning = format!("offline parser; heading {head:?}: {read}");
        turn
    }

    /// A tower with a named support ("build a tower on the pad: red, blue..."): its bottom
    /// item, the one stacking goals stand on and which stands on nothing, goes on the
    /// support unless a goal places it already.
    pub(super) fn tower_base(&mut self) {
        let Some(base) = self.base else { return };
        let stacks = self.stacking_pairs();
        let placed = |name: &str| {
            self.p
                .conditions
                .iter()
                .filter_map(Node::as_leaf)
                .any(|l| l.behavior == "at pos" && l.object("target_object") == Some(name))
        };
        let movable = |name: &str| {
            self.scene
                .objects
                .iter()
                .any(|o| o.name == name && o.movable)
        };
        let mut bottoms: Vec<&str> = stacks
            .iter()
            .map(|(_, lower)| lower.as_str())
            .filter(|l| movable(l) && !placed(l))
            .collect();
        bottoms.dedup();
        if let [bottom] = bottoms.as_slice()
            && let Some(b) = self.scene.objects.iter().find(|o| o.name == *bottom)
        {
            let support = &self.scene.objects[base];
            let leaf = at_pos(
                &b.name,
                &support.name,
                [0.0, 0.0, stack_height(b, support)],
                0.0,
            );
            self.p.conditions.push(Node::leaf(leaf));
        }
    }

    /// (upper, lower) of each stacking goal.
    fn stacking_pairs(&self) -> Vec<(String, String)> {
        self.p
            .conditions
            .iter()
            .filter_map(super::order::stacked)
            .map(|(u, l)| (u.to_string(), l.to_string()))
            .collect()
    }
}

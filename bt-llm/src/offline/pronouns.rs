//! Pronouns: which object "it", "that", "its" and "which" stand for, and when two
//! readings are possible, the ambiguity reported.

use super::goal_parser::Reading;
use super::relations::{ABOVE, IN, ON, UNDER, direction};
use super::words::{Mention, has_any};
use bt_core::goals::Ambiguity;
use bt_core::prelude::*;

impl Reading<'_> {
    /// The object a pronoun at `at` stands for, given the names of its clause; `None` when
    /// it stands for none or for an object the clause names anyway. A reading chosen over
    /// another equally possible one is reported in `Proposal::ambiguous`.
    pub(super) fn pronoun(
        &mut self,
        clause: &str,
        word: &str,
        at: usize,
        named: &[Mention],
    ) -> Option<usize> {
        let (chosen, other) = self.referent(clause, word, at, named);
        let r = chosen.filter(|r| named.iter().all(|m| m.object != *r))?;
        if let Some(o) = other.filter(|o| *o != r && named.iter().all(|m| m.object != *o)) {
            let name = |i: usize| format!("{word:?} as {:?}", self.scene.objects[i].name);
            self.p.ambiguous.push(Ambiguity {
                line: clause.to_string(),
                chosen: name(r),
                alternatives: vec![name(o)],
            });
        }
        Some(r)
    }

    /// The reading of a pronoun, and a second one where the words allow it. "which": the
    /// last name; "its", "their": the last object placed relative to ("the knife on its
    /// right"); before the clause's names: the last object placed ("put it in the bowl");
    /// in a stacking clause: the top of the stack; otherwise the last relative object,
    /// certain only when the clause repeats the previous goal's kind of relation ("the fork
    /// left of the plate and the knife right of it").
    fn referent(
        &self,
        clause: &str,
        word: &str,
        at: usize,
        named: &[Mention],
    ) -> (Option<usize>, Option<usize>) {
        if word == "which" {
            return (self.last_named, None);
        }
        if word == "its" || word == "their" {
            return (self.last_relative.or(self.last_target), None);
        }
        let before_names = named.first().is_none_or(|m| at < m.start);
        let stacking = has_any(clause, &ON) || has_any(clause, &UNDER) || has_any(clause, &ABOVE);
        if before_names {
            (self.last_target, None)
        } else if stacking {
            (self.stack_top.or(self.last_target), None)
        } else {
            let parallel =
                direction(clause, self.scene, 1.0).is_some() && self.last_was_direction();
            // "put the paper in it": only a container can be meant.
            let fits = |i: &usize| !has_any(clause, &IN) || self.scene.objects[*i].container;
            let other = self.last_target.filter(|o| !parallel && fits(o));
            (self.last_relative, other)
        }
    }

    /// Whether the last goal places an object on the floor beside another (left of,
    /// behind...).
    fn last_was_direction(&self) -> bool {
        self.p.conditions.last().and_then(Node::as_leaf).is_some_and(|l| {
            l.behavior == "at pos"
                && matches!(l.params.get("offset"), Some(ParamValue::Vec3([_, _, z])) if *z == 0.0)
        })
    }
}

//! The offline goal parser (docs/algorithms.md, "Goal translator"), over the scene's object
//! names: the text is cut into clauses, each clause's names (and pronouns, resolved to an
//! earlier name) give a target and a relative object, and the words between them the
//! relation. What it cannot read goes to `Proposal::unparsed`, never guessed.

use super::coverage::{report_unread, study_vocabulary};
use super::heading::without_heading;
use super::order::{bottom_first, stacked};
use super::relations::{
    GRASP, IN, LEFT_ALONE, LEFT_AS_IS, NEAR, ON, PRONOUNS, Relation, TOWER, direction, inside,
    relation, relation_words, stack_height,
};
use super::words::{
    BOTTOM_UP, Mention, TOP_DOWN, aliases, clauses, find_any, has_any, mentions, rotation,
};
use super::{at_pos, obj};
use bt_core::goals::{Ambiguity, GoalTranslator, Proposal, Rejected, SceneInfo, SceneObject};
use bt_core::prelude::*;

/// Plain English over the scene's object names: stacks and towers in any order of
/// description, pronouns, directions with distances, rotations for one goal or several
/// ("both", "each"), and containers named either way round ("the bowl gets the cube").
#[derive(Debug, Clone, Default)]
pub struct OfflineGoalParser;

/// The state of one translation, clause by clause.
pub(super) struct Reading<'a> {
    pub(super) scene: &'a SceneInfo,
    pub(super) p: Proposal,
    /// The object last placed or picked: what "put it in the bowl" moves.
    pub(super) last_target: Option<usize>,
    /// The object last placed relative to: what "the knife right of it" refers to.
    pub(super) last_relative: Option<usize>,
    /// The object last named: what "which" refers to.
    pub(super) last_named: Option<usize>,
    /// The top of the stack being described: what "blue on it" goes on.
    pub(super) stack_top: Option<usize>,
    /// A tower described item by item; `Some(true)` from the top down.
    pub(super) tower: bool,
    pub(super) top_down: Option<bool>,
    /// Objects named alone ("the fork and the knife both turned..."), waiting for words:
    /// (object, clause, sentence).
    pub(super) bare: Vec<(usize, String, usize)>,
    /// Whether the text says in which order a tower is told (top, bottom, first...).
    pub(super) ordered: bool,
    /// The sentence of the clause being read, from 0.
    pub(super) sentence: usize,
    /// The container of the last "the bin should contain the paper" clause: where "and the
    /// can" goes.
    pub(super) holds: Option<usize>,
    /// What a tower stands on ("a tower on the pad"): its bottom item is placed on it.
    pub(super) base: Option<usize>,
    /// A "pick up X" step and the index of its condition, dropped once X is placed.
    pub(super) grasp: Option<(usize, usize)>,
    /// Conditions whose rotation is not yet given ("each turned half a turn").
    pub(super) unturned_from: usize,
}

impl Reading<'_> {
    fn object(&self, i: usize) -> &SceneObject {
        &self.scene.objects[i]
    }

    pub(super) fn unparsed(&mut self, line: &str, reason: String) {
        self.p.unparsed.push(Rejected {
            line: line.to_string(),
            reason,
        });
    }

    fn push(&mut self, leaf: Leaf) {
        let target = leaf.object("target_object").map(str::to_string);
        if let (Some((i, k)), Some(t)) = (self.grasp, &target)
            && self.scene.objects[i].name == *t
            && k < self.p.conditions.len()
        {
            // "pick up the ball and put it in the bin": the grasp was a step.
            self.p.conditions.remove(k);
            self.grasp = None;
            self.unturned_from = self.unturned_from.min(self.p.conditions.len());
        }
        if let Some(t) = &target {
            self.bare
                .retain(|(i, _, _)| self.scene.objects[*i].name != *t);
        }
        self.p.conditions.push(Node::leaf(leaf));
    }

    /// Sets the yaw of the last "at pos" goal of each object; false if one has none.
    pub(super) fn turn(&mut self, objects: &[usize], yaw: f64) -> bool {
        let mut all = true;
        for &i in objects {
            let name = &self.scene.objects[i].name;
            let goal = self.p.conditions.iter_mut().rev().find(|c| {
                c.as_leaf().is_some_and(|l| {
                    l.behavior == "at pos" && l.object("target_object") == Some(name.as_str())
                })
            });
            match goal.and_then(|c| c.as_leaf().cloned().map(|l| (c, l))) {
                Some((c, mut l)) => {
                    l.params.insert("angle".into(), ParamValue::Angle(yaw));
                    *c = Node::leaf(l);
                }
                None => all = false,
            }
        }
        all
    }

    pub(super) fn targets_of_at_pos(&self, from: usize) -> Vec<usize> {
        self.p.conditions[from.min(self.p.conditions.len())..]
            .iter()
            .filter_map(Node::as_leaf)
            .filter(|l| l.behavior == "at pos")
            .filter_map(|l| l.object("target_object"))
            .filter_map(|t| self.scene.objects.iter().position(|o| o.name == t))
            .collect()
    }

    /// A clause naming no object: a rotation for earlier goals, a tower's heading, or words
    /// not understood.
    fn no_object(&mut self, clause: &str, pronoun: bool) {
        if let Some(yaw) = rotation(clause) {
            let n = self.p.conditions.len();
            let objects = if has_any(clause, &["both"]) {
                let t = self.targets_of_at_pos(0);
                t[t.len().saturating_sub(2)..].to_vec()
            } else if has_any(clause, &["each", "all", "every", "all of them"]) {
                self.targets_of_at_pos(self.unturned_from)
            } else if pronoun && let Some(t) = self.last_target {
                vec![t]
            } else {
                self.targets_of_at_pos(n.saturating_sub(1))
            };
            let mut objects: Vec<usize> = objects;
            objects.extend(self.bare.drain(..).map(|(i, _, _)| i));
            if objects.is_empty() || !self.turn(&objects, yaw) {
                self.unparsed(
                    clause,
                    "a rotation with no \"at pos\" goal before it to turn".into(),
                );
            }
            self.unturned_from = n;
        } else if !has_any(clause, &TOWER) {
            self.unparsed(clause, "names no object of the scene".into());
        }
    }

    /// A tower item ("yellow at the bottom", "then red", "blue on top"): on the one before,
    /// or under it when the tower is described from the top.
    fn tower_item(&mut self, i: usize, clause: &str) {
        let bottom = has_any(clause, &["bottom", "base", "lowest"]);
        let top = has_any(clause, &["top", "highest"]);
        if self.top_down.is_none() && !top && !bottom && !self.ordered {
            // "a tower of red, blue and green": told from the bottom, as towers are built.
            self.p.ambiguous.push(Ambiguity {
                line: clause.to_string(),
                chosen: format!(
                    "the tower from the bottom up, {:?} lowest",
                    self.object(i).name
                ),
                alternatives: vec![format!(
                    "from the top down, {:?} highest",
                    self.object(i).name
                )],
            });
        }
        let top_down = *self.top_down.get_or_insert(top && !bottom);
        let fresh = if top_down { top } else { bottom };
        if let Some(prev) = self.stack_top.filter(|p| *p != i && !fresh) {
            let (upper, lower) = if top_down { (prev, i) } else { (i, prev) };
            let (u, l) = (self.object(upper), self.object(lower));
            let leaf = at_pos(&u.name, &l.name, [0.0, 0.0, stack_height(u, l)], 0.0);
            self.push(leaf);
        }
        self.stack_top = Some(i);
        self.last_target = Some(i);
    }

    /// A clause naming one object.
    fn one_object(&mut self, clause: &str, m: Mention, ahead: Option<usize>) {
        let i = m.object;
        let o = self.object(i).clone();
        let after = &clause[m.end..];
        if o.movable && direction(after, self.scene, 0.0).is_some() {
            // "knife on the right", "the fork to the left" (of the plate named later).
            match self.last_relative.or(ahead) {
                Some(r) => self.related(clause, i, r, after, ""),
                None => self.unparsed(clause, "a direction, but relative to no object".into()),
            }
        } else if let Some(yaw) = rotation(clause).filter(|_| !has_any(clause, &ON)) {
            let mut objects: Vec<usize> = self.bare.drain(..).map(|(i, _, _)| i).collect();
            objects.push(i);
            if !self.turn(&objects, yaw) {
                self.unparsed(
                    clause,
                    format!("no \"at pos\" goal of {:?} to turn", o.name),
                );
            }
        } else if o.movable && self.tower && !has_any(clause, &GRASP) {
            self.tower_item(i, clause);
        } else if !o.movable && o.container && has_any(clause, &IN) && !self.bare.is_empty() {
            // "the red ball, into the goal area".
            if let Some((t, _, _)) = self.bare.pop() {
                let name = self.object(t).name.clone();
                self.push(inside(&name, &o.name));
            }
        } else if has_any(clause, &NEAR) {
            self.push(Leaf::condition(
                "robot near",
                [("target_object", obj(&o.name))],
            ));
        } else if o.movable && has_any(clause, &GRASP) {
            self.push(Leaf::condition(
                "grasped",
                [("target_object", obj(&o.name))],
            ));
            self.grasp = Some((i, self.p.conditions.len() - 1));
            self.last_target = Some(i);
        } else if o.movable
            && let Some(leaf) = self.continued(clause, m)
        {
            // "... and the can as well", "the bin holds the paper and the can".
            self.push(leaf);
            self.last_target = Some(i);
        } else if o.movable {
            self.bare.push((i, clause.to_string(), self.sentence));
            self.last_target = Some(i);
        } else if !o.movable && (self.tower || has_any(clause, &TOWER)) && has_any(clause, &ON) {
            // "stack all five cubes on the pad".
            self.base = Some(i);
            self.tower = true;
        } else if !o.movable && !o.container && clause.split_whitespace().count() <= 6 {
            // "the plate is the centre", "set the green plate's place": what "its" means next.
            self.last_relative = Some(i);
        } else {
            self.unparsed(
                clause,
                format!(
                    "only {:?} is named, with no relation to another object",
                    o.name
                ),
            );
        }
        self.last_named = Some(i);
    }

    /// A clause naming only `m` that continues the goal before it: "and the can as well"
    /// (the last goal again, for this object; not a stacking one: two items cannot stand in
    /// one place), or a bare name right after "the bin should contain the paper".
    fn continued(&self, clause: &str, m: Mention) -> Option<Leaf> {
        let name = &self.object(m.object).name;
        let rest = format!("{} {}", &clause[..m.start], &clause[m.end..]);
        let plain = rest.split_whitespace().all(|w| {
            [
                "the", "a", "an", "and", "too", "as", "well", "so", "does", "likewise", "also",
            ]
            .contains(&w)
        });
        let again = has_any(clause, &["too", "as well", "so does", "likewise", "also"]);
        if let Some(c) = self.holds.filter(|_| plain && !again) {
            return Some(inside(name, &self.object(c).name));
        }
        if !again {
            return None;
        }
        let node = self.p.conditions.last()?;
        let last = node.as_leaf()?.clone();
        if stacked(node).is_some() || last.object("target_object") == Some(name.as_str()) {
            return None;
        }
        let mut leaf = last;
        leaf.params.insert("target_object".into(), obj(name));
        Some(leaf)
    }

    /// `a` placed relative to `b`, the relation read from `between` (and `tail`).
    fn related(&mut self, clause: &str, a: usize, b: usize, between: &str, tail: &str) {
        let (oa, ob) = (self.object(a).clone(), self.object(b).clone());
        if !oa.movable && oa.container && ob.movable {
            // "the bowl should hold the green cube", "green bin: paper".
            self.push(inside(&ob.name, &oa.name));
            (self.last_target, self.last_relative) = (Some(b), Some(a));
            self.holds = Some(a);
            return;
        }
        self.holds = None;
        if !oa.movable {
            self.p.rejected.push(Rejected {
                line: clause.to_string(),
                reason: format!("{:?} cannot be moved", oa.name),
            });
            return;
        }
        match relation(between, tail, clause, &oa, &ob, self.scene) {
            Relation::Goal { leaf, stacking } => {
                if leaf.behavior == "in" {
                    // "the paper and the can in the green bin": the names before share it,
                    // unless their words keep them out ("leave the green ball alone").
                    // Only names of this sentence share it.
                    let sentence = self.sentence;
                    let (keep, share): (Vec<_>, Vec<_>) = std::mem::take(&mut self.bare)
                        .into_iter()
                        .partition(|(_, c, k)| has_any(c, &LEFT_ALONE) || *k != sentence);
                    self.bare = keep;
                    for (t, _, _) in share {
                        let name = self.object(t).name.clone();
                        self.push(inside(&name, &ob.name));
                    }
                }
                if stacking && self.tower && !ob.movable {
                    // "... and the red cube at the base on the pad": also the tower's bottom.
                    if self.top_down == Some(true) || self.stack_top.is_none() {
                        self.tower_item(a, clause);
                    }
                    self.base = Some(b);
                }
                self.push(leaf);
                if stacking {
                    self.stack_top = Some(a);
                }
            }
            Relation::Removal => {}
            Relation::None(reason) => match rotation(clause) {
                // "the fork and the knife both turned half a turn".
                Some(yaw) if ob.movable && self.turn(&[a, b], yaw) => {}
                _ => {
                    let r = Rejected {
                        line: clause.to_string(),
                        reason,
                    };
                    if r.reason.starts_with("no relation") {
                        self.p.unparsed.push(r);
                    } else {
                        self.p.rejected.push(r);
                    }
                }
            },
        }
        self.last_target = Some(a);
        self.last_relative = Some(b);
    }

    fn clause(&mut self, clause: &str, ahead: Option<usize>, aliases: &[(String, usize)]) {
        if has_any(clause, &LEFT_AS_IS) {
            // "the green ball and the yellow ball stay where they are": no goal for them.
            let sentence = self.sentence;
            self.bare.retain(|(_, _, k)| *k != sentence);
            return;
        }
        let named = mentions(clause, aliases);
        let mut found = named.clone();
        let pronoun = PRONOUNS
            .iter()
            .find_map(|w| find_any(clause, &[w]).map(|at| (*w, at)));
        if let Some((word, at)) = pronoun
            && named.len() < 2
            && let Some(r) = self.pronoun(clause, word, at, &named)
        {
            found.push(Mention {
                start: at,
                end: at + word.len(),
                object: r,
            });
            found.sort();
        }
        // "under it the yellow cube": the relation before both names, read as "the yellow
        // cube under it".
        if let [a, b] = found.as_slice()
            && !relation_words(&clause[a.end..b.start])
            && relation_words(&clause[..a.start])
        {
            let (a, b) = (*a, *b);
            self.related(clause, b.object, a.object, &clause[..a.start], "");
            self.last_named = Some(b.object);
            return;
        }
        match found.as_slice() {
            [] => self.no_object(clause, pronoun.is_some()),
            [m] => self.one_object(clause, *m, ahead),
            [a, b, rest @ ..] => {
                // "the knife at its right" reads as "at the plate's right".
                let tail = match pronoun {
                    Some(("its", at)) if at == b.start => format!("'s {}", &clause[b.end..]),
                    _ => clause[b.end..].to_string(),
                };
                self.related(
                    clause,
                    a.object,
                    b.object,
                    &clause[a.end.min(b.start)..b.start],
                    &tail,
                );
                self.last_named = Some(found[found.len() - 1].object);
                if !rest.is_empty() {
                    self.p.rejected.push(Rejected {
                        line: clause.to_string(),
                        reason: "names more than two objects; only the first two were used".into(),
                    });
                }
            }
        }
    }
}

impl GoalTranslator for OfflineGoalParser {
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let aliases = aliases(scene);
        let lower = text.to_lowercase();
        let (body, heading) = without_heading(text, &aliases, scene);
        let mut r = Reading {
            scene,
            p: Proposal {
                reasoning: "offline parser".into(),
                ..Proposal::default()
            },
            last_target: None,
            last_relative: None,
            last_named: None,
            stack_top: None,
            tower: [&TOWER[..], &TOP_DOWN, &BOTTOM_UP]
                .concat()
                .iter()
                .any(|w| lower.contains(w)),
            top_down: TOP_DOWN.iter().any(|w| lower.contains(w)).then_some(true),
            bare: Vec::new(),
            grasp: None,
            unturned_from: 0,
            ordered: has_any(
                &lower,
                &[
                    "top", "bottom", "base", "first", "next", "last", "highest", "lowest", "under",
                    "below", "beneath", "up", "down", "on",
                ],
            ),
            sentence: 0,
            holds: None,
            base: None,
        };
        let turn_all = heading.and_then(|h| r.heading(h, &aliases));
        let parts = clauses(body);
        // The first fixed object named after each clause, for "the fork to the left and ...
        // of the plate": one pass from the end, so a long text stays linear.
        let mut ahead = vec![None; parts.len()];
        for k in (1..parts.len()).rev() {
            let here = mentions(&parts[k].0, &aliases)
                .into_iter()
                .map(|m| m.object)
                .find(|i| !scene.objects[*i].movable);
            ahead[k - 1] = here.or(ahead[k]);
        }
        for ((clause, sentence), ahead) in parts.iter().zip(ahead) {
            r.sentence = *sentence;
            r.clause(clause, ahead, &aliases);
        }
        r.tower_base();
        if let Some(yaw) = turn_all {
            let all = r.targets_of_at_pos(0);
            r.turn(&all, yaw);
        }
        bottom_first(&mut r.p.conditions);
        for (i, clause, _) in std::mem::take(&mut r.bare) {
            let name = scene.objects[i].name.clone();
            r.unparsed(
                &clause,
                format!("only {name:?} is named, with no relation to another object"),
            );
        }
        let mut read = parts;
        read.extend(heading.map(|h| (h.to_lowercase(), 0)));
        report_unread(&mut r.p, &read, &study_vocabulary(scene));
        Ok(r.p)
    }
}

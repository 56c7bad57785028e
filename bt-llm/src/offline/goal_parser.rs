//! The offline goal parser (docs/algorithms.md, "Goal translator"), over the scene's object
//! names: the text is cut into clauses, each clause's names (and pronouns, resolved to an
//! earlier name) give a target and a relative object, and the words between them the
//! relation. What it cannot read goes to `Proposal::unparsed`, never guessed.

use super::order::bottom_first;
use super::relations::{
    ABOVE, GRASP, IN, LEFT_ALONE, NEAR, ON, PRONOUNS, Relation, TOWER, UNDER, direction, inside,
    relation, stack_height,
};
use super::words::{Mention, TOP_DOWN, aliases, clauses, find_any, has_any, mentions, rotation};
use super::{at_pos, obj};
use bt_core::goals::{GoalTranslator, Proposal, Rejected, SceneInfo, SceneObject};
use bt_core::prelude::*;

/// Plain English over the scene's object names: stacks and towers in any order of
/// description, pronouns, directions with distances, rotations for one goal or several
/// ("both", "each"), and containers named either way round ("the bowl gets the cube").
#[derive(Debug, Clone, Default)]
pub struct OfflineGoalParser;

/// The state of one translation, clause by clause.
struct Reading<'a> {
    scene: &'a SceneInfo,
    p: Proposal,
    /// The object last placed or picked: what "put it in the bowl" moves.
    last_target: Option<usize>,
    /// The object last placed relative to: what "the knife right of it" refers to.
    last_relative: Option<usize>,
    /// The object last named: what "which" refers to.
    last_named: Option<usize>,
    /// The top of the stack being described: what "blue on it" goes on.
    stack_top: Option<usize>,
    /// A tower described item by item; `Some(true)` from the top down.
    tower: bool,
    top_down: Option<bool>,
    /// Objects named alone ("the fork and the knife both turned..."), waiting for words.
    bare: Vec<(usize, String)>,
    /// A "pick up X" step and the index of its condition, dropped once X is placed.
    grasp: Option<(usize, usize)>,
    /// Conditions whose rotation is not yet given ("each turned half a turn").
    unturned_from: usize,
}

impl Reading<'_> {
    fn object(&self, i: usize) -> &SceneObject {
        &self.scene.objects[i]
    }

    fn unparsed(&mut self, line: &str, reason: String) {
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
            self.bare.retain(|(i, _)| self.scene.objects[*i].name != *t);
        }
        self.p.conditions.push(Node::leaf(leaf));
    }

    /// Sets the yaw of the last "at pos" goal of each object; false if one has none.
    fn turn(&mut self, objects: &[usize], yaw: f64) -> bool {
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

    fn targets_of_at_pos(&self, from: usize) -> Vec<usize> {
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
            objects.extend(self.bare.drain(..).map(|(i, _)| i));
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
        let bottom = has_any(clause, &["bottom", "base"]);
        let top = has_any(clause, &["top"]);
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
            let mut objects: Vec<usize> = self.bare.drain(..).map(|(i, _)| i).collect();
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
            if let Some((t, _)) = self.bare.pop() {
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
        } else if o.movable {
            self.bare.push((i, clause.to_string()));
            self.last_target = Some(i);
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

    /// `a` placed relative to `b`, the relation read from `between` (and `tail`).
    fn related(&mut self, clause: &str, a: usize, b: usize, between: &str, tail: &str) {
        let (oa, ob) = (self.object(a).clone(), self.object(b).clone());
        if !oa.movable && oa.container && ob.movable {
            // "the bowl should hold the green cube", "green bin: paper".
            self.push(inside(&ob.name, &oa.name));
            (self.last_target, self.last_relative) = (Some(b), Some(a));
            return;
        }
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
                    let (keep, share): (Vec<_>, Vec<_>) = std::mem::take(&mut self.bare)
                        .into_iter()
                        .partition(|(_, c)| has_any(c, &LEFT_ALONE));
                    self.bare = keep;
                    for (t, _) in share {
                        let name = self.object(t).name.clone();
                        self.push(inside(&name, &ob.name));
                    }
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

    /// The object a pronoun at `at` stands for, given the names of its clause.
    fn referent(&self, clause: &str, word: &str, at: usize, named: &[Mention]) -> Option<usize> {
        if word == "which" {
            return self.last_named;
        }
        let before_names = named.first().is_none_or(|m| at < m.start);
        let stacking = has_any(clause, &ON) || has_any(clause, &UNDER) || has_any(clause, &ABOVE);
        if before_names {
            self.last_target
        } else if stacking {
            self.stack_top.or(self.last_target)
        } else {
            self.last_relative
        }
    }

    fn clause(&mut self, clause: &str, ahead: Option<usize>, aliases: &[(String, usize)]) {
        let named = mentions(clause, aliases);
        let mut found = named.clone();
        let pronoun = PRONOUNS
            .iter()
            .find_map(|w| find_any(clause, &[w]).map(|at| (*w, at)));
        if let Some((word, at)) = pronoun
            && named.len() < 2
            && let Some(r) = self.referent(clause, word, at, &named)
            && named.iter().all(|m| m.object != r)
        {
            found.push(Mention {
                start: at,
                end: at + word.len(),
                object: r,
            });
            found.sort();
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

/// "set the table: ...": a heading naming no movable object (and not just an object's
/// name, as in "green bin: paper") is not a goal.
fn without_heading<'t>(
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

impl GoalTranslator for OfflineGoalParser {
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let aliases = aliases(scene);
        let lower = text.to_lowercase();
        let (body, heading) = without_heading(text, &aliases, scene);
        let mut r = Reading {
            scene,
            p: Proposal {
                reasoning: match heading {
                    Some(h) => format!("offline parser; heading {h:?} ignored"),
                    None => "offline parser".into(),
                },
                ..Proposal::default()
            },
            last_target: None,
            last_relative: None,
            last_named: None,
            stack_top: None,
            tower: TOWER.iter().any(|w| lower.contains(w)),
            top_down: TOP_DOWN.iter().any(|w| lower.contains(w)).then_some(true),
            bare: Vec::new(),
            grasp: None,
            unturned_from: 0,
        };
        let parts = clauses(body);
        // The first fixed object named after each clause, for "the fork to the left and ...
        // of the plate": one pass from the end, so a long text stays linear.
        let mut ahead = vec![None; parts.len()];
        for k in (1..parts.len()).rev() {
            let here = mentions(&parts[k], &aliases)
                .into_iter()
                .map(|m| m.object)
                .find(|i| !scene.objects[*i].movable);
            ahead[k - 1] = here.or(ahead[k]);
        }
        for (clause, ahead) in parts.iter().zip(ahead) {
            r.clause(clause, ahead, &aliases);
        }
        bottom_first(&mut r.p.conditions);
        for (i, clause) in std::mem::take(&mut r.bare) {
            let name = scene.objects[i].name.clone();
            r.unparsed(
                &clause,
                format!("only {name:?} is named, with no relation to another object"),
            );
        }
        Ok(r.p)
    }
}

//! The editor's calls on a session: the AI's skills, watching a tree run, pictures, the
//! goal preview, planning one condition in place, auto-complete and feedback.

use super::{Completion, Session, lock, tree_json, within_text_limit};
use crate::domain::Domain;
use crate::error::SessionError;
use crate::events::{Event, RunId};
use crate::worker::Command;
use bt_core::prelude::*;

/// What [`Session::feedback`] did.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, schemars::JsonSchema)]
pub struct Feedback {
    /// The run re-planning or re-optimising with the change.
    pub run: RunId,
    /// What was understood.
    pub request: crate::FeedbackRequest,
    /// What changed, in words.
    pub changes: Vec<String>,
}

impl<D: Domain> Session<D> {
    /// Refuses goals that only a disabled skill achieves, naming the skill.
    pub(super) fn achievable(&self, tree: &BehaviorTree) -> Result<(), SessionError> {
        let Some(skills) = lock(&self.skills).clone() else {
            return Ok(());
        };
        let full = self.domain.library();
        for id in bt_core::goals::goal_conditions(tree) {
            let Some(leaf) = tree.find(id).and_then(Node::as_leaf) else {
                continue;
            };
            let needed = full.achievers(&leaf.behavior);
            if !needed.is_empty() && skills.achievers(&leaf.behavior).is_empty() {
                return Err(SessionError::SkillDisabled {
                    goal: bt_core::format::string::leaf_to_string(leaf, full),
                    needs: needed.iter().map(|b| b.name.clone()).collect(),
                });
            }
        }
        Ok(())
    }

    /// Skills for the AI: the planner plans with only these behaviours and GP adds only
    /// these; goals that need another are refused, naming it. Returns the enabled set, in
    /// library order.
    pub fn set_skills<S: AsRef<str>>(&self, enabled: &[S]) -> Result<Vec<String>, SessionError> {
        let names: Vec<&str> = enabled.iter().map(AsRef::as_ref).collect();
        self.call("skills", serde_json::json!(names));
        let library = self.domain.library().subset(&names)?;
        let set = library.behaviors().iter().map(|b| b.name.clone()).collect();
        *lock(&self.skills) = Some(library.clone());
        for (_, t) in lock(&self.translators).iter_mut() {
            t.restrict_to(&library);
        }
        if let Some(h) = lock(&self.editor_model).as_mut() {
            h.restrict_to(&library);
        }
        self.command(Command::Skills(library));
        Ok(set)
    }

    /// Runs `tree` and records every `every`-th tick (and the last): node statuses by id,
    /// the running action, failures, held object, base and object poses, and the picture
    /// of the last frame where the domain draws one.
    pub fn replay(&self, tree: &BehaviorTree, every: u64) -> Result<crate::Replay, SessionError> {
        self.call(
            "replay",
            serde_json::json!({"tree": tree_json(tree), "every": every}),
        );
        self.checked(tree)?;
        Ok(crate::replay::replay(&*self.domain, tree, every)?)
    }

    /// The scene after `tick` ticks of `tree`, as an SVG picture; an error when the domain
    /// draws none.
    pub fn picture(&self, tree: &BehaviorTree, tick: u64) -> Result<String, SessionError> {
        self.call(
            "picture",
            serde_json::json!({"tree": tree_json(tree), "tick": tick}),
        );
        self.checked(tree)?;
        self.domain
            .picture(tree, tick)?
            .ok_or_else(|| SessionError::Refused {
                call: "picture",
                why: format!("domain {:?} draws no pictures", self.domain.name()),
            })
    }

    /// The goal state of the goals last set, with a picture where the domain draws one, or
    /// why the goals cannot all hold.
    pub fn preview(&self) -> Result<crate::GoalPreview, SessionError> {
        self.call("preview", serde_json::Value::Null);
        let goals = lock(&self.goals).clone();
        let goals = goals.ok_or(SessionError::NoGoals { call: "preview" })?;
        self.domain
            .preview(&goals)?
            .ok_or_else(|| SessionError::Refused {
                call: "preview",
                why: format!("domain {:?} has no goal preview", self.domain.name()),
            })
    }

    /// The planner's plan of `tree` in the domain's planning world, with the enabled skills
    /// and the session's planner parameters; a failure is an error of `method`.
    #[cfg(feature = "planner")]
    fn plan_here(
        &self,
        tree: &BehaviorTree,
        method: &'static str,
    ) -> Result<bt_planner::Plan, CoreError> {
        let d = &self.domain;
        let skills = lock(&self.skills).clone();
        let library = skills.as_ref().unwrap_or(d.library());
        let defaults = |l: &mut Leaf| d.planned_defaults(l);
        let params = self.config.planner.clone().check()?;
        bt_planner::Planner::new(library, params, &defaults)
            .plan(tree, &mut || d.planning_world())
            .map_err(|e| CoreError::Method {
                method,
                message: e.to_string(),
            })
    }

    /// Plan in place: the planner expands condition `node` of `tree` into the subtree that
    /// achieves it from the start of the episode (as when a condition is dropped into an
    /// editor); the rest of the tree stays as it is.
    #[cfg(feature = "planner")]
    pub fn expand(&self, tree: &BehaviorTree, node: NodeId) -> Result<BehaviorTree, SessionError> {
        self.call(
            "expand",
            serde_json::json!({"tree": tree_json(tree), "node": node}),
        );
        self.checked(tree)?;
        let call = "expand";
        let refuse = |why: String| SessionError::Refused { call, why };
        let leaf = match tree.find(node).map(|n| (n, n.as_leaf())) {
            None => return Err(SessionError::NoSuchNode { call, node }),
            Some((_, Some(l))) if l.kind == LeafKind::Condition => l.clone(),
            Some((n, _)) => {
                return Err(SessionError::NotACondition {
                    call,
                    node,
                    label: n.label(),
                });
            }
        };
        if tree.is_protected(node) {
            return Err(SessionError::Locked { call, node });
        }
        let parent = tree.parent_of(node).and_then(|(p, _)| tree.find(p));
        if parent.is_some_and(|p| matches!(p.kind(), NodeKind::Decorator(_))) {
            return Err(refuse(format!(
                "node {node} sits under a decorator (a negated goal?); the planner achieves \
                 conditions as they are"
            )));
        }
        let d = &self.domain;
        let alone = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf.clone())]))?;
        let plan = self.plan_here(&alone, "expand")?;
        let root = plan.tree.root();
        let sub = match root.children() {
            [only] => only.clone(),
            _ => root.clone(),
        };
        if sub.as_leaf() == Some(&leaf) {
            let text = bt_core::format::string::leaf_to_string(&leaf, d.library());
            return Err(refuse(if plan.status == Some(Status::Success) {
                format!("{text} holds at the start already; nothing to expand")
            } else {
                format!("the planner has no action that achieves {text}")
            }));
        }
        let mut out = tree.clone();
        out.replace(node, sub)?;
        Ok(out)
    }

    /// The goals last set, each in the string form (empty before any).
    fn goal_texts(&self) -> Vec<String> {
        let goals = lock(&self.goals).clone();
        let library = self.domain.library();
        goals
            .map(|g| bt_core::goals::goal_texts(&g, library))
            .unwrap_or_default()
    }

    /// Auto-complete: additions to the user's tree, proposed without simulation. Each keeps
    /// every leaf of the user's tree in order and its locked nodes unchanged (locked again),
    /// adds only enabled skills and is valid in the library. The language model proposes
    /// first when one is configured (a refused proposal or a failing model is an error
    /// event); then, offline, the planner expands the conditions that fail when the tree is
    /// ticked in the planning world. An empty list when nothing is missing.
    pub fn complete(&self, tree: &BehaviorTree) -> Result<Vec<Completion>, SessionError> {
        self.call("complete", tree_json(tree));
        self.checked(tree)?;
        let d = &self.domain;
        let library = d.library();
        let skills = lock(&self.skills).clone();
        let mut out = Vec::new();
        let mut editor_model = lock(&self.editor_model);
        if let Some(h) = editor_model.as_mut() {
            let text = export(tree, library, Format::StringForm);
            let error = |message: String| {
                self.emitter.emit(Event::Warning {
                    run: None,
                    source: "complete (llm)".into(),
                    message,
                });
            };
            match h.complete(&text, &self.goal_texts(), &d.scene_info()) {
                Ok((trees, refused)) => {
                    refused.into_iter().for_each(&error);
                    for t in trees {
                        match crate::completion::as_addition(tree, t, library, skills.as_ref()) {
                            Ok((t, added)) => out.push(Completion {
                                text: export(&t, library, Format::StringForm),
                                tree: t,
                                method: "llm".into(),
                                expanded: added,
                            }),
                            Err(why) => error(format!("a proposal refused: {why}")),
                        }
                    }
                }
                Err(e) => error(e.to_string()),
            }
        }
        drop(editor_model);
        #[cfg(feature = "planner")]
        match self.planned_completion(tree) {
            Ok(c) => out.extend(c),
            Err(e) if out.is_empty() => return Err(e),
            Err(e) => self.emitter.emit(Event::Warning {
                run: None,
                source: "complete (planner)".into(),
                message: e.to_string(),
            }),
        }
        Ok(out)
    }

    /// The planner's expansion of the conditions of `tree` that fail in the planning world,
    /// with the enabled skills, keeping locked nodes.
    #[cfg(feature = "planner")]
    fn planned_completion(&self, tree: &BehaviorTree) -> Result<Option<Completion>, SessionError> {
        let library = self.domain.library();
        let plan = self.plan_here(tree, "complete")?;
        if plan.expanded.is_empty() || !bt_core::grammar::locks_kept(&plan.tree, tree) {
            return Ok(None);
        }
        bt_core::validate::validate(&plan.tree, library)?;
        Ok(Some(Completion {
            text: export(&plan.tree, library, Format::StringForm),
            tree: plan.tree,
            method: "planner".into(),
            expanded: plan.expanded,
        }))
    }

    /// Feedback while editing: "move the red cube first" reorders the goals, "a bit further
    /// left" nudges one, and both re-plan them; "don't touch the glass" and "keep the
    /// knife's angle" lock nodes of the best tree and send it. The language model reads the
    /// sentence when one is configured (a failure is an error event), the offline rules
    /// ([`crate::parse_feedback`]) otherwise. Says back what changed (also as
    /// [`Event::FeedbackApplied`]).
    pub fn feedback(&self, text: &str) -> Result<Feedback, SessionError> {
        use crate::feedback::{
            FeedbackRequest as Request, first, locked, nudged, parse_feedback as parse,
        };
        let refuse = |why: String| SessionError::Refused {
            call: "feedback",
            why,
        };
        let not_understood = |why: String| SessionError::NotUnderstood {
            call: "feedback",
            why,
        };
        within_text_limit("feedback", text)?;
        self.call("feedback", text.into());
        let scene = self.domain.scene_info();
        let read = {
            let mut editor_model = lock(&self.editor_model);
            editor_model
                .as_mut()
                .map(|h| h.feedback(text, &self.goal_texts(), &scene))
        };
        let request = match read {
            Some(Ok(r)) => r,
            Some(Err(e)) => {
                self.emitter.emit(Event::Warning {
                    run: None,
                    source: "feedback (llm)".into(),
                    message: e.to_string(),
                });
                parse(text, &scene)
                    .map_err(|why| not_understood(format!("{why} (the model: {e})")))?
            }
            None => parse(text, &scene).map_err(not_understood)?,
        };
        let library = self.domain.library();
        let goals = || {
            lock(&self.goals)
                .clone()
                .ok_or(SessionError::NoGoals { call: "feedback" })
        };
        let words = |t: &BehaviorTree| export(t, library, Format::StringForm);
        let (tree, changes, replan) = match &request {
            Request::First { object } => {
                let g = first(&goals()?, object)
                    .ok_or_else(|| refuse(format!("no goal concerns {object:?}")))?;
                let order = words(&g);
                (g, vec![format!("goal order: {order}")], true)
            }
            Request::Nudge { object, offset } => {
                let g = nudged(&goals()?, object, *offset, library)
                    .ok_or_else(|| refuse(format!("no \"at pos\" goal places {object:?}")))?;
                let [dx, dy] = offset;
                (
                    g.clone(),
                    vec![format!(
                        "goal of {object:?} moved by ({dx:.2}, {dy:.2}): {}",
                        words(&g)
                    )],
                    true,
                )
            }
            Request::Keep { object } | Request::KeepAngle { object } => {
                let best = lock(&self.shared.best)
                    .as_ref()
                    .map(|c| c.tree.clone())
                    .ok_or_else(|| refuse("no tree yet to lock nodes in".into()))?;
                let angle = matches!(request, Request::KeepAngle { .. });
                let (t, ids) = locked(&best, object, angle);
                if ids.is_empty() {
                    return Err(refuse(format!(
                        "no node of the best tree concerns {object:?}"
                    )));
                }
                let what: Vec<String> = ids
                    .iter()
                    .filter_map(|id| t.find(*id))
                    .map(|n| format!("locked node {} ({})", n.id(), n.label()))
                    .collect();
                (t, what, false)
            }
        };
        self.checked(&tree)?;
        let run = self.new_run();
        self.emitter.emit(Event::FeedbackApplied {
            run,
            request: request.clone(),
            changes: changes.clone(),
        });
        if replan {
            self.remember_goals(&tree);
            self.command(Command::Goals { run, goals: tree });
        } else {
            self.command(Command::Send { run, tree });
        }
        Ok(Feedback {
            run,
            request,
            changes,
        })
    }
}

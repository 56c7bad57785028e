//! The offline resolver: the study's failure messages mapped to the conditions that fix
//! them (docs/algorithms.md, "Resolver").

use super::obj;
use bt_core::goals::{PlanFailure, Proposal, Rejected, Resolver, SceneInfo};
use bt_core::prelude::*;

/// Maps the study's failure messages to conditions (docs/algorithms.md, "Resolver").
#[derive(Debug, Clone, Default)]
pub struct OfflineResolver;

fn goal_for(object: &str, goals: &[String], library: &NodeLibrary) -> Option<Node> {
    goals.iter().find_map(|g| {
        let tree = import(g, library, Format::StringForm, &Origin::Text("goal".into()))
            .ok()?
            .tree;
        let node = tree.root().clone();
        node.as_leaf()
            .filter(|l| l.object("target_object") == Some(object))
            .map(|_| node.clone())
    })
}

impl Resolver for OfflineResolver {
    fn resolve(
        &mut self,
        failure: &PlanFailure,
        _scene: &SceneInfo,
    ) -> Result<Proposal, CoreError> {
        let library = NodeLibrary::study();
        let msg = failure.message.as_str();
        let target = failure
            .action
            .object("target_object")
            .unwrap_or_default()
            .to_string();
        let mut p = Proposal {
            reasoning: format!("offline resolver for {msg:?}"),
            ..Proposal::default()
        };
        let cond = |b: &str, o: &str| Node::leaf(Leaf::condition(b, [("target_object", obj(o))]));
        if let Some(rest) = msg.strip_prefix("Object is blocked by ") {
            let blocker = rest.trim_end_matches(" on top").to_string();
            match goal_for(&blocker, &failure.goals, &library) {
                Some(goal) => p.conditions.push(goal),
                None => p.rejected.push(Rejected {
                    line: msg.into(),
                    reason: format!(
                        "no goal says where {blocker:?} should go; add one (or move it in the tree)"
                    ),
                }),
            }
        } else if msg == "Another object was already grasped" {
            match &failure.held {
                Some(h) => match goal_for(h, &failure.goals, &library) {
                    Some(goal) => p.conditions.push(goal),
                    None => p
                        .conditions
                        .push(Node::decorator(Decorator::Inverter, cond("grasped", h))),
                },
                None => p.rejected.push(Rejected {
                    line: msg.into(),
                    reason: "the robot holds nothing now".into(),
                }),
            }
        } else if msg == "Object not grasped" {
            p.conditions.push(cond("grasped", &target));
        } else if msg == "Could not move to approach position" {
            let near = if failure.action.behavior == "grasp" {
                target
            } else {
                failure
                    .action
                    .object("relative_object")
                    .unwrap_or_default()
                    .to_string()
            };
            p.conditions.push(cond("robot near", &near));
        } else {
            p.rejected.push(Rejected {
                line: msg.into(),
                reason: "no condition can fix this; change the action's parameters".into(),
            });
        }
        Ok(p)
    }
}

//! Binding leaves to the scene (not the failed-plan resolver of bt-planner and bt-llm): checks
//! that a leaf names objects of the right kind, and turns condition leaves into score goals.

use crate::error::SimError;
use crate::scene::Scene;
use bt_core::library::ObjectDomain;
use bt_core::prelude::*;
use bt_score::Goal;

fn leaf_error(id: NodeId, leaf: &Leaf, message: String) -> SimError {
    SimError::Leaf {
        node: id.to_string(),
        behavior: leaf.behavior.clone(),
        message,
    }
}

/// Checks every object parameter of `leaf` against `scene` and `library`'s domains.
pub(crate) fn check_leaf(
    scene: &Scene,
    library: &NodeLibrary,
    id: NodeId,
    leaf: &Leaf,
) -> Result<(), SimError> {
    let Some(b) = library.get(&leaf.behavior) else {
        return Err(leaf_error(
            id,
            leaf,
            format!("the simulator has no skill for {:?}", leaf.behavior),
        ));
    };
    for p in &b.params {
        if let ParamType::Object { domain } = p.ty {
            let Some(name) = leaf.object(&p.name) else {
                continue;
            };
            let o = scene.object(name).ok_or_else(|| {
                leaf_error(
                    id,
                    leaf,
                    format!(
                        "{} = {name:?} is not an object of scene {:?}",
                        p.name, scene.name
                    ),
                )
            })?;
            let ok = match domain {
                ObjectDomain::Any => true,
                ObjectDomain::Movable => o.movable,
                ObjectDomain::Container => o.container,
            };
            if !ok {
                return Err(leaf_error(
                    id,
                    leaf,
                    format!("{} = {name:?} is not {:?}", p.name, domain),
                ));
            }
        }
    }
    Ok(())
}

fn num3(leaf: &Leaf, name: &str) -> [f64; 3] {
    match leaf.params.get(name) {
        Some(ParamValue::Vec3(v)) => *v,
        _ => [0.0; 3],
    }
}

fn num2(leaf: &Leaf, name: &str) -> [f64; 2] {
    match leaf.params.get(name) {
        Some(ParamValue::Vec2(v)) => *v,
        _ => [0.0; 2],
    }
}

fn angle(leaf: &Leaf) -> f64 {
    match leaf.params.get("angle") {
        Some(ParamValue::Angle(a)) | Some(ParamValue::Float(a)) => *a,
        _ => 0.0,
    }
}

fn obj(leaf: &Leaf, name: &str) -> String {
    leaf.object(name).unwrap_or_default().to_string()
}

/// The score goal of a condition leaf of the study library (`negated` for `~grasped`).
pub(crate) fn goal_of(scene: &Scene, leaf: &Leaf, negated: bool) -> Option<Goal> {
    Some(match leaf.behavior.as_str() {
        "at pos" => Goal::AtPos {
            target: obj(leaf, "target_object"),
            relative: obj(leaf, "relative_object"),
            offset: num3(leaf, "offset"),
            yaw: angle(leaf),
        },
        "in" => {
            let container = obj(leaf, "relative_object");
            let footprint = scene.object(&container)?.footprint()?;
            Goal::In {
                target: obj(leaf, "target_object"),
                container,
                footprint,
            }
        }
        "robot at" => Goal::RobotAt {
            target: obj(leaf, "target_object"),
            offset: num2(leaf, "offset"),
            yaw: angle(leaf),
        },
        "robot near" => Goal::RobotNear {
            target: obj(leaf, "target_object"),
        },
        "grasped" => Goal::Grasped {
            target: obj(leaf, "target_object"),
            negated,
        },
        _ => return None,
    })
}

/// The goals of a tree of conditions (a goal Sequence, or one condition), in order.
pub(crate) fn goals_of_tree(scene: &Scene, tree: &BehaviorTree) -> Vec<Goal> {
    let conditions = tree
        .root()
        .preorder()
        .into_iter()
        .filter_map(|n| n.as_leaf())
        .filter(|l| l.kind == LeafKind::Condition);
    conditions
        .filter_map(|leaf| goal_of(scene, leaf, false))
        .collect()
}

/// The task's ground-truth goals as score goals.
pub(crate) fn true_goals(scene: &Scene) -> Vec<Goal> {
    scene
        .goal_tree()
        .map(|t| goals_of_tree(scene, &t))
        .unwrap_or_default()
}

/// Numbers of a leaf, for skills.
pub(crate) struct Params {
    pub target: String,
    pub relative: String,
    pub offset3: [f64; 3],
    pub offset2: [f64; 2],
    pub angle: f64,
}

pub(crate) fn params(leaf: &Leaf) -> Params {
    Params {
        target: obj(leaf, "target_object"),
        relative: obj(leaf, "relative_object"),
        offset3: num3(leaf, "offset"),
        offset2: num2(leaf, "offset"),
        angle: angle(leaf),
    }
}

//! The back-chaining planner (Colledanchise, Almeida and Ogren 2019, as the study ran it):
//! tick the tree in a planning world; replace every failing condition that is not yet
//! expanded by Fallback(condition, Sequence(preconditions..., achieving action)).

use crate::error::PlanError;
use crate::params::PlannerValidParams;
use bt_core::prelude::*;

/// An action that failed in the planning world.
#[derive(Debug, Clone, PartialEq)]
pub struct FailedAction {
    /// Its node.
    pub id: NodeId,
    /// The action.
    pub action: Leaf,
    /// The world's message.
    pub message: String,
}

/// What one planning run produced.
#[derive(Debug, Clone, PartialEq)]
pub struct Plan {
    /// The expanded tree.
    pub tree: BehaviorTree,
    /// Tick-and-expand iterations used.
    pub iterations: usize,
    /// The root's status in the planning world at the end.
    pub status: Option<Status>,
    /// The first action that failed in the last tick, if one did.
    pub failure: Option<FailedAction>,
    /// Conditions expanded, in order, in the string form.
    pub expanded: Vec<String>,
    /// Goal subtrees moved in front of a goal they would undo.
    pub reordered: Vec<String>,
}

/// The planner over any node library with pre- and postconditions.
pub struct Planner<'a> {
    library: &'a NodeLibrary,
    params: PlannerValidParams,
    defaults: &'a dyn Fn(&mut Leaf),
}

impl std::fmt::Debug for Planner<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Planner")
            .field("params", &self.params)
            .finish()
    }
}

/// The achieving action for `condition`: the cheapest achiever (ties keep library order)
/// with the condition's parameters copied through the postcondition, other parameters at
/// their library defaults, then `defaults` (the world's choice, e.g. approach poses).
pub fn achiever(
    library: &NodeLibrary,
    condition: &Leaf,
    defaults: &dyn Fn(&mut Leaf),
) -> Option<Leaf> {
    let b = library.achievers(&condition.behavior).into_iter().next()?;
    let post = b
        .postconditions
        .iter()
        .find(|t| t.behavior == condition.behavior && !t.negated)?;
    let mut params = std::collections::BTreeMap::new();
    for p in &b.params {
        if let Some(v) = p.ty.default_value() {
            params.insert(p.name.clone(), v);
        }
    }
    for (cond_param, arg) in &post.args {
        if let bt_core::library::Arg::Param(action_param) = arg {
            params.insert(
                action_param.clone(),
                condition.params.get(cond_param)?.clone(),
            );
        }
    }
    let mut leaf = Leaf {
        behavior: b.name.clone(),
        kind: LeafKind::Action,
        params,
        bindings: Default::default(),
    };
    defaults(&mut leaf);
    Some(leaf)
}

/// The subtree that replaces `condition`: Fallback(condition, Sequence(pre..., action)),
/// a Sequence of one child collapsed to its child.
pub fn expansion(
    library: &NodeLibrary,
    condition: &Leaf,
    defaults: &dyn Fn(&mut Leaf),
) -> Option<Node> {
    let action = achiever(library, condition, defaults)?;
    let b = library.get(&action.behavior)?;
    let mut seq: Vec<Node> = b
        .preconditions
        .iter()
        .filter_map(|t| {
            let c = t.instantiate(&action.params)?;
            Some(if t.negated {
                Node::decorator(Decorator::Inverter, Node::leaf(c))
            } else {
                Node::leaf(c)
            })
        })
        .collect();
    seq.push(Node::leaf(action));
    let body = if seq.len() == 1 {
        seq.remove(0)
    } else {
        Node::sequence(seq)
    };
    Some(Node::fallback(vec![Node::leaf(condition.clone()), body]))
}

impl<'a> Planner<'a> {
    /// A planner for `library`; `defaults` sets world-specific parameters of planned actions.
    pub fn new(
        library: &'a NodeLibrary,
        params: PlannerValidParams,
        defaults: &'a dyn Fn(&mut Leaf),
    ) -> Self {
        Planner {
            library,
            params,
            defaults,
        }
    }

    /// The library.
    pub fn library(&self) -> &NodeLibrary {
        self.library
    }

    /// The checked parameters.
    pub fn params(&self) -> &PlannerValidParams {
        &self.params
    }

    /// Expands `seed` in fresh planning worlds from `make_world` until the root succeeds,
    /// nothing is left to expand, or the iteration budget is used up. Locked nodes are kept.
    pub fn plan<W: World>(
        &self,
        seed: &BehaviorTree,
        make_world: &mut dyn FnMut() -> W,
    ) -> Result<Plan, PlanError> {
        let mut plan = self.expand(seed, make_world, 0)?;
        if !self.params.resolve_conflicts || plan.status == Some(Status::Success) {
            return Ok(plan);
        }
        // A goal Sequence that fails: expand every goal on its own first (the tick stops at the
        // first failing goal, so later ones were never reached), then look for an order in
        // which more goals hold.
        let mut tree = plan.tree.clone();
        if matches!(tree.root().kind(), NodeKind::Control(Control::Sequence)) {
            for child in tree.root().children().to_vec() {
                if tree.is_protected(child.id()) || child.preorder().iter().any(|n| n.is_locked()) {
                    continue;
                }
                let alone = self.expand(&BehaviorTree::new(child.clone())?, make_world, 0)?;
                plan.expanded.extend(alone.expanded);
                tree.replace(child.id(), alone.tree.root().clone())?;
            }
        }
        // Every order of the goals (up to five), each planned; the first that reaches the
        // most goals wins, so the user's order stays when nothing is better.
        let (mut best, mut best_reached) = (
            None,
            crate::conflicts::reached(&plan.tree, self.library, make_world)?,
        );
        if matches!(tree.root().kind(), NodeKind::Control(Control::Sequence)) {
            let n = tree.root().children().len();
            for order in crate::conflicts::orders(tree.root().children(), tree.root().is_locked())
                .into_iter()
                .skip(1)
            {
                let (candidate, moved) = crate::conflicts::permuted(&tree, &order, self.library)?;
                let mut next = self.expand(&candidate, make_world, 0)?;
                let reached = crate::conflicts::reached(&next.tree, self.library, make_world)?;
                if reached > best_reached
                    || (reached == best_reached
                        && next.status == Some(Status::Success)
                        && best.is_none())
                {
                    next.reordered = moved;
                    best_reached = reached;
                    let done = next.status == Some(Status::Success) && reached == n;
                    best = Some(next);
                    if done {
                        break;
                    }
                }
            }
        }
        Ok(match best {
            Some(mut next) => {
                next.expanded = [std::mem::take(&mut plan.expanded), next.expanded].concat();
                next
            }
            None => plan,
        })
    }

    /// The tick-and-expand loop, counting iterations from `used`.
    pub(crate) fn expand<W: World>(
        &self,
        seed: &BehaviorTree,
        make_world: &mut dyn FnMut() -> W,
        used: usize,
    ) -> Result<Plan, PlanError> {
        let mut tree = seed.clone();
        let mut expanded = Vec::new();
        let mut iterations = used;
        let (mut status, mut failure) = (None, None);
        while iterations < self.params.iterations {
            iterations += 1;
            let mut world = make_world();
            let mut exec = Executor::new(&tree, self.library)?;
            let report = exec.tick(&mut world)?.clone();
            status = report.root;
            failure = report.failures.first().map(|f| FailedAction {
                id: f.id,
                action: exec
                    .leaf_at(f.index)
                    .cloned()
                    .unwrap_or_else(|| Leaf::action("unknown", [])),
                message: f.message.clone(),
            });
            if status == Some(Status::Success) {
                break;
            }
            let targets = self.expandable(&tree, &exec, &report);
            if targets.is_empty() {
                break;
            }
            for id in targets {
                let Some(cond) = tree.find(id).and_then(Node::as_leaf).cloned() else {
                    continue;
                };
                if let Some(sub) = expansion(self.library, &cond, self.defaults) {
                    expanded.push(bt_core::format::string::leaf_to_string(&cond, self.library));
                    tree.replace(id, sub)?;
                }
            }
        }
        if self.params.remove_redundant {
            tree = remove_redundant(&tree, self.library)?;
        }
        Ok(Plan {
            tree,
            iterations,
            status,
            failure,
            expanded,
            reordered: Vec::new(),
        })
    }

    /// Failing conditions of this tick that are not yet expanded, not locked, and have an
    /// achiever; each once, in pre-order.
    fn expandable(&self, tree: &BehaviorTree, exec: &Executor, report: &TickReport) -> Vec<NodeId> {
        let mut out = Vec::new();
        for (i, s) in report.statuses.iter().enumerate() {
            if *s != Some(Status::Failure) {
                continue;
            }
            let (Some(id), Some(leaf)) = (exec.id_at(i), exec.leaf_at(i)) else {
                continue;
            };
            if leaf.kind != LeafKind::Condition || self.library.achievers(&leaf.behavior).is_empty()
            {
                continue;
            }
            if tree.find(id).is_none() || tree.is_protected(id) {
                continue;
            }
            // The left child of a Fallback is already expanded (or chosen by the user);
            // a negated condition is not ours to achieve.
            let parent = tree
                .parent_of(id)
                .and_then(|(p, idx)| tree.find(p).map(|n| (n.kind().clone(), idx)));
            match parent {
                Some((NodeKind::Control(Control::Fallback | Control::FallbackWithMemory), 0)) => {
                    continue;
                }
                Some((NodeKind::Decorator(_), _)) => continue,
                _ => out.push(id),
            }
        }
        out
    }
}

/// Whether action leaf `action` has condition leaf `condition` among its (not negated)
/// postconditions, instantiated with its parameters.
pub(crate) fn achieves(library: &NodeLibrary, action: &Leaf, condition: &Leaf) -> bool {
    library.get(&action.behavior).is_some_and(|b| {
        b.postconditions
            .iter()
            .any(|p| !p.negated && p.instantiate(&action.params).as_ref() == Some(condition))
    })
}

/// Inside a Fallback, a condition immediately followed by an action whose postcondition it
/// is can go: the action checks it itself. Fallback(c, A) becomes A.
pub fn remove_redundant(
    tree: &BehaviorTree,
    library: &NodeLibrary,
) -> Result<BehaviorTree, PlanError> {
    let mut t = tree.clone();
    loop {
        let hit = t.root().preorder().into_iter().find_map(|n| {
            let NodeKind::Control(Control::Fallback) = n.kind() else {
                return None;
            };
            let [c, a] = n.children() else { return None };
            let (Some(cl), Some(al)) = (c.as_leaf(), a.as_leaf()) else {
                return None;
            };
            if t.is_protected(n.id())
                || c.is_locked()
                || cl.kind != LeafKind::Condition
                || al.kind != LeafKind::Action
            {
                return None;
            }
            achieves(library, al, cl).then(|| (n.id(), a.clone()))
        });
        let Some((fallback, action)) = hit else { break };
        if t.root().id() == fallback {
            break;
        }
        t.replace(fallback, action)?;
    }
    Ok(t)
}

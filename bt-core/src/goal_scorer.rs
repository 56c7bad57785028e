//! A scorer for any robot: the goals are scored through the world's own
//! condition checks ([`crate::world::Conditions`], carried by each [`Observation`]), so a
//! robot's goal logic is written once, in its world. The terms are the study's where they
//! apply to any robot: goals reached at the end, a failed root, the episode's length in
//! ticks and the tree's size.

use crate::format::string::leaf_to_string;
use crate::library::NodeLibrary;
use crate::observation::{EpisodeEnd, Observation};
use crate::score::{GoalStatus, Score, Scorer};
use crate::tree::{BehaviorTree, Leaf, Node, NodeKind};

/// The weight of each term (each is subtracted).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalWeights {
    /// Per goal that does not hold at the end.
    pub goal: f64,
    /// When the root failed.
    pub failure: f64,
    /// Per tick.
    pub tick: f64,
    /// Per node of the tree.
    pub node: f64,
}

impl Default for GoalWeights {
    /// 100 per goal missed, 20 for a failure, 1 per tick, 0.2 per node.
    fn default() -> Self {
        GoalWeights {
            goal: 100.0,
            failure: 20.0,
            tick: 1.0,
            node: 0.2,
        }
    }
}

/// One goal: a condition, or its negation (`inverter( c? )`).
#[derive(Debug, Clone, PartialEq)]
struct Goal {
    condition: Leaf,
    negated: bool,
    text: String,
}

/// Scores episodes against goal conditions with the world's own checks.
///
/// ```
/// use bt_core::goal_scorer::{GoalScorer, GoalWeights};
/// use bt_core::prelude::*;
/// use bt_core::world::{Checks, Conditions};
/// /// A world where only `grasped "cube"` holds.
/// struct Holding;
/// impl Conditions for Holding {
///     fn holds(&self, c: &Leaf) -> Result<bool, WorldError> {
///         Ok(c.behavior == "grasped" && c.object("target_object") == Some("cube"))
///     }
/// }
/// let lib = NodeLibrary::study();
/// let goals = import(r#"s( grasped "cube"? grasped "ball"? )"#, &lib, Format::StringForm, &Origin::Code)?.tree;
/// let mut scorer = GoalScorer::new(&goals, &lib, GoalWeights::default());
/// let world = WorldState::default();
/// scorer.observe(&Observation { tick: 4, tick_limit: 100, root: Status::Success, size: 3, depth: 1,
///     failed_actions: 0, running_action: None, previous_action: None, tcp_travel: 0.0,
///     base_travel: 0.0, world: &world, end: Some(EpisodeEnd::Success), checks: Checks(Some(&Holding)) });
/// let s = scorer.finish();
/// assert_eq!(s.goals.iter().map(|g| g.holds).collect::<Vec<_>>(), [true, false]);
/// assert!((s.value - (-100.0 - 4.0 - 0.6)).abs() < 1e-9);
/// # Ok::<(), CoreError>(())
/// ```
#[derive(Debug, Clone)]
pub struct GoalScorer {
    goals: Vec<Goal>,
    weights: GoalWeights,
    last: Option<(u64, usize, Option<EpisodeEnd>, Vec<bool>)>,
}

impl GoalScorer {
    /// A scorer for the goal conditions of `goals` (a Sequence of conditions or of negated
    /// ones, as the planner takes them).
    pub fn new(goals: &BehaviorTree, library: &NodeLibrary, weights: GoalWeights) -> Self {
        let root = goals.root();
        let tops: Vec<&Node> = match root.kind() {
            NodeKind::Control(_) => root.children().iter().collect(),
            _ => vec![root],
        };
        let goals = tops
            .into_iter()
            .filter_map(|n| match (n.as_leaf(), n.kind(), n.children()) {
                (Some(l), _, _) => Some((l.clone(), false)),
                (None, NodeKind::Decorator(_), [c]) => c.as_leaf().map(|l| (l.clone(), true)),
                _ => None,
            })
            .map(|(condition, negated)| {
                let text = leaf_to_string(&condition, library);
                Goal {
                    text: if negated {
                        format!("inverter( {text} )")
                    } else {
                        text
                    },
                    condition,
                    negated,
                }
            })
            .collect();
        GoalScorer {
            goals,
            weights,
            last: None,
        }
    }
}

impl GoalScorer {
    /// A scorer with no goals (only failure, ticks and size count).
    pub fn without_goals(weights: GoalWeights) -> Self {
        GoalScorer {
            goals: Vec::new(),
            weights,
            last: None,
        }
    }
}

impl Scorer for GoalScorer {
    fn observe(&mut self, obs: &Observation<'_>) {
        // Goals count at the end only, so they are checked on the last tick, not on every
        // one (episodes are the GP loop's hot path). A world without checks reaches none.
        let holds = match obs.end {
            Some(_) => self
                .goals
                .iter()
                .map(|g| {
                    obs.checks
                        .holds(&g.condition)
                        .is_some_and(|h| h != g.negated)
                })
                .collect(),
            None => Vec::new(),
        };
        self.last = Some((obs.tick, obs.size, obs.end, holds));
    }

    fn finish(&mut self) -> Score {
        let (ticks, size, end, holds) = self.last.take().unwrap_or_default();
        let w = self.weights;
        let missed =
            holds.iter().filter(|h| !**h).count() + self.goals.len().saturating_sub(holds.len());
        let failed = if end == Some(EpisodeEnd::Failure) {
            1.0
        } else {
            0.0
        };
        let breakdown = [
            ("goals", -w.goal * missed as f64),
            ("failure", -w.failure * failed),
            ("ticks", -w.tick * ticks as f64),
            ("size", -w.node * size as f64),
        ];
        Score {
            value: breakdown.iter().map(|(_, v)| v).sum(),
            breakdown: breakdown.iter().map(|(k, v)| (k.to_string(), *v)).collect(),
            ticks,
            end,
            goals: self
                .goals
                .iter()
                .enumerate()
                .map(|(i, g)| GoalStatus {
                    goal: g.text.clone(),
                    holds: holds.get(i).copied().unwrap_or(false),
                })
                .collect(),
            ..Score::default()
        }
    }
}

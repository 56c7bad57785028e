//! Watching a tree run, for editors: every tick's node statuses by id,
//! the running action, failures, the held object, the base and object poses, and the
//! scene as a picture where the domain draws one. Works on any [`Domain`] through its
//! simulator's [`Episode`]s.

use crate::domain::Domain;
use bt_core::observation::BasePose;
use bt_core::params::ParamError;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};

/// One node's status in a tick.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct NodeStatus {
    /// The node.
    pub node: NodeId,
    /// Its status when it was last ticked in this tick.
    pub status: Status,
}

/// An action that failed in a tick, with the world's message.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct FrameFailure {
    /// The action's node.
    pub node: NodeId,
    /// The action in the string form.
    pub action: String,
    /// Why it failed.
    pub message: String,
}

/// The state after one tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Frame {
    /// The tick, from 1.
    pub tick: u64,
    /// The root's status.
    pub root: Option<Status>,
    /// Every node ticked in this tick, in pre-order (nodes not ticked are left out).
    pub statuses: Vec<NodeStatus>,
    /// The action left running, if any.
    pub running: Option<NodeId>,
    /// It in the string form.
    pub running_action: Option<String>,
    /// Actions that failed in this tick.
    pub failures: Vec<FrameFailure>,
    /// The object in the gripper.
    pub held: Option<String>,
    /// The robot's base.
    pub base: BasePose,
    /// Every object's pose.
    pub objects: Vec<ObjectState>,
}

/// A whole episode, tick by tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
pub struct Replay {
    /// Every `every`-th tick, and always the last.
    pub frames: Vec<Frame>,
    /// How the episode ended.
    pub end: Option<EpisodeEnd>,
    /// The scene at the last frame, where the domain draws one.
    pub svg: Option<String>,
}

/// Runs `tree` in `domain`'s simulator and records a frame every `every` ticks (and the
/// last one): what [`Session::replay`](crate::Session::replay) returns, without a session.
pub fn replay<D: Domain>(domain: &D, tree: &BehaviorTree, every: u64) -> Result<Replay, CoreError> {
    replay_watched(domain, tree, every, &mut |_| {}, &mut |_| {})
}

/// [`replay`], with `start` shown the episode before its first tick and `ticked` after
/// each tick (a logger attaches to its executor).
pub(crate) fn replay_watched<D: Domain>(
    domain: &D,
    tree: &BehaviorTree,
    every: u64,
    start: &mut dyn FnMut(&mut dyn Episode),
    ticked: &mut dyn FnMut(&mut dyn Episode),
) -> Result<Replay, CoreError> {
    if every == 0 {
        return Err(ParamError::new("replay", "every", 0, "must be at least 1").into());
    }
    let library = domain.library();
    // Report indices are pre-order positions.
    let nodes = tree.root().preorder();
    let ids: Vec<NodeId> = nodes.iter().map(|n| n.id()).collect();
    let leaf_text = |i: usize| {
        nodes
            .get(i)
            .and_then(|n| n.as_leaf())
            .map(|l| bt_core::format::string::leaf_to_string(l, library))
    };
    let mut episode = domain.simulator().start(tree)?;
    start(&mut episode);
    let mut frames: Vec<Frame> = Vec::new();
    while episode.end().is_none() {
        episode.tick()?;
        ticked(&mut episode);
        let report = episode.report();
        let obs = episode.observation();
        let last = episode.end().is_some();
        if obs.tick % every != 0 && !last {
            continue;
        }
        let running = report
            .running_action
            .filter(|_| obs.root == Status::Running);
        frames.push(Frame {
            tick: obs.tick,
            root: report.root,
            statuses: report
                .statuses
                .iter()
                .enumerate()
                .filter_map(|(i, s)| {
                    Some(NodeStatus {
                        node: *ids.get(i)?,
                        status: (*s)?,
                    })
                })
                .collect(),
            running: running.and_then(|i| ids.get(i).copied()),
            running_action: running.and_then(leaf_text),
            failures: report
                .failures
                .iter()
                .map(|f| FrameFailure {
                    node: f.id,
                    action: leaf_text(f.index).unwrap_or_default(),
                    message: f.message.clone(),
                })
                .collect(),
            held: obs.world.held.clone(),
            base: obs.world.base,
            objects: obs.world.objects.clone(),
        });
    }
    let last = frames.last().map_or(0, |f| f.tick);
    Ok(Replay {
        svg: domain.picture(tree, last)?,
        end: episode.end(),
        frames,
    })
}

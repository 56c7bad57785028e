//! Score weights (docs/score.md defaults), configurable as data.

use serde::{Deserialize, Serialize};

/// Every weight of the score; all terms are penalties (negative weights).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Weights {
    /// Per node, every tick (-0.1).
    pub length: f64,
    /// Per level of depth, every tick (-0.01).
    pub depth: f64,
    /// The root failed this tick (-20).
    pub failed: f64,
    /// The tick limit was reached (-30).
    pub timeout: f64,
    /// Per action that failed this tick (-10).
    pub action_failure: f64,
    /// The running action lies left of the one that ran before it (-50).
    pub running_left: f64,
    /// An object is in the gripper (-1).
    pub hand_not_empty: f64,
    /// Per metre of TCP travel in the base frame; base travel counts ten times (-20).
    pub energy: f64,
    /// Factor of base travel inside the energy term (10).
    pub base_travel_factor: f64,
    /// Goal position term: weight x sqrt(d) or x cbrt(d) (-25).
    pub position: f64,
    /// Goal yaw term: weight x error (-10; 0 in cubes_and_bowl).
    pub angle: f64,
    /// Episodes are extrapolated to this many ticks (200).
    pub horizon: u64,
}

impl Default for Weights {
    fn default() -> Self {
        Weights {
            length: -0.1,
            depth: -0.01,
            failed: -20.0,
            timeout: -30.0,
            action_failure: -10.0,
            running_left: -50.0,
            hand_not_empty: -1.0,
            energy: -20.0,
            base_travel_factor: 10.0,
            position: -25.0,
            angle: -10.0,
            horizon: 200,
        }
    }
}

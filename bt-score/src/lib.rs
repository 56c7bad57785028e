//! # bt-score
//!
//! The BETR-GUI study's score (docs/score.md), term for term: per-tick tree, world and goal
//! terms streamed from a simulator's observations, the extrapolation to 200 ticks, the score
//! against the user's goals, the true score against the task's ground truth, the net score
//! without length and depth, a breakdown by term, and the study's normalisation.
//!
//! - `goal`: goals and the geometry that decides whether they hold.
//! - `weights`: every weight, with the study's defaults.
//! - `scorer`: [`StudyScorer`], a [`bt_core::score::Scorer`].
//! - `normalise`: `100 x (true - worst) / (best - worst)`.
//!
//! It depends on nothing but bt-core: it reads observations, not physics types.
//!
//! ```
//! use bt_core::prelude::*;
//! use bt_core::observation::BasePose;
//! use bt_score::{Goal, StudyScorer, Tolerances, Weights};
//!
//! let goal = Goal::RobotNear { target: "bowl".into() };
//! let mut scorer = StudyScorer::new(vec![goal.clone()], vec![goal], Weights::default(), Tolerances::default());
//! let world = WorldState {
//!     base: BasePose::default(),
//!     objects: vec![ObjectState { name: "bowl".into(), position: [4.0, 0.0, 0.0], yaw: 0.0 }],
//!     held: None,
//! };
//! // A two-node tree that fails on its first tick.
//! let obs = Observation { tick: 1, tick_limit: 100, root: Status::Failure, size: 2, depth: 1,
//!     failed_actions: 0, running_action: None, previous_action: None, tcp_travel: 0.0,
//!     base_travel: 0.0, world: &world, end: Some(EpisodeEnd::Failure),
//!     checks: bt_core::world::Checks::none() };
//! scorer.observe(&obs);
//! let s = scorer.finish_report();
//! // (-20 - 0.2 - 0.01 - 25 x sqrt(4)) x 200
//! assert!((s.true_score - (-20.21 - 50.0) * 200.0).abs() < 1e-9);
//! ```

mod goal;
mod normalise;
mod scorer;
mod weights;

pub use goal::{Footprint, Goal, Tolerances, yaw_error};
pub use normalise::{Normaliser, study_best, study_worst};
pub use scorer::{StudyScore, StudyScorer, TERMS};
pub use weights::Weights;

// Compile-time check: a scorer is made on one thread and fed on the episode's.
const _: () = {
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<StudyScorer>();
    send_sync::<Normaliser>();
};

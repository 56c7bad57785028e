//! # bt-sim
//!
//! The world every figure of betr is measured on (docs/tasks.md): the four study tasks in
//! rigid-body physics (rapier3d, parry3d), the robot and its skills, the kinematic planning
//! world, episodes with the study's end rules, batch evaluation and scene pictures.
//!
//! - `scene`: scenes as data (JSON or TOML); the four tasks ship as files.
//! - `worlds`: [`PhysicsWorld`] and [`PlanningWorld`], both [`bt_core::world::World`]s.
//! - `episode`: [`TaskSimulator`], a [`bt_core::simulator::Simulator`], and [`PhysicsEpisode`].
//! - `resume`: episodes that start where the parent tree's episode diverged from theirs
//!   ([`TaskSimulator::resumed_episode`], `docs/resume.md`).
//! - `picture`: top-down SVG of a moment, and key-frame strips.
//! - [`messages`]: the failure messages, worded as in the study.
//!
//! ```
//! use bt_core::prelude::*;
//! use bt_sim::TaskSimulator;
//!
//! let sim = TaskSimulator::load("cubes_and_bowl")?;
//! let tree = import(r#"s( grasped "red cube"? )"#, sim.library(), Format::StringForm, &Origin::Code)?.tree;
//! let mut scorer = sim.scorer(None);
//! let score = sim.episode(&tree, &mut scorer)?;
//! assert_eq!(score.end, Some(EpisodeEnd::Failure));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod binding;
mod episode;
mod error;
mod physics;
mod picture;
mod planning;
mod preview;
mod recording;
mod resume;
mod scene;
mod skills;
mod state;
mod variation;
mod worlds;

pub use episode::{PhysicsEpisode, TaskSimulator};
pub use error::SimError;
pub use picture::{scene_svg, strip_svg};
pub use planning::{approach, planned_defaults, scene_info};
pub use preview::{Preview, goal_preview};
pub use resume::ResumeStats;
pub use scene::{
    Budgets, ObjectSpec, RobotParams, Scene, ScoreSettings, Shape, Timing, task_names,
};
pub use skills::messages;
pub use state::SimState;
pub use variation::{Sampling, Variation};
pub use worlds::{PhysicsWorld, PlanningWorld};

// Compile-time checks: one simulator is shared by the threads of a batch, and an episode
// (with its rapier world) moves to the thread that runs it.
const _: () = {
    const fn send<T: Send>() {}
    const fn send_sync<T: Send + Sync>() {}
    send_sync::<TaskSimulator>();
    send_sync::<Scene>();
    send::<PhysicsEpisode>();
    send::<PhysicsWorld>();
    send_sync::<PlanningWorld>();
};

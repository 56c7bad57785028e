//! # bt-sim (skeleton)
//!
//! The simulated world: rapier3d scenes, the robot and its skills, the kinematic planning world, episodes, batch evaluation and scene pictures.
//!
//! **Nothing in this crate works yet.** It exists so the workspace has its final shape; the
//! work is tracked in issue #3 and the design in `shared/design/TASKS.md`. It exports no items on
//! purpose, so nobody can mistake it for a working implementation.

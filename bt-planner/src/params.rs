//! Planner parameters in bt-core's one pattern: [`PlannerParams`] (from
//! [`PlannerParams::default`]) checked once into [`PlannerValidParams`].

use bt_core::params::ParamError;

bt_core::algorithm_params! {
    /// Checked planner settings, the only kind the planner accepts; one getter per setting.
    valid PlannerValidParams;
    /// Unchecked planner settings: a consuming builder from [`PlannerParams::default`] (the
    /// study's values, conflict handling on), checked with
    /// [`bt_core::params::ParamGuard::check`].
    params PlannerParams;
    rules rules;
    fields {
        /// Tick-and-expand iterations per plan (30, the study's; 1 to 1000).
        iterations: usize = 30,
        /// Plan-resolve rounds (6, the study's; 0 to 100; 0 disables the resolver).
        rounds: usize = 6,
        /// Move subtrees that undo an earlier goal in front of it (true; the study's code
        /// had no conflict handling).
        resolve_conflicts: bool = true,
        /// Drop a condition that is immediately followed by the action achieving it (true).
        remove_redundant: bool = true,
        /// Goal orders of a plan the assistant scores in physics before it optimises (24,
        /// every order of four goals; 1 to 720; 1 keeps the planned order): the planner's
        /// order only has to reach the goals, the simulator says which order is fastest.
        orders: usize = 24,
    }
}

fn rules(p: &PlannerValidParams) -> Result<(), ParamError> {
    if !(1..=1000).contains(&p.iterations) {
        return Err(ParamError::new(
            "planner",
            "iterations",
            p.iterations,
            "must be 1 to 1000",
        ));
    }
    if p.rounds > 100 {
        return Err(ParamError::new(
            "planner",
            "rounds",
            p.rounds,
            "must be 0 to 100",
        ));
    }
    if !(1..=720).contains(&p.orders) {
        return Err(ParamError::new(
            "planner",
            "orders",
            p.orders,
            "must be 1 to 720",
        ));
    }
    Ok(())
}

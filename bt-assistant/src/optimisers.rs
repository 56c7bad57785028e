//! The optimisers a session runs: GP for structure, BO for parameters, or a researcher's
//! own [`Suggester`] registered for either role.
use bt_core::prelude::*;
use std::sync::Arc;

/// Which part of the tree an optimiser may change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Role {
    /// Structure and parameters (with structure changes allowed; GP's place).
    Structure,
    /// Parameters only, on a fixed structure (with structure changes off; BO's place). A
    /// parameter optimiser is kept across runs while the goals stay: its `init` with a seed
    /// of the same structure may continue where it left off, as BO does.
    Parameters,
    /// Both roles.
    Both,
}

impl Role {
    pub(crate) fn covers(self, other: Role) -> bool {
        self == Role::Both || self == other
    }
}

/// Runs a tree in the session's simulator and scores it against the user's goals.
pub type Evaluator<'a> = Arc<dyn Fn(&BehaviorTree) -> Result<Score, CoreError> + Send + Sync + 'a>;

/// What a registered optimiser is built from, once per run (per goals for the parameter role).
#[non_exhaustive]
pub struct OptimiserContext<'a> {
    /// The domain's node library (the trees' behaviours).
    pub library: &'a NodeLibrary,
    /// Evaluates a tree: one episode, scored against the user's goals.
    pub evaluate: Evaluator<'a>,
    /// The session's seed, for the optimiser's generator.
    pub seed: u64,
    /// Threads the session may use.
    pub threads: usize,
    /// The role it is built for.
    pub role: Role,
}

/// Builds a researcher's optimiser for a run.
pub type OptimiserFactory =
    Box<dyn for<'a> Fn(OptimiserContext<'a>) -> Result<Box<dyn Suggester + 'a>, CoreError> + Send>;

/// A registered optimiser: its name (the `method` of its events), role and factory.
pub(crate) struct Registered {
    pub(crate) name: String,
    pub(crate) role: Role,
    pub(crate) factory: OptimiserFactory,
}

/// The methods' parameters a session was built with, checked at start.
#[derive(Debug, Clone)]
pub(crate) struct MethodParams {
    #[cfg(feature = "planner")]
    pub(crate) planner: bt_planner::PlannerValidParams,
    #[cfg(feature = "gp")]
    pub(crate) gp: bt_gp::GpParams,
    #[cfg(feature = "bo")]
    pub(crate) bo: bt_bo::BoParams,
    pub(crate) together: crate::together::TogetherValidParams,
}

impl MethodParams {
    /// Checks every parameter set once, so a bad value fails the start, not a run.
    pub(crate) fn check(config: &crate::Config) -> Result<Self, CoreError> {
        #[cfg(any(feature = "gp", feature = "bo"))]
        let s = &config.settings;
        #[cfg(feature = "gp")]
        let gp = config.gp.clone().seed(s.seed).threads(s.threads);
        #[cfg(feature = "gp")]
        gp.check_ref()?;
        #[cfg(feature = "bo")]
        let bo = config.bo_params().seed(s.seed);
        #[cfg(feature = "bo")]
        bo.check_ref()?;
        #[cfg(not(any(feature = "planner", feature = "gp", feature = "bo")))]
        let _ = config;
        use bt_core::params::ParamGuard;
        Ok(MethodParams {
            together: config.together.clone().check()?,
            #[cfg(feature = "planner")]
            planner: config.planner.clone().check()?,
            #[cfg(feature = "gp")]
            gp,
            #[cfg(feature = "bo")]
            bo,
        })
    }
}

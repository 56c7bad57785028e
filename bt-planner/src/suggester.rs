//! The planner as a `Suggester`: one step, the planned tree.

use crate::params::PlannerValidParams;
use crate::planner::Planner;
use bt_core::prelude::*;

/// Plans the seed in one step and scores the result with `evaluate`.
pub struct PlanSuggester<W, M, E>
where
    M: FnMut() -> W,
    E: FnMut(&BehaviorTree) -> Result<Score, CoreError>,
{
    library: NodeLibrary,
    params: PlannerValidParams,
    defaults: Box<dyn Fn(&mut Leaf)>,
    make_world: M,
    evaluate: E,
    seed: Option<BehaviorTree>,
    best: Option<Candidate>,
}

impl<W, M, E> PlanSuggester<W, M, E>
where
    W: World,
    M: FnMut() -> W,
    E: FnMut(&BehaviorTree) -> Result<Score, CoreError>,
{
    /// A suggester planning with `library` in worlds from `make_world`.
    pub fn new(
        library: NodeLibrary,
        params: PlannerValidParams,
        defaults: Box<dyn Fn(&mut Leaf)>,
        make_world: M,
        evaluate: E,
    ) -> Self {
        PlanSuggester {
            library,
            params,
            defaults,
            make_world,
            evaluate,
            seed: None,
            best: None,
        }
    }
}

impl<W, M, E> Suggester for PlanSuggester<W, M, E>
where
    W: World,
    M: FnMut() -> W,
    E: FnMut(&BehaviorTree) -> Result<Score, CoreError>,
{
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        self.seed = Some(seed.clone());
        self.best = None;
        Ok(())
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let Some(seed) = self.seed.take() else {
            return Ok(StepReport {
                finished: true,
                ..StepReport::default()
            });
        };
        let planner = Planner::new(&self.library, self.params.clone(), &*self.defaults);
        let plan = planner
            .plan(&seed, &mut self.make_world)
            .map_err(|e| match e {
                crate::PlanError::Core(c) => c,
                crate::PlanError::Param(p) => CoreError::Param(p),
                other => CoreError::Method {
                    method: "planner",
                    message: other.to_string(),
                },
            })?;
        let score = (self.evaluate)(&plan.tree)?;
        let mut report = StepReport {
            evaluations: 1,
            finished: true,
            ..StepReport::default()
        };
        report
            .metrics
            .insert("iterations".into(), plan.iterations as f64);
        report
            .metrics
            .insert("expanded".into(), plan.expanded.len() as f64);
        report
            .metrics
            .insert("size".into(), plan.tree.size() as f64);
        self.best = Some(Candidate {
            tree: plan.tree,
            score,
        });
        Ok(report)
    }

    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }
}

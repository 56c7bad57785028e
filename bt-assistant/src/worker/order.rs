//! The planned seed's goals in other orders, scored in physics before the optimiser starts
//! (docs/algorithms.md, "Goal order"): the planner's order only has to reach the goals;
//! which order is fastest only an episode can tell.

use super::{Context, Worker};
use crate::domain::Domain;
use crate::events::RunId;
use bt_core::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

impl<D: Domain> Worker<D> {
    /// The better of `seed` (scored `score`) and each of its other goal orders
    /// ([`bt_planner::Planner::other_orders`], at most `room` of them), with its score and
    /// how many orders were evaluated. The seed wins a tie; an order the planner or the
    /// simulator fails on is a warning and is passed over.
    pub(super) fn best_order(
        &self,
        run: RunId,
        seed: BehaviorTree,
        score: Score,
        room: u64,
        cx: &Context<'_>,
    ) -> (BehaviorTree, Score, u64) {
        let d = self.domain.clone();
        let defaults = |l: &mut Leaf| d.planned_defaults(l);
        let library = self.skills.as_ref().unwrap_or(d.library());
        let planner = bt_planner::Planner::new(library, self.params.planner.clone(), &defaults);
        let found = catch_unwind(AssertUnwindSafe(|| {
            planner.other_orders(&seed, &mut || d.planning_world())
        }));
        let others = match found {
            Ok(Ok(others)) => others,
            Ok(Err(e)) => {
                let message = format!("{e} (looking for other goal orders; the planned one stays)");
                self.warning(Some(run), "planner", message);
                return (seed, score, 0);
            }
            Err(_) => {
                let message = "the planner panicked looking for other goal orders (a custom \
                               world?); the planned one stays";
                self.warning(Some(run), "planner", message.into());
                return (seed, score, 0);
            }
        };
        let (mut best, mut used) = ((seed, score), 0);
        for tree in others
            .into_iter()
            .take(usize::try_from(room).unwrap_or(usize::MAX))
        {
            used += 1;
            match catch_unwind(AssertUnwindSafe(|| (cx.evaluate)(&tree))) {
                Ok(Ok(s)) if s.value > best.1.value => best = (tree, s),
                Ok(Ok(_)) => {}
                Ok(Err(e)) => {
                    let message = format!("{e} (another goal order of the plan; passed over)");
                    self.warning(Some(run), "simulator", message);
                }
                Err(_) => {
                    let message = "the simulator panicked on another goal order of the plan \
                                   (a custom skill?); passed over";
                    self.warning(Some(run), "simulator", message.into());
                }
            }
        }
        (best.0, best.1, used)
    }
}

//! The same plan with its goals in other orders (docs/algorithms.md, "Goal order"): the
//! planner only needs an order that reaches every goal in the planning world; which one is
//! fastest only the simulator can say, so the assistant scores these candidates in physics.

use crate::error::PlanError;
use crate::planner::Planner;
use bt_core::prelude::*;

impl Planner<'_> {
    /// Up to `orders - 1` ([`crate::PlannerValidParams::orders`]) other orders of `plan`'s
    /// top-level goal subtrees that succeed in fresh planning worlds from
    /// `make_world`, each planned again (a subtree that relied on where the one before it
    /// left the robot gets its move back). In the order of [`Planner::plan`]'s own search
    /// (every order up to five goals, none beyond; subtrees holding a locked node stay
    /// where they are); none when `plan` itself does not succeed there.
    pub fn other_orders<W: World>(
        &self,
        plan: &BehaviorTree,
        make_world: &mut dyn FnMut() -> W,
    ) -> Result<Vec<BehaviorTree>, PlanError> {
        let root = plan.root();
        let wanted = self.params().orders.saturating_sub(1);
        let is_sequence = matches!(root.kind(), NodeKind::Control(Control::Sequence));
        if wanted == 0
            || !is_sequence
            || self.expand(plan, make_world, 0)?.status != Some(Status::Success)
        {
            return Ok(Vec::new());
        }
        let library = self.library();
        let mut seen = vec![bt_core::format::string::to_string(plan, library)];
        let mut out = Vec::new();
        for order in crate::conflicts::orders(root.children(), root.is_locked())
            .into_iter()
            .skip(1)
        {
            let (candidate, _) = crate::conflicts::permuted(plan, &order, library)?;
            let next = self.expand(&candidate, make_world, 0)?;
            if next.status != Some(Status::Success) {
                continue;
            }
            let text = bt_core::format::string::to_string(&next.tree, library);
            if seen.contains(&text) {
                continue;
            }
            seen.push(text);
            out.push(next.tree);
            if out.len() == wanted {
                break;
            }
        }
        Ok(out)
    }
}

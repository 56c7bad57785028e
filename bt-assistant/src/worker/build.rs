//! What the worker runs: the planner (with the resolvers), the optimiser of a role (a
//! registered one, GP or BO), and the user's skills applied to each.

use super::{Context, Named, Worker};
use crate::domain::Domain;
#[cfg(feature = "planner")]
use crate::events::Event;
use crate::events::RunId;
use crate::optimisers::{OptimiserContext, Role};
use crate::session::lock;
use crate::variant::Variant;
use bt_core::prelude::*;
use std::panic::{AssertUnwindSafe, catch_unwind};

/// A condition's expansion by the planner, shareable between the optimisers' threads.
#[cfg(feature = "planner")]
type PlannedExpansion = Box<dyn Fn(&Leaf) -> Option<Node> + Send + Sync>;

impl<D: Domain> Worker<D> {
    /// The user's skills: for the planner, GP's additions, the resolvers' and the tree
    /// writer's prompts (BO changes parameters only, never which nodes a tree has).
    pub(super) fn restrict_to(&mut self, skills: NodeLibrary) {
        for (_, r) in self
            .resolvers
            .get_mut()
            .unwrap_or_else(|p| p.into_inner())
            .iter_mut()
        {
            r.restrict_to(&skills);
        }
        if let Some(h) = self
            .writer
            .get_mut()
            .unwrap_or_else(|p| p.into_inner())
            .as_mut()
        {
            h.restrict_to(&skills);
        }
        self.skills = Some(skills);
    }

    /// Asks the language model (when one is configured) for a whole tree for the seed's
    /// goals and offers it to the structure optimiser (GP keeps it in its population).
    pub(super) fn offer_written_tree(
        &self,
        run: RunId,
        seed: &BehaviorTree,
        optimiser: &mut Box<dyn Suggester + '_>,
    ) {
        let mut guard = lock(&self.writer);
        let Some(editor_model) = guard.as_mut() else {
            return;
        };
        let library = self.domain.library();
        let goals = bt_core::goals::goal_texts(seed, library);
        let written = catch_unwind(AssertUnwindSafe(|| {
            editor_model.write(&goals, &self.domain.scene_info())
        }));
        drop(guard);
        let outcome = match written {
            Ok(Ok(tree)) => optimiser.inject(&tree).map(|_| ()),
            Ok(Err(e)) => Err(e),
            Err(_) => Err(CoreError::Method {
                method: "tree writer",
                message: "the language model panicked".into(),
            }),
        };
        // An optimiser without a population takes nothing; that is not an error.
        if let Err(e) = outcome {
            self.warning(Some(run), "tree writer (llm)", e.to_string());
        }
    }

    /// The optimiser of `role`: a registered one, else GP or BO as the variant allows.
    pub(super) fn optimiser<'s>(
        &self,
        sim: &'s D::Simulator,
        role: Role,
        seed: &BehaviorTree,
        cx: &Context<'s>,
    ) -> Option<Result<Named<'s>, CoreError>> {
        let v = self.variant;
        if v == Variant::ManualOnly {
            return None;
        }
        if let Some(r) = self.optimisers.iter().find(|r| r.role.covers(role)) {
            let context = OptimiserContext {
                library: cx.library,
                evaluate: cx.evaluate.clone(),
                seed: self.seed,
                threads: self.threads,
                role,
            };
            return Some((r.factory)(context).map(|o| (r.name.clone(), o)));
        }
        let goals = cx.goals.clone();
        let d = self.domain.clone();
        let make = move || d.scorer(goals.as_ref());
        match role {
            // A build without GP or BO cannot run them together: the default falls back.
            Role::Structure
                if self.params.together.enabled()
                    && v.uses_bo()
                    && cfg!(all(feature = "gp", feature = "bo")) =>
            {
                let gp = self.gp(sim, seed, make.clone(), false)?;
                let bo = self.bo(sim, make)?;
                Some(gp.and_then(|gp| {
                    let bo = bo?;
                    #[cfg_attr(
                        not(feature = "planner"),
                        allow(unused_mut, reason = "set by the planner")
                    )]
                    let mut t = crate::Together::new(self.params.together.clone(), gp, bo);
                    #[cfg(feature = "planner")]
                    if v.plans() {
                        t = t.with_goal_expansion(self.planned_expansion());
                    }
                    Ok(("gp+bo".to_string(), Box::new(t) as Box<dyn Suggester + 's>))
                }))
            }
            Role::Structure => self.gp(sim, seed, make, false),
            _ if v.uses_bo() => self.bo(sim, make),
            // NO_BO with structure changes off: GP on the parameters only.
            _ if v.uses_gp() => self.gp(sim, seed, make, true),
            _ => None,
        }
    }

    #[allow(unused_variables, reason = "without feature bo nothing is built")]
    pub(super) fn bo<'s, Sc: Scorer + 's>(
        &self,
        sim: &'s D::Simulator,
        make: impl Fn() -> Sc + Sync + Send + 's,
    ) -> Option<Result<Named<'s>, CoreError>> {
        #[cfg(feature = "bo")]
        {
            let built = self.params.bo.clone().check().map(|p| {
                let bo = bt_bo::Bo::new(p, self.domain.library().clone(), sim, make);
                ("bo".to_string(), Box::new(bo) as Box<dyn Suggester + 's>)
            });
            Some(built.map_err(CoreError::from))
        }
        #[cfg(not(feature = "bo"))]
        Some(Err(CoreError::Method {
            method: "BO",
            message: "not in this build (feature bo)".into(),
        }))
    }

    #[allow(unused_variables, reason = "without feature gp nothing is built")]
    pub(super) fn gp<'s, Sc: Scorer + 's>(
        &self,
        sim: &'s D::Simulator,
        seed: &BehaviorTree,
        make: impl Fn() -> Sc + Sync + Send + 's,
        fixed: bool,
    ) -> Option<Result<Named<'s>, CoreError>> {
        #[cfg(feature = "gp")]
        {
            let p = match self.params.gp.clone().fixed_structure(fixed).check() {
                Ok(p) => p,
                Err(e) => return Some(Err(e.into())),
            };
            let library = self.domain.library().clone();
            let leaves = if fixed {
                Vec::new()
            } else {
                bt_gp::leaves_for(self.skills.as_ref().unwrap_or(&library), seed)
            };
            #[cfg_attr(
                not(feature = "planner"),
                allow(unused_mut, reason = "set by the planner")
            )]
            let mut gp = bt_gp::Gp::new(p, library, sim, make, leaves);
            #[cfg(feature = "planner")]
            if !fixed && self.variant.plans() {
                gp = gp.with_planned_subtrees(self.planned_expansion());
            }
            Some(Ok(("gp".into(), Box::new(gp))))
        }
        #[cfg(not(feature = "gp"))]
        Some(Err(CoreError::Method {
            method: "GP",
            message: "not in this build (feature gp)".into(),
        }))
    }

    /// The planner's expansion of a condition into the subtree that achieves it, with the
    /// user's skills and the domain's planned defaults: GP's planned subtrees and the goal
    /// subtrees BO takes along use the same one.
    #[cfg(feature = "planner")]
    fn planned_expansion(&self) -> PlannedExpansion {
        let d = self.domain.clone();
        let skills = self.skills.clone();
        Box::new(move |leaf: &Leaf| {
            let library = skills.as_ref().unwrap_or(d.library());
            bt_planner::expansion(library, leaf, &|l: &mut Leaf| d.planned_defaults(l))
        })
    }

    /// The planned and resolved seed (the seed itself when planning fails).
    #[cfg(feature = "planner")]
    pub(super) fn plan(&self, run: RunId, seed: &BehaviorTree) -> BehaviorTree {
        use crate::events::PlanRound;
        use crate::methods::ResolverChain;
        use bt_planner::{Planner, plan_and_resolve};
        let d = self.domain.clone();
        let defaults = |l: &mut Leaf| d.planned_defaults(l);
        let library = self.skills.as_ref().unwrap_or(d.library());
        let planner = Planner::new(library, self.params.planner.clone(), &defaults);
        let held = |w: &D::PlanningWorld| d.held(w);
        let goal_texts = bt_core::goals::goal_texts(seed, d.library());
        // The worker is the only user of its resolvers; a poisoned lock still holds them.
        let mut resolvers = lock(&self.resolvers);
        let mut chain = ResolverChain {
            resolvers: &mut resolvers[..],
            failures: Vec::new(),
        };
        let use_resolver = self.variant.translates() && !chain.resolvers.is_empty();
        let scene = d.scene_info();
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            plan_and_resolve(
                &planner,
                seed,
                &mut || d.planning_world(),
                &held,
                use_resolver.then_some(&mut chain as &mut dyn bt_core::goals::Resolver),
                &scene,
                &goal_texts,
            )
        }));
        let failures = std::mem::take(&mut chain.failures);
        drop(resolvers);
        for (name, message) in failures {
            self.warning(Some(run), &format!("resolver ({name})"), message);
        }
        match outcome {
            Ok(Ok(r)) => {
                if let Some(why) = &r.kept_seed {
                    self.warning(
                        Some(run),
                        "planner",
                        format!("{why}; the sent tree is the seed"),
                    );
                }
                self.emitter.emit(Event::Planned {
                    run,
                    tree: r.tree.clone(),
                    text: self.text(&r.tree),
                    rounds: r
                        .rounds
                        .iter()
                        .map(|x| PlanRound {
                            action: x.action.clone(),
                            failure: x.message.clone(),
                            added: x.inserted.clone(),
                        })
                        .collect(),
                    reordered: r.plan.reordered.clone(),
                });
                r.tree
            }
            Ok(Err(e)) => {
                self.warning(
                    Some(run),
                    "planner",
                    format!("{e}; the sent tree is the seed"),
                );
                seed.clone()
            }
            Err(_) => {
                self.warning(
                    Some(run),
                    "planner",
                    "the planner panicked (a custom world?); the sent tree is the seed".into(),
                );
                seed.clone()
            }
        }
    }

    #[cfg(not(feature = "planner"))]
    pub(super) fn plan(&self, run: RunId, seed: &BehaviorTree) -> BehaviorTree {
        self.warning(
            Some(run),
            "planner",
            "not in this build (feature planner); the sent tree is the seed".into(),
        );
        seed.clone()
    }
}

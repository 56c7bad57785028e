//! The BO run (docs/algorithms.md, "Bayesian optimisation"): the current values first, then
//! max(5, d) exploratory points (in the trust region around the best sample, or uniform as
//! the study drew them; a focused run draws `focused_design` points first, a share of them
//! uniform), then the point of highest expected improvement, one evaluation per step. A
//! new seed with the same structure continues the run; a new structure restarts.

use crate::params::BoValidParams;
use crate::surrogate::{EiSearch, Fit, FitSettings, SampleLimits, Surrogate, maximise_ei};
use crate::trust_region::TrustRegion;
use bt_core::param_vector::{Decoding, Variable, decode, encode, structure_key, variables};
use bt_core::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::{BTreeSet, VecDeque};
use std::time::Instant;

mod snapshot;

/// How the next point is chosen.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Strategy {
    Bayesian,
    Random,
}

/// Bayesian optimisation of a fixed-structure tree's continuous parameters.
pub struct Bo<'s, S: Simulator, F> {
    params: BoValidParams,
    library: NodeLibrary,
    sim: &'s S,
    make_scorer: F,
    strategy: Strategy,
    rng: Xoshiro256PlusPlus,
    seed: Option<BehaviorTree>,
    /// The subtrees of `seed` the run is confined to (empty: all of it).
    focus: Vec<NodeId>,
    structure: String,
    vars: Vec<Variable>,
    xs: Vec<Vec<f64>>,
    ys: Vec<f64>,
    queue: VecDeque<Vec<f64>>,
    /// The string forms of the trees simulated (a repeat is not a new sample).
    cache: BTreeSet<String>,
    best: Option<Candidate>,
    /// Last fitted hyperparameters and the sample count they were fitted at.
    hyper: Option<(crate::surrogate::Hyper, usize)>,
    /// The region candidates are drawn from (with `trust_region`).
    region: TrustRegion,
    /// Initial-design points still to draw (after the queued ones).
    initial: usize,
    /// Steps in a row whose tree was simulated before.
    repeats: usize,
    /// Whether the trust region was restarted since the last new sample.
    restarted: bool,
    /// Points of a focused run's design still to draw (`focused_design`).
    design: usize,
    /// The best tree of a restored checkpoint, simulated again by the next step.
    restored_best: Option<BehaviorTree>,
}

/// After this many steps in a row that propose only trees simulated before, the trust
/// region restarts at its full size; after as many more with no new sample (a small grid of
/// coarse values, say), the run reports that it has nothing new to try.
///
/// Why the restart: the region halves only on new samples, so once its points all round
/// onto the best tree (a side of 0.00625 on two_settings' 28 variables, 0.025 on place
/// offsets 0.4 m wide) it never shrinks far enough to restart itself; two_settings' NO_GP
/// runs ended so after 150-320 s of a 600 s budget (experiments/README.md).
pub(crate) const MAX_REPEATS: usize = 50;

impl<S: Simulator, F> std::fmt::Debug for Bo<'_, S, F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Bo")
            .field("variables", &self.vars.len())
            .field("samples", &self.ys.len())
            .finish()
    }
}

impl<'s, S, F, Sc> Bo<'s, S, F>
where
    S: Simulator,
    F: Fn() -> Sc,
    Sc: Scorer,
{
    /// BO with `params` over trees of `library`, evaluated by `sim`.
    pub fn new(params: BoValidParams, library: NodeLibrary, sim: &'s S, make_scorer: F) -> Self {
        Self::with_strategy(params, library, sim, make_scorer, Strategy::Bayesian)
    }

    /// Random search on the same variables: the baseline BO is measured against.
    pub fn random_search(
        params: BoValidParams,
        library: NodeLibrary,
        sim: &'s S,
        make_scorer: F,
    ) -> Self {
        Self::with_strategy(params, library, sim, make_scorer, Strategy::Random)
    }

    fn with_strategy(
        params: BoValidParams,
        library: NodeLibrary,
        sim: &'s S,
        make_scorer: F,
        strategy: Strategy,
    ) -> Self {
        let rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
        Bo {
            params,
            library,
            sim,
            make_scorer,
            strategy,
            rng,
            seed: None,
            focus: Vec::new(),
            structure: String::new(),
            vars: Vec::new(),
            xs: Vec::new(),
            ys: Vec::new(),
            queue: VecDeque::new(),
            cache: BTreeSet::new(),
            best: None,
            hyper: None,
            region: TrustRegion::default(),
            initial: 0,
            repeats: 0,
            restarted: false,
            restored_best: None,
            design: 0,
        }
    }

    /// The variables being optimised.
    pub fn variables(&self) -> &[Variable] {
        &self.vars
    }

    /// Samples so far: points in [0, 1]^d and their scores.
    pub fn samples(&self) -> (&[Vec<f64>], &[f64]) {
        (&self.xs, &self.ys)
    }

    fn random_point(&mut self) -> Vec<f64> {
        (0..self.vars.len())
            .map(|_| self.rng.random::<f64>())
            .collect()
    }

    /// The best sample so far.
    fn incumbent(&self) -> Option<Vec<f64>> {
        self.ys
            .iter()
            .enumerate()
            .max_by(|a, b| a.1.total_cmp(b.1))
            .map(|(i, _)| self.xs[i].clone())
    }

    /// A point to try without the surrogate: uniform for random search, the study's
    /// design and a focused run's design (`focused_design`), in the trust region around the
    /// best sample otherwise.
    fn exploratory_point(&mut self) -> Vec<f64> {
        if self.design > 0 {
            self.design -= 1;
            let share = self.params.focused_uniform;
            // No draw at a share of 1, so such a design is the same uniform points.
            if share >= 1.0 || self.rng.random::<f64>() < share {
                return self.random_point();
            }
        }
        match self.incumbent() {
            Some(c) if self.params.trust_region && self.strategy == Strategy::Bayesian => {
                let moved = self.moved();
                let mut x = self.region.candidate(&c, moved, &mut self.rng);
                self.maybe_snap(&mut x, &c);
                x
            }
            _ => self.random_point(),
        }
    }

    /// How many coordinates the next trust-region candidate moves in expectation:
    /// `perturbed`, or log-uniform between `fewest_moved` and it (no draw when they are
    /// equal, so the default run is what it was).
    fn moved(&mut self) -> f64 {
        let (lo, hi) = (self.params.fewest_moved, self.params.perturbed);
        if lo >= hi {
            return hi;
        }
        (lo.ln() + self.rng.random::<f64>() * (hi.ln() - lo.ln())).exp()
    }

    /// A share of the trust-region candidates (`snapped_share`, drawn per candidate) put
    /// every coarse coordinate they move onto its grid; the others may keep a value of the
    /// centre's that is off the grid ([`bt_core::param_vector::Decoding`]).
    ///
    /// Why both: a planned tree's off-grid approach angles are right on cubes_and_bowl and
    /// trashpicking, where snapping them away made every candidate worse; on two_settings
    /// the white plate's planned angle is what blocks a goal, and candidates that snap
    /// every angle they move found the way round (bt-bo/README.md, "Values off the grid").
    fn maybe_snap(&mut self, x: &mut [f64], centre: &[f64]) {
        let share = self.params.snapped_share;
        if share <= 0.0 || self.rng.random::<f64>() < 1.0 - share {
            return;
        }
        for (i, v) in self.vars.iter().enumerate() {
            if v.grid > 0.0 && x[i] != centre[i] {
                let value = v.lower + x[i] * (v.upper - v.lower);
                let g = bt_core::library::ParamType::snap(value, v.lower, v.upper, v.grid);
                x[i] = ((g - v.lower) / (v.upper - v.lower)).clamp(0.0, 1.0);
            }
        }
    }

    /// EI candidates and the box the local search stays in.
    fn ei_candidates(&mut self) -> (Vec<Vec<f64>>, Vec<f64>, Vec<f64>) {
        let d = self.vars.len();
        let n = self.params.random_candidates;
        match self.incumbent().filter(|_| self.params.trust_region) {
            Some(c) => {
                let points = (0..n)
                    .map(|_| {
                        let moved = self.moved();
                        let mut x = self.region.candidate(&c, moved, &mut self.rng);
                        self.maybe_snap(&mut x, &c);
                        x
                    })
                    .collect();
                let (lo, hi) = self.region.bounds(&c);
                (points, lo, hi)
            }
            None => (
                (0..n).map(|_| self.random_point()).collect(),
                vec![0.0; d],
                vec![1.0; d],
            ),
        }
    }
}

/// The variables of `seed` inside the subtrees at `focus` (all of them when `focus` is
/// empty or holds none), the key that says whether two seeds share a run (the
/// structure's, with the kept variables' places when the focus leaves some out) and the
/// values of the variables left out, in [0, 1].
///
/// Why a focus: a goal subtree GP dropped and the parameter search took along has a few
/// parameters among the tree's 30 to 50; moved with all of them (20 at a time, the trust
/// region's default), its own rarely move far enough for its goal to hold (two_settings,
/// docs/together.md).
fn focused(
    seed: &BehaviorTree,
    library: &NodeLibrary,
    focus: &[NodeId],
) -> (Vec<Variable>, String, Vec<f64>) {
    let all = variables(seed, library);
    let mut key = structure_key(seed, library);
    let inside: BTreeSet<NodeId> = focus
        .iter()
        .filter_map(|id| seed.find(*id))
        .flat_map(|n| n.preorder().into_iter().map(Node::id))
        .collect();
    let kept: Vec<usize> = (0..all.len())
        .filter(|&i| inside.contains(&all[i].node))
        .collect();
    if kept.is_empty() || kept.len() == all.len() {
        return (all, key, Vec::new());
    }
    let places: Vec<String> = kept.iter().map(usize::to_string).collect();
    key.push_str(&format!(" | variables {}", places.join(",")));
    let x = encode(seed, &all);
    let rest = (0..all.len())
        .filter(|&i| !inside.contains(&all[i].node))
        .map(|i| x[i])
        .collect();
    (
        kept.into_iter().map(|i| all[i].clone()).collect(),
        key,
        rest,
    )
}

impl<S, F, Sc> Suggester for Bo<'_, S, F>
where
    S: Simulator,
    F: Fn() -> Sc,
    Sc: Scorer,
{
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        self.init_focused(seed, &[])
    }

    fn init_focused(&mut self, seed: &BehaviorTree, focus: &[NodeId]) -> Result<(), CoreError> {
        bt_core::validate::validate(seed, &self.library)?;
        let (vars, structure, rest) = focused(seed, &self.library, focus);
        // A focused run's samples scored the variables left out at their old values: a
        // seed that moved those starts a new run.
        let old_rest = self
            .seed
            .as_ref()
            .map(|s| focused(s, &self.library, &self.focus).2);
        let design = if rest.is_empty() {
            0
        } else {
            self.params.focused_design
        };
        if structure == self.structure && old_rest == Some(rest) && !self.ys.is_empty() {
            // Same structure, new values: continue with them next (the ids may differ).
            self.vars = vars;
            self.queue.push_front(encode(seed, &self.vars));
        } else {
            self.structure = structure;
            self.rng = Xoshiro256PlusPlus::seed_from_u64(self.params.seed);
            self.vars = vars;
            self.xs.clear();
            self.ys.clear();
            self.queue.clear();
            self.best = None;
            self.hyper = None;
            self.region = TrustRegion::default();
            self.initial = self.params.min_initial.max(self.vars.len()).max(design);
            self.design = design;
            self.repeats = 0;
            self.restarted = false;
            self.queue.push_back(encode(seed, &self.vars));
        }
        self.seed = Some(seed.clone());
        self.focus = focus.to_vec();
        self.restored_best = None;
        Ok(())
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let seed = self
            .seed
            .clone()
            .ok_or(CoreError::NotInitialised { method: "BO" })?;
        if self.vars.is_empty() && !self.ys.is_empty() {
            return Ok(StepReport {
                finished: true,
                ..StepReport::default()
            });
        }
        if let Some(tree) = self.restored_best.take() {
            // After a restore: the best tree's score again, before new samples.
            let score = self.sim.episode(&tree, &mut (self.make_scorer)())?;
            self.best = Some(Candidate { tree, score });
            let mut report = StepReport {
                evaluations: 1,
                ..StepReport::default()
            };
            report
                .metrics
                .insert("samples".into(), self.ys.len() as f64);
            return Ok(report);
        }
        let mut report = StepReport::default();
        let start = Instant::now();
        let x = match self.queue.pop_front() {
            Some(x) => x,
            None if self.initial > 0 || self.strategy == Strategy::Random || self.xs.len() < 2 => {
                self.initial = self.initial.saturating_sub(1);
                self.exploratory_point()
            }
            None => {
                let n = self.ys.len();
                // Refit every `refit_every` samples, from friedrich's heuristics (starting from
                // the last fit was faster but repaired less: bt-bo/README.md); reuse in between.
                let fit = match self.hyper.clone() {
                    Some((h, at)) if n < at + self.params.refit_every => Fit::Reuse(h),
                    _ => Fit::Fresh,
                };
                let refit = !matches!(fit, Fit::Reuse(_));
                let centre = self.incumbent().unwrap_or_default();
                let limits = SampleLimits {
                    train: self.params.train_samples,
                    fit: self.params.fit_samples,
                };
                let settings = FitSettings {
                    noise: self.params.noise,
                    iterations: self.params.fit_iterations,
                    ard: self.params.ard,
                };
                let s = Surrogate::fit_near(&self.xs, &self.ys, &centre, limits, settings, fit);
                if refit {
                    self.hyper = Some((s.hyper(), n));
                }
                let fit = start.elapsed().as_secs_f64() * 1000.0;
                let (candidates, lo, hi) = self.ei_candidates();
                let search = EiSearch {
                    xi: self.params.xi,
                    starts: self.params.local_starts,
                    iterations: self.params.local_iterations,
                    lower: &lo,
                    upper: &hi,
                };
                let (x, ei) = maximise_ei(&s, candidates, search);
                report.work = self.params.step_work;
                report.metrics.insert("fit_ms".into(), fit);
                report.metrics.insert("ei".into(), ei);
                report.metrics.insert("region".into(), self.region.length);
                x
            }
        };
        report
            .metrics
            .insert("choose_ms".into(), start.elapsed().as_secs_f64() * 1000.0);
        let how = Decoding {
            decimals: Some(self.params.decimals),
            snap_coarse: self.params.snap_coarse,
        };
        // The seed's own point decodes to the seed exactly: it is evaluated as it is.
        let tree = decode(&seed, &self.vars, &x, how, &self.library);
        let key = export(&tree, &self.library, Format::StringForm);
        let score = match self.cache.contains(&key) {
            true => {
                // A tree simulated before (rounding or a coarse grid mapped the point onto
                // an earlier one): not a new sample, which would only make the surrogate
                // ill-conditioned; an exploratory point comes next.
                self.repeats += 1;
                if self.repeats >= MAX_REPEATS && self.params.trust_region && !self.restarted {
                    self.region = TrustRegion::default();
                    (self.repeats, self.restarted) = (0, true);
                    report.metrics.insert("restart".into(), 1.0);
                }
                let next = self.exploratory_point();
                self.queue.push_front(next);
                report.finished = self.repeats >= MAX_REPEATS;
                report
                    .metrics
                    .insert("samples".into(), self.ys.len() as f64);
                return Ok(report);
            }
            false => {
                let s = self.sim.episode(&tree, &mut (self.make_scorer)())?;
                report.evaluations = 1;
                (self.repeats, self.restarted) = (0, false);
                self.cache.insert(key);
                s
            }
        };
        // The sample is the rounded point that was simulated.
        self.xs.push(encode(&tree, &self.vars));
        self.ys.push(score.value);
        let improved = self
            .best
            .as_ref()
            .is_none_or(|b| score.value > b.score.value);
        if self.ys.len() > 1 {
            // TuRBO's rule: only an improvement by 0.1 % of the best counts as a success.
            let clear = self
                .best
                .as_ref()
                .is_none_or(|b| score.value > b.score.value + 1e-3 * b.score.value.abs());
            self.region.update(clear);
        }
        if improved {
            self.best = Some(Candidate { tree, score });
        }
        report.metrics.insert(
            "best".into(),
            self.best.as_ref().map_or(f64::NAN, |b| b.score.value),
        );
        report
            .metrics
            .insert("samples".into(), self.ys.len() as f64);
        report.finished = self.vars.is_empty();
        Ok(report)
    }

    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }

    fn snapshot(&self) -> Option<serde_json::Value> {
        self.save()
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        self.load(snapshot)
    }
}

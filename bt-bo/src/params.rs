//! BO parameters in bt-core's one pattern: [`BoParams`] (from [`BoParams::default`], ours,
//! or [`BoParams::study`], the study's design) checked once into [`BoValidParams`], the only
//! kind [`crate::Bo`] accepts.

use bt_core::params::ParamError;

bt_core::algorithm_params! {
    /// Checked BO settings, the only kind [`crate::Bo`] accepts; one getter per setting.
    valid BoValidParams;
    /// Unchecked BO settings: a consuming builder starting from our defaults
    /// ([`BoParams::default`]) or the study's design ([`BoParams::study`]), checked with
    /// [`bt_core::params::ParamGuard::check`].
    params BoParams;
    rules rules;
    fields {
        /// Exploration margin of expected improvement, in standardised units (1e-4; >= 0).
        xi: f64 = 1e-4,
        /// Random points EI is evaluated at per step (100; >= 1).
        random_candidates: usize = 100,
        /// Local searches (Nelder-Mead, argmin) from the best random points (5).
        local_starts: usize = 5,
        /// Iterations of each local search (40).
        local_iterations: u64 = 40,
        /// Random points after the current values, at least this many and at least the
        /// number of variables (5).
        min_initial: usize = 5,
        /// Decimals values are rounded to before simulating (2; 0 to 9).
        decimals: i32 = 2,
        /// Observation noise of the surrogate, standardised units (1e-4; > 0; refitted).
        noise: f64 = 1e-4,
        /// ADAM iterations of each hyperparameter refit (60).
        fit_iterations: usize = 60,
        /// Refit the hyperparameters after this many new samples (5; >= 1; 1 = every step);
        /// in between the surrogate is retrained on the last fit. Measured: the ADAM refit is
        /// most of a step (about 100 ms at 200 samples in 10-D against about 10 ms without).
        refit_every: usize = 5,
        /// Samples nearest the best one that train the surrogate (256; >= 2): the exact
        /// GP's cost is cubic in its samples, so BO's step stays bounded at any sample count
        /// (TuRBO's local model; bt-bo/README.md has the step times). Not in the study.
        train_samples: usize = 256,
        /// Samples nearest the best one that a refit fits the hyperparameters on (96;
        /// >= 2, at most `train_samples`): the ADAM refit is the slowest part of a step.
        fit_samples: usize = 96,
        /// Search in a trust region around the best sample (true): the initial points and
        /// the EI candidates move a random subset of its coordinates within a box that grows
        /// on improvements and shrinks on failures (`trust_region.rs`). False is the study's
        /// uniform draw over [0, 1]^d. Measured on the perturbed reference solutions
        /// (bt-bo/README.md).
        trust_region: bool = true,
        /// One kernel length scale per variable (ARD; true) instead of one shared (false,
        /// the study's isotropic kernel). Measured on the perturbed reference solutions
        /// (bt-bo/README.md).
        ard: bool = true,
        /// Expected number of coordinates a trust-region candidate moves (20, TuRBO's
        /// `min(1, 20/d)` per coordinate; > 0).
        perturbed: f64 = 20.0,
        /// The fewest coordinates a trust-region candidate moves in expectation (20, as
        /// `perturbed`; > 0, at most `perturbed`): below `perturbed`, each candidate draws its
        /// own expected count log-uniformly between the two, so some move one or two
        /// parameters of a tree that is nearly right and others move many
        /// (bt-bo/README.md, "Sparse and dense moves").
        fewest_moved: f64 = 20.0,
        /// Snap the values BO proposes to their parameter's coarse grid (true; e.g. the
        /// study's angles in 1.57 rad steps). The seed's own values are evaluated as they
        /// are either way.
        snap_coarse: bool = true,
        /// Share of trust-region candidates that put every coarse coordinate they move
        /// onto its grid (0.5; 0 to 1); the others keep the centre's own value where it is
        /// nearer than the grid (bt-bo/README.md, "Values off the grid").
        snapped_share: f64 = 0.5,
        /// A surrogate step's computing (fit and EI search) in episodes' worth, reported as
        /// its `StepReport::work` (75; >= 0): a step took 28 to 43 ms and an episode 0.36
        /// to 0.75 ms, 48 to 79 episodes' worth (bt-bo/README.md, "A step's cost").
        step_work: f64 = 75.0,
        /// Points drawn uniformly over a focused run's variables after its current values
        /// (300; 0: trust-region points as in any run), when the focus leaves variables out
        /// ([`bt_core::Suggester::init_focused`]). Why: the subtrees in focus were taken
        /// along from another tree, where their values worked; here their goal fails, so
        /// the values are no centre to search around, and their few variables (10 on
        /// two_settings' white knife) leave uniform points a chance (bt-bo/README.md,
        /// "A focused run's design"). Such points cost one episode each, no surrogate.
        focused_design: usize = 300,
        /// Share of the focused design's points drawn uniformly (0.5; 0 to 1); the others
        /// are trust-region points around the given values, which were right on some runs
        /// (bt-bo/README.md, "A focused run's design").
        focused_uniform: f64 = 0.5,
        /// Seed of the run's generator (0).
        seed: u64 = 0,
    }
}

impl BoParams {
    /// The study's design: our defaults without the trust region (uniform draws over
    /// [0, 1]^d) and with one shared length scale. [`BoParams::default`] repairs perturbed
    /// solutions better (bt-bo/README.md).
    pub fn study() -> Self {
        Self::default().trust_region(false).ard(false)
    }
}

fn rules(p: &BoValidParams) -> Result<(), ParamError> {
    let bad = |name, value: &dyn std::fmt::Display, rule: &str| {
        Err(ParamError::new("BO", name, value, rule))
    };
    if !p.xi.is_finite() || p.xi < 0.0 {
        return bad("xi", &p.xi, "must be a finite number >= 0");
    }
    if !(0.0..=1.0).contains(&p.snapped_share) {
        return bad("snapped_share", &p.snapped_share, "must be from 0 to 1");
    }
    if !(0.0..=1.0).contains(&p.focused_uniform) {
        return bad("focused_uniform", &p.focused_uniform, "must be from 0 to 1");
    }
    if !p.step_work.is_finite() || p.step_work < 0.0 {
        return bad("step_work", &p.step_work, "must be a finite number >= 0");
    }
    if !p.noise.is_finite() || p.noise <= 0.0 {
        return bad("noise", &p.noise, "must be a finite number > 0");
    }
    if !p.perturbed.is_finite() || p.perturbed <= 0.0 {
        return bad("perturbed", &p.perturbed, "must be a finite number > 0");
    }
    if !p.fewest_moved.is_finite() || p.fewest_moved <= 0.0 || p.fewest_moved > p.perturbed {
        return bad(
            "fewest_moved",
            &p.fewest_moved,
            "must be > 0 and at most perturbed",
        );
    }
    if p.random_candidates == 0 {
        return bad("random_candidates", &0, "must be at least 1");
    }
    if p.fit_samples < 2 {
        return bad("fit_samples", &p.fit_samples, "must be at least 2");
    }
    if p.train_samples < p.fit_samples {
        return bad(
            "train_samples",
            &p.train_samples,
            "must be at least fit_samples",
        );
    }
    if p.refit_every == 0 {
        return bad("refit_every", &0, "must be at least 1");
    }
    if !(0..=9).contains(&p.decimals) {
        return bad("decimals", &p.decimals, "must be 0 to 9");
    }
    Ok(())
}

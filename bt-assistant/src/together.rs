//! Structure search and parameter search in one run (FULL with structure changes on and
//! `[together] enabled`): GP and BO take steps in turn by a schedule that gives their cost
//! to whichever has been improving, and share what they find (docs/together.md).
//!
//! Why: alone, GP's shorter trees can drop a subtree that parameter search would have made
//! work (two_settings' white place setting), and BO cannot change structure. Each step is
//! chosen from counted costs (episodes and the work a step reports) and scores only, never
//! the clock, so a run with an evaluation budget is the same whatever the threads.

use bt_core::params::ParamError;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

bt_core::algorithm_params! {
    /// Checked settings of [`Together`]; one getter per setting.
    valid TogetherValidParams;
    /// Settings of GP and BO together (`[together]` in a config), checked with
    /// [`bt_core::params::ParamGuard::check`].
    params TogetherParams;
    rules rules;
    fields {
        /// Run FULL's structure search and parameter search together when structure changes
        /// are on (true; false: GP alone, as the study did, and as a build without feature
        /// `bo` runs).
        enabled: bool = true,
        /// The least share of the cost either part gets while both can step (0.25; 0 to
        /// 0.5); a step's cost is its episodes plus the work it reports
        /// (`StepReport::work`, e.g. `[bo] step_work`).
        floor: f64 = 0.25,
        /// Weight of the past in each part's credit, its score gain per unit of cost over
        /// its recent steps (0.9; 0 to below 1): the part with more credit steps next.
        decay: f64 = 0.9,
        /// Steps of the parameter part without a gain of its own after which it moves to the
        /// run's best tree, when that came from the structure part (200; >= 1).
        patience: u64 = 200,
        /// The least gain of a part's own best, relative to its magnitude, that counts
        /// towards `patience` as a gain (0.001, TuRBO's rule for a success; 0 to below 1;
        /// 0: any gain). Why: a parameter part whose trust region has shrunk keeps finding
        /// gains of a few hundredths on a tree far below the run's best and never stalls.
        clear_gain: f64 = 0.001,
        /// Hand each part's finds to the other: a gain of the parameter part joins the
        /// structure part's population, a stalled parameter part moves to the structure
        /// part's best (true; false: the two search side by side under one schedule, the
        /// ablation of sharing).
        share: bool = true,
        /// A stalled parameter part that moves to the structure part's best, when that tree
        /// leaves a goal unreached, takes along the goal subtrees it lacks (root-level
        /// Fallbacks whose goal condition it has not), from its own tree, else from the seed
        /// (true; false: it moves to that tree as it is).
        keep_goals: bool = true,
        /// A goal subtree taken along (`keep_goals`) gets each condition that stands
        /// unguarded in one of its Sequences expanded into the subtree that achieves it, as
        /// the planner would (`robot near "white fork"?` becomes a Fallback that drives
        /// there), when the run has an expansion ([`Together::with_goal_expansion`]; the
        /// assistant's runs do when they plan) (true; false: the subtree as it is).
        guard_kept: bool = true,
        /// The parameter part that takes goal subtrees along (`keep_goals`) tunes only
        /// their parameters, the rest of the tree as the structure part left it
        /// ([`Suggester::init_focused`]) (true; false: every parameter of the tree).
        focus_kept: bool = true,
        /// The least share of the cost, counted from its move, that the parameter part gets
        /// while it tunes goal subtrees it took along (`keep_goals`) and the run's best
        /// still leaves a goal unreached (0.5; `floor` to 1; `floor`: the floor alone).
        /// Why: such a subtree's goal holds only after hundreds of steps, while the
        /// structure part's crumbs of gain on its shorter tree keep the credit.
        kept_share: f64 = 0.5,
        /// While the run's best (the structure part's) leaves a goal unreached, a parameter
        /// part on a tree of its own whose best trails it counts only gains that raise the
        /// run's best towards `patience` (true; false: every clear gain of its own).
        trailing_stalls: bool = true,
        /// Steps without a gain of its own after which a parameter part tuning subtrees it
        /// took along moves to the run's best again (600; >= 1), in place of `patience`.
        /// Why: a focused BO first draws `[bo] focused_design` (300) points, and cut
        /// off at 200 steps it moved 12 times in one two_settings run, each move starting
        /// its design again (docs/together.md).
        kept_patience: u64 = 600,
        /// While the parameter part tunes subtrees it took along, each clear gain of its
        /// own joins the structure part's population, though below the run's best (true;
        /// false: only gains that raise the run's best). Why: its tree holds the goal
        /// subtree the structure part's best lacks, and the structure part finishes such a
        /// tree in a few hundred episodes (docs/together.md).
        offer_kept: bool = true,
    }
}

fn rules(p: &TogetherValidParams) -> Result<(), ParamError> {
    let bad = |name, value: &dyn std::fmt::Display, rule: &str| {
        Err(ParamError::new("together", name, value, rule))
    };
    if !(0.0..=0.5).contains(&p.floor) {
        return bad("floor", &p.floor, "must be from 0 to 0.5");
    }
    if !(0.0..1.0).contains(&p.decay) {
        return bad("decay", &p.decay, "must be from 0 to below 1");
    }
    if !(0.0..1.0).contains(&p.clear_gain) {
        return bad("clear_gain", &p.clear_gain, "must be from 0 to below 1");
    }
    if p.kept_patience == 0 {
        return bad("kept_patience", &0, "must be at least 1");
    }
    if !(p.floor..=1.0).contains(&p.kept_share) {
        return bad("kept_share", &p.kept_share, "must be from floor to 1");
    }
    if p.patience == 0 {
        return bad("patience", &0, "must be at least 1");
    }
    Ok(())
}

/// One part's figures: what the schedule decides on and what `finished.metrics` reports.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
struct Tally {
    steps: u64,
    evaluations: u64,
    /// Episodes plus reported work (`StepReport::work`), summed over its steps.
    #[serde(default)]
    cost: f64,
    /// Steps that raised the run's best.
    improvements: u64,
    credit: f64,
    /// Steps since the part's own best last rose.
    since_gain: u64,
    done: bool,
}

/// How a condition becomes the subtree that achieves it when it fails (the planner's
/// expansion, Fallback(condition, Sequence(preconditions, action)); `None` for a condition
/// no action achieves): see [`Together::with_goal_expansion`].
pub type Expansion<'s> = dyn Fn(&Leaf) -> Option<Node> + 's;

/// A part: its name (`gp`, `bo` or a registered optimiser's) and the optimiser.
pub type Part<'s> = (String, Box<dyn Suggester + 's>);

/// A structure optimiser and a parameter optimiser as one [`Suggester`]: one step is one
/// step of either. A gain of the parameter part is offered to the structure part
/// ([`Suggester::inject`]); a parameter part that stalls moves to the run's best tree.
///
/// ```
/// use bt_assistant::{Together, TogetherParams};
/// use bt_core::params::ParamGuard;
/// use bt_core::prelude::*;
/// /// Proposes its seed with a score that grows by `gain` per step.
/// struct Climb { gain: f64, best: Option<Candidate> }
/// impl Suggester for Climb {
///     fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
///         self.best = Some(Candidate { tree: seed.clone(), score: Score::default() });
///         Ok(())
///     }
///     fn step(&mut self) -> Result<StepReport, CoreError> {
///         let best = self.best.as_mut().unwrap();
///         best.score.value += self.gain;
///         Ok(StepReport { evaluations: 1, ..StepReport::default() })
///     }
///     fn best(&self) -> Option<&Candidate> { self.best.as_ref() }
/// }
/// let parts = [("a", 1.0), ("b", 3.0)]
///     .map(|(n, gain)| (n.to_string(), Box::new(Climb { gain, best: None }) as Box<dyn Suggester>));
/// let [a, b] = parts;
/// let mut t = Together::new(TogetherParams::default().check()?, a, b);
/// let seed = BehaviorTree::new(Node::sequence(vec![Node::leaf(Leaf::action("idle", []))]))?;
/// t.init(&seed)?;
/// let mut by = Vec::new();
/// for _ in 0..20 {
///     t.step()?;
///     by.push(t.last_part().unwrap().to_string());
/// }
/// // The faster climber takes most steps; the floor keeps a quarter for the other.
/// assert!(by.iter().filter(|p| *p == "b").count() >= 12);
/// assert!(by.iter().filter(|p| *p == "a").count() >= 5);
/// # Ok::<(), Box<dyn std::error::Error>>(())
/// ```
pub struct Together<'s> {
    params: TogetherValidParams,
    /// Structure first, parameters second.
    parts: [Part<'s>; 2],
    tally: [Tally; 2],
    /// The last reports' metrics, per part.
    metrics: [BTreeMap<String, f64>; 2],
    best: Option<Candidate>,
    /// The part whose tree is `best`.
    best_from: Option<usize>,
    last: Option<usize>,
    remaining: Option<u64>,
    /// The best score of a restored snapshot, until a part's step raises it (the parts
    /// simulate their trees again).
    restored: Option<f64>,
    /// The tree of `init` (a restore follows an `init` with the same seed).
    seed: Option<BehaviorTree>,
    /// Expands the unguarded conditions of a goal subtree taken along (`keep_goals`).
    expand: Option<Box<Expansion<'s>>>,
    /// The parts' costs when the parameter part last took goal subtrees along, while it
    /// tunes them (`kept_share`).
    kept: Option<[f64; 2]>,
}

impl std::fmt::Debug for Together<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Together")
            .field("parts", &[&self.parts[0].0, &self.parts[1].0])
            .field("tally", &self.tally)
            .finish()
    }
}

/// Whether one of the goals the score was measured against does not hold.
fn misses_a_goal(score: &Score) -> bool {
    score.goals.iter().any(|g| !g.holds)
}

const STRUCTURE: usize = 0;
const PARAMETERS: usize = 1;

impl<'s> Together<'s> {
    /// `structure` (GP's place) and `parameters` (BO's place) as one run.
    pub fn new(params: TogetherValidParams, structure: Part<'s>, parameters: Part<'s>) -> Self {
        Together {
            params,
            parts: [structure, parameters],
            tally: Default::default(),
            metrics: Default::default(),
            best: None,
            best_from: None,
            last: None,
            remaining: None,
            restored: None,
            seed: None,
            expand: None,
            kept: None,
        }
    }

    /// A goal subtree the parameter part takes along (`[together] keep_goals`) gets each
    /// condition that stands unguarded in one of its Sequences replaced by `expand`'s
    /// subtree for it, e.g. `robot near "fork"?` by a Fallback that drives there when it
    /// fails (the planner's expansion; `[together] guard_kept`). Why: a subtree planned for
    /// its own place in the goal order relies on the state the subtrees before it left,
    /// which another tree's subtrees do not leave (docs/together.md).
    pub fn with_goal_expansion(mut self, expand: Box<Expansion<'s>>) -> Self {
        self.expand = Some(expand);
        self
    }

    /// The part to step next: the only one left, one whose cost is below its floor's share,
    /// else the one of more credit (less cost on a tie, the structure part on a full tie).
    fn choose(&self) -> Option<usize> {
        let live: Vec<usize> = (0..2).filter(|&i| !self.tally[i].done).collect();
        if live.len() < 2 {
            return live.first().copied();
        }
        if let Some([a, b]) = self
            .kept
            .filter(|_| self.params.kept_share > self.params.floor)
        {
            let (gp, bo) = (self.tally[0].cost - a, self.tally[1].cost - b);
            if bo < self.params.kept_share * (gp + bo) {
                return Some(PARAMETERS);
            }
        }
        let total = self.tally[0].cost + self.tally[1].cost;
        if let Some(&i) = live
            .iter()
            .find(|&&i| self.tally[i].cost < self.params.floor * total)
        {
            return Some(i);
        }
        let [a, b] = &self.tally;
        Some(match a.credit.total_cmp(&b.credit) {
            std::cmp::Ordering::Greater => STRUCTURE,
            std::cmp::Ordering::Less => PARAMETERS,
            std::cmp::Ordering::Equal if b.cost < a.cost => PARAMETERS,
            std::cmp::Ordering::Equal => STRUCTURE,
        })
    }

    /// Shares what part `i`'s step found: a parameter gain goes into the structure part's
    /// population; a stalled parameter part moves to a better tree of the structure part.
    fn share(&mut self, i: usize, raised: bool) -> Result<(), CoreError> {
        if !self.params.share {
            return Ok(());
        }
        if i == PARAMETERS
            && raised
            && let Some(c) = &self.best
        {
            self.parts[STRUCTURE].1.inject(&c.tree)?;
        }
        let patience = match self.kept {
            Some(_) => self.params.kept_patience,
            None => self.params.patience,
        };
        let stalled = self.tally[PARAMETERS].since_gain >= patience || self.tally[PARAMETERS].done;
        if stalled
            && self.best_from == Some(STRUCTURE)
            && let Some(c) = &self.best
        {
            let mut tree = c.tree.clone();
            let mut focus = Vec::new();
            if self.params.keep_goals && misses_a_goal(&c.score) {
                // Its own tree's goal subtrees first (their values tuned), then the seed's.
                let own = self.parts[PARAMETERS].1.best().map(|c| &c.tree);
                let expand = self.expand.as_deref().filter(|_| self.params.guard_kept);
                let had = tree.root().children().len();
                for donor in [own, self.seed.as_ref()].into_iter().flatten() {
                    tree = crate::goal_graft::with_missing_goals(&tree, donor, expand);
                }
                if self.params.focus_kept {
                    focus = tree.root().children()[had..].iter().map(Node::id).collect();
                }
            }
            let took = tree.root().children().len() > c.tree.root().children().len();
            self.kept = took.then(|| [self.tally[0].cost, self.tally[1].cost]);
            self.parts[PARAMETERS].1.init_focused(&tree, &focus)?;
            let t = &mut self.tally[PARAMETERS];
            (t.since_gain, t.done) = (0, false);
            // The tree it moved to is the run's best already, not its own gain.
            self.best_from = Some(PARAMETERS);
        }
        Ok(())
    }
}

impl Suggester for Together<'_> {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        for (_, part) in &mut self.parts {
            part.init(seed)?;
        }
        self.tally = Default::default();
        self.metrics = Default::default();
        (self.best, self.best_from, self.last) = (None, None, None);
        (self.restored, self.kept) = (None, None);
        self.seed = Some(seed.clone());
        Ok(())
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let Some(i) = self.choose() else {
            return Ok(StepReport {
                finished: true,
                ..StepReport::default()
            });
        };
        let own_before = self.parts[i].1.best().map(|c| c.score.value);
        self.parts[i].1.limit_evaluations(self.remaining);
        let report = self.parts[i].1.step()?;
        self.last = Some(i);
        let own = self.parts[i].1.best().cloned();
        let before = self.best.as_ref().map(|c| c.score.value).or(self.restored);
        let gain = match (&own, before) {
            (Some(c), Some(b)) if c.score.value > b => c.score.value - b,
            _ => 0.0,
        };
        let raised = match (&own, before) {
            (Some(c), None) => c.score.value.is_finite(),
            _ => gain > 0.0,
        };
        if raised {
            self.best = own.clone();
            self.best_from = Some(i);
            if own.as_ref().is_some_and(|c| !misses_a_goal(&c.score)) {
                self.kept = None;
            }
        }
        let t = &mut self.tally[i];
        t.steps += 1;
        t.evaluations += report.evaluations;
        // A step that cost nothing (all cache hits) still counts as one episode's worth; a
        // method's work that is no finite number >= 0 counts as none.
        let work = if report.work.is_finite() && report.work > 0.0 {
            report.work
        } else {
            0.0
        };
        let cost = (report.evaluations as f64 + work).max(1.0);
        t.cost += cost;
        t.improvements += u64::from(raised && before.is_some());
        t.credit = self.params.decay * t.credit + (1.0 - self.params.decay) * gain / cost;
        let clear = self.params.clear_gain;
        let own_gain = matches!((own_before, &own),
            (Some(b), Some(c)) if c.score.value > b + clear * b.abs());
        // Gains of its own below a run's best (GP's) that misses a goal do not lead there.
        let trailing = self.params.trailing_stalls
            && i == PARAMETERS
            && self.kept.is_none()
            && self.best_from == Some(STRUCTURE)
            && self.best.as_ref().is_some_and(|b| misses_a_goal(&b.score));
        if own_gain
            && !raised
            && i == PARAMETERS
            && self.kept.is_some()
            && self.params.offer_kept
            && self.params.share
            && let Some(c) = &own
        {
            self.parts[STRUCTURE].1.inject(&c.tree)?;
        }
        let own_gain = own_gain && !trailing;
        t.since_gain = if own_gain { 0 } else { t.since_gain + 1 };
        t.done = report.finished;
        self.metrics[i] = report.metrics;
        self.share(i, raised)?;
        let mut out = StepReport {
            evaluations: report.evaluations,
            work,
            finished: self.tally.iter().all(|t| t.done),
            ..StepReport::default()
        };
        for (j, ((name, _), t)) in self.parts.iter().zip(&self.tally).enumerate() {
            let m = &mut out.metrics;
            m.insert(format!("{name}_steps"), t.steps as f64);
            m.insert(format!("{name}_evaluations"), t.evaluations as f64);
            m.insert(format!("{name}_cost"), t.cost);
            m.insert(format!("{name}_improvements"), t.improvements as f64);
            for (k, v) in &self.metrics[j] {
                m.insert(format!("{name}.{k}"), *v);
            }
        }
        Ok(out)
    }

    fn best(&self) -> Option<&Candidate> {
        // After a restore, until a step raises the saved best: the better of the parts'.
        self.best.as_ref().or_else(|| {
            let [a, b] = [0, 1].map(|i| self.parts[i].1.best());
            match (a, b) {
                (Some(x), Some(y)) if y.score.value > x.score.value => Some(y),
                (x, y) => x.or(y),
            }
        })
    }

    fn last_part(&self) -> Option<&str> {
        self.last.map(|i| self.parts[i].0.as_str())
    }

    fn limit_evaluations(&mut self, remaining: Option<u64>) {
        self.remaining = remaining;
    }

    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        self.parts[STRUCTURE].1.inject(tree)
    }

    fn snapshot(&self) -> Option<serde_json::Value> {
        let parts = [self.parts[0].1.snapshot()?, self.parts[1].1.snapshot()?];
        serde_json::to_value(Saved {
            parts,
            tally: self.tally.clone(),
            best_from: self.best_from,
            kept: self.kept,
            best: self
                .best
                .as_ref()
                .map(|c| c.score.value)
                .filter(|v| v.is_finite()),
        })
        .ok()
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        let saved: Saved =
            serde_json::from_value(snapshot.clone()).map_err(|e| CoreError::Method {
                method: "together",
                message: format!("not a snapshot of GP and BO together: {e}"),
            })?;
        for (part, s) in self.parts.iter_mut().zip(&saved.parts) {
            part.1.restore(s)?;
        }
        self.tally = saved.tally;
        (self.best_from, self.kept) = (saved.best_from, saved.kept);
        // The parts simulate their best trees again; the run's best is theirs until a step
        // raises the saved score.
        (self.best, self.restored) = (None, saved.best);
        Ok(())
    }
}

/// A [`Together`] between two steps.
#[derive(Serialize, Deserialize)]
struct Saved {
    parts: [serde_json::Value; 2],
    tally: [Tally; 2],
    best_from: Option<usize>,
    /// Absent in a checkpoint written before `kept_share`.
    #[serde(default)]
    kept: Option<[f64; 2]>,
    best: Option<f64>,
}

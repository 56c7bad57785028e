//! The `Simulator` trait: runs a tree in a world, as whole episodes or tick by tick.

use crate::error::CoreError;
use crate::observation::{EpisodeEnd, Observation};
use crate::score::{Score, Scorer};
use crate::status::Status;
use crate::tick::TickReport;
use crate::trace::Trace;
use crate::tree::{BehaviorTree, Leaf};

/// One whole episode of `tree` in `sim`, every tick's observation streamed into `scorer`,
/// the first failed action noted in [`Score::first_failure`]: what [`Simulator::episode`]
/// does unless a simulator wraps it (bt-sim catches physics panics around it).
pub fn run_episode<S: Simulator + ?Sized>(
    sim: &S,
    tree: &BehaviorTree,
    scorer: &mut dyn Scorer,
) -> Result<Score, CoreError> {
    let mut episode = sim.start(tree)?;
    let mut first_failure = None;
    while episode.end().is_none() {
        episode.tick()?;
        if first_failure.is_none() {
            first_failure = episode.report().failures.first().cloned();
        }
        scorer.observe(&episode.observation());
    }
    let mut score = scorer.finish();
    score.first_failure = score.first_failure.or(first_failure);
    Ok(score)
}

/// `run(0)` .. `run(jobs - 1)` on `threads` threads (at least 1), results in job order;
/// `None` where a job panicked. Each thread takes the next job not yet taken, so a long
/// episode on one thread does not leave the other idle (GP's children range from one tick to
/// the tick limit); which thread ran a job never changes its result. What
/// [`Simulator::run_batch`] runs on, for simulators that batch other jobs than one episode
/// per tree (e.g. [`crate::scenes::MultiSceneSimulator`]: one per tree and scene).
pub fn run_parallel<R: Send>(
    jobs: usize,
    threads: usize,
    run: impl Fn(usize) -> R + Sync,
) -> Vec<Option<R>> {
    let guarded = |j: usize| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(j))).ok();
    // One pool per thread count asked for, whatever the batch's size: a batch smaller than
    // the pool leaves threads idle, not more pools made.
    if threads.min(jobs) <= 1 {
        return (0..jobs).map(guarded).collect();
    }
    use rayon::prelude::*;
    match pool(threads) {
        Some(pool) => pool.install(|| {
            (0..jobs)
                .into_par_iter()
                .with_max_len(1)
                .map(guarded)
                .collect()
        }),
        None => (0..jobs).map(guarded).collect(),
    }
}

/// Jobs run while they are still being made: `make` hands each job to the sink it is
/// given, on the calling thread, while `threads` threads (at least 1) take them in the order
/// given; results come back in that order, `None` where a job panicked. With one thread
/// each job runs as soon as it is handed over. GP breeds its children so while the ones
/// bred before them are simulated, instead of leaving a core idle while it breeds; which
/// thread ran a job never changes its result. A panic in `make` reaches the caller once the
/// jobs handed over have ended.
pub fn run_pipelined<J: Send, R: Send>(
    threads: usize,
    make: impl FnOnce(&mut dyn FnMut(J)),
    run: impl Fn(J) -> R + Sync,
) -> Vec<Option<R>> {
    let guarded = |j: J| std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| run(j))).ok();
    let Some(pool) = (threads > 1).then(|| pool(threads)).flatten() else {
        let mut results = Vec::new();
        make(&mut |j| results.push(guarded(j)));
        return results;
    };
    let (sender, received) = std::sync::mpsc::channel();
    let mut made = 0;
    let guarded = &guarded;
    pool.in_place_scope(|scope| {
        make(&mut |job| {
            let (i, sender) = (made, sender.clone());
            made += 1;
            scope.spawn(move |_| {
                // The receiver outlives the scope: a send cannot fail.
                let _ = sender.send((i, guarded(job)));
            });
        });
    });
    drop(sender);
    let mut results: Vec<Option<R>> = (0..made).map(|_| None).collect();
    for (i, r) in received {
        results[i] = r;
    }
    results
}

/// A pool of `threads` threads kept for the process's life, one per thread count asked
/// for: threads spawned per batch left their allocator's pages to be reclaimed by others.
fn pool(threads: usize) -> Option<std::sync::Arc<rayon::ThreadPool>> {
    use std::sync::{Arc, Mutex, PoisonError};
    static POOLS: Mutex<Vec<(usize, Arc<rayon::ThreadPool>)>> = Mutex::new(Vec::new());
    let mut pools = POOLS.lock().unwrap_or_else(PoisonError::into_inner);
    if let Some((_, p)) = pools.iter().find(|(n, _)| *n == threads) {
        return Some(Arc::clone(p));
    }
    let p = Arc::new(
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .thread_name(|i| format!("betr-batch-{i}"))
            .build()
            .ok()?,
    );
    pools.push((threads, Arc::clone(&p)));
    Some(p)
}

/// The run of tree `i` of a batch whose episode panicked.
fn panicked_run(i: usize) -> TracedRun {
    TracedRun::failed(panicked(format!("tree {i} of the batch")))
}

/// The error of a batch job that panicked (an empty slot of [`run_parallel`]); `job` names
/// it, e.g. "tree 3 of the batch".
pub(crate) fn panicked(job: String) -> CoreError {
    CoreError::Leaf {
        node: job,
        behavior: String::new(),
        message: "the episode panicked".into(),
    }
}

/// An episode's score and, when it was asked for and the simulator keeps them, its trace.
#[derive(Debug)]
pub struct TracedRun {
    /// The score, or why the episode could not run.
    pub score: Result<Score, CoreError>,
    /// What trees bred from this one may resume from.
    pub trace: Option<Trace>,
}

impl TracedRun {
    /// A run that could not be had: `error`, no trace.
    pub fn failed(error: CoreError) -> Self {
        TracedRun {
            score: Err(error),
            trace: None,
        }
    }
}

/// A step-by-step run of one tree, for editors that show a running tree.
pub trait Episode {
    /// Back to the start of the episode.
    fn reset(&mut self);
    /// Runs one tick (a no-op once the episode has ended).
    fn tick(&mut self) -> Result<(), CoreError>;
    /// What the last tick did to the world, for the scorer.
    fn observation(&self) -> Observation<'_>;
    /// Every node's status in the last tick.
    fn report(&self) -> &TickReport;
    /// How the episode ended, once it has.
    fn end(&self) -> Option<EpisodeEnd>;
    /// The executor that ticks the tree, where the episode has one, for loggers and
    /// monitors to attach to (`Executor::record_transitions`, `Executor::observe`).
    /// Default: none.
    fn executor(&mut self) -> Option<&mut crate::tick::Executor> {
        None
    }
}

/// Runs trees in a world and reports what happened.
///
/// Implementors provide [`Simulator::start`]; episodes and parallel batches come with it.
/// A batch gives the same results, in the same order, for any number of threads.
pub trait Simulator: Sync {
    /// The step-by-step episode type.
    type Episode: Episode;

    /// Starts an episode of `tree`.
    fn start(&self, tree: &BehaviorTree) -> Result<Self::Episode, CoreError>;

    /// Whether the world can run `leaf` at all, checked without an episode: e.g. each object
    /// parameter names an object of its domain (no `grasp "bowl"!`). Optimisers leave out
    /// trees with a leaf it refuses rather than simulate them. Default: every leaf.
    fn check_leaf(&self, leaf: &Leaf) -> Result<(), CoreError> {
        let _ = leaf;
        Ok(())
    }

    /// Runs one whole episode, streaming every tick's observation into `scorer`.
    fn episode(&self, tree: &BehaviorTree, scorer: &mut dyn Scorer) -> Result<Score, CoreError> {
        run_episode(self, tree, scorer)
    }

    /// One whole episode like [`Simulator::episode`] that may start where the episode of
    /// the tree it was bred from (`parent`, that episode's [`Trace`]) diverged from this
    /// one, and, when `record`, returns this episode's trace for the trees bred from it.
    /// The score is [`Simulator::episode`]'s, bit for bit (`docs/resume.md`). Default: a
    /// whole episode and no trace.
    fn traced_episode(
        &self,
        tree: &BehaviorTree,
        parent: Option<&Trace>,
        record: bool,
        scorer: &mut dyn Scorer,
    ) -> TracedRun {
        let _ = (parent, record);
        TracedRun {
            score: self.episode(tree, scorer),
            trace: None,
        }
    }

    /// [`Simulator::run_batch`] with traces: tree `i` may resume from `parents[i]` (`None`
    /// or missing: from the start), each run returns its trace when `record`.
    fn run_traced_batch<S, F>(
        &self,
        trees: &[BehaviorTree],
        parents: &[Option<Trace>],
        record: bool,
        make_scorer: F,
        threads: usize,
    ) -> Vec<TracedRun>
    where
        S: Scorer,
        F: Fn() -> S + Sync,
    {
        run_parallel(trees.len(), threads, |i| {
            let parent = parents.get(i).and_then(Option::as_ref);
            self.traced_episode(&trees[i], parent, record, &mut make_scorer())
        })
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.unwrap_or_else(|| panicked_run(i)))
        .collect()
    }

    /// Runs the trees `make` hands over, each with the trace of the tree it was bred from
    /// (as in [`Simulator::run_traced_batch`]), while `make` is still making them: GP hands
    /// each child over as soon as it is bred. Results in hand-over order, the same on any
    /// thread count. Default: each tree's [`Simulator::traced_episode`] on
    /// [`run_pipelined`]'s threads. A simulator that batches in its own way (a remote pool,
    /// a GPU) overrides it, e.g. by collecting what `make` hands over and running its
    /// [`Simulator::run_traced_batch`] on all of it.
    fn run_traced_pipelined<M, S, F>(
        &self,
        make: M,
        record: bool,
        make_scorer: F,
        threads: usize,
    ) -> Vec<TracedRun>
    where
        M: FnOnce(&mut dyn FnMut(BehaviorTree, Option<Trace>)),
        S: Scorer,
        F: Fn() -> S + Sync,
    {
        run_pipelined(
            threads,
            |hand_over| make(&mut |tree, parent| hand_over((tree, parent))),
            |(tree, parent): (BehaviorTree, Option<Trace>)| {
                self.traced_episode(&tree, parent.as_ref(), record, &mut make_scorer())
            },
        )
        .into_iter()
        .enumerate()
        .map(|(i, r)| r.unwrap_or_else(|| panicked_run(i)))
        .collect()
    }

    /// Runs one episode per tree on `threads` threads (at least 1), each with a fresh scorer.
    fn run_batch<S, F>(
        &self,
        trees: &[BehaviorTree],
        make_scorer: F,
        threads: usize,
    ) -> Vec<Result<Score, CoreError>>
    where
        S: Scorer,
        F: Fn() -> S + Sync,
    {
        self.run_traced_batch(trees, &[], false, make_scorer, threads)
            .into_iter()
            .map(|r| r.score)
            .collect()
    }
}

/// The study's end rules: the root fails once, succeeds on two ticks in a row, or the tick
/// limit is reached.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct EndRule {
    limit: u64,
    successes: u32,
}

impl EndRule {
    /// Rules for a task with `limit` ticks.
    pub fn new(limit: u64) -> Self {
        EndRule {
            limit,
            successes: 0,
        }
    }

    /// Feeds the root status of tick `tick` (from 1); returns the end if this tick ends it.
    /// A skipped root (its pre-conditions or all its children skipped) ends nothing.
    pub fn update(&mut self, tick: u64, root: Status) -> Option<EpisodeEnd> {
        self.successes = if root == Status::Success {
            self.successes + 1
        } else {
            0
        };
        if root == Status::Failure {
            Some(EpisodeEnd::Failure)
        } else if self.successes >= 2 {
            Some(EpisodeEnd::Success)
        } else if tick >= self.limit {
            Some(EpisodeEnd::Timeout)
        } else {
            None
        }
    }
}

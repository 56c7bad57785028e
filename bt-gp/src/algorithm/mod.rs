//! The GP run: population, rank selection, elites, insert-crossover, chained mutations, a
//! bounded fitness cache keyed by a hash of the canonical string form, children simulated
//! while the rest of their generation is bred.

use crate::cache::{self, FitnessCache};
use crate::operators;
use crate::params::GpValidParams;
use bt_core::grammar::Grammar;
use bt_core::prelude::*;
use rand::{Rng, RngExt, SeedableRng};
use rand_xoshiro::Xoshiro256PlusPlus;
use std::collections::{BTreeMap, BTreeSet};

mod evaluate;
mod select;
mod snapshot;

/// One member of the population.
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// The tree.
    pub tree: BehaviorTree,
    /// Its canonical string form (the cache key).
    pub key: String,
    /// Its score.
    pub score: Score,
}

/// The member of the highest score (with `goals_first` the first member is the one reaching
/// the most goals, which need not score highest); ties go to the smaller key, as in sorting.
fn highest(members: &[Member]) -> Option<&Member> {
    members.iter().max_by(|a, b| {
        a.score
            .value
            .total_cmp(&b.score.value)
            .then(b.key.cmp(&a.key))
    })
}

/// Planned subtrees for added leaves: a condition with the action achieving it, an action
/// with its preconditions (the assistant passes the planner's expansion).
pub type PlannedSubtree = Box<dyn Fn(&Leaf) -> Option<Node> + Send + Sync>;

/// Genetic programming over behaviour trees, evaluated through any [`Simulator`] and
/// [`Scorer`]. One [`Suggester::step`] is one generation (the first evaluates the seed
/// population).
pub struct Gp<'s, S: Simulator, F> {
    params: GpValidParams,
    library: NodeLibrary,
    grammar: Grammar,
    sim: &'s S,
    /// Shared so that the batch threads hold it while breeding changes the rest.
    make_scorer: std::sync::Arc<F>,
    leaves: Vec<Leaf>,
    planned: Option<PlannedSubtree>,
    rng: Xoshiro256PlusPlus,
    seed: Option<BehaviorTree>,
    seed_key: String,
    population: Vec<Member>,
    cache: FitnessCache,
    generation: u64,
    best: Option<Candidate>,
    /// Evaluations the budget has left ([`Suggester::limit_evaluations`]).
    remaining: Option<u64>,
    /// Trees from outside ([`Suggester::inject`]) for the next generation.
    injected: Vec<BehaviorTree>,
    /// Injected trees taken into a generation (and so evaluated), since `init`.
    injected_taken: u64,
    /// Trees of a restored checkpoint, scored again by the next step before it breeds.
    restored: Vec<BehaviorTree>,
    /// The episode traces of the population and of this generation's children, by cache
    /// key: what children resume from (`docs/resume.md`); pruned to the population.
    traces: std::collections::HashMap<cache::Key, Trace>,
    /// Frees what left the population on another thread (`crate::dropper`).
    dropper: crate::dropper::Dropper,
}

impl<S: Simulator, F> std::fmt::Debug for Gp<'_, S, F> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Gp")
            .field("generation", &self.generation)
            .field("population", &self.population.len())
            .finish()
    }
}

impl<'s, S, F, Sc> Gp<'s, S, F>
where
    S: Simulator,
    F: Fn() -> Sc + Sync,
    Sc: Scorer,
{
    /// A run with `params`, trees of `library`, evaluated by `sim` with scorers from
    /// `make_scorer`. `leaves` are the leaves "add a node" may add (e.g. every behaviour over
    /// the seed's objects).
    pub fn new(
        params: GpValidParams,
        library: NodeLibrary,
        sim: &'s S,
        make_scorer: F,
        leaves: Vec<Leaf>,
    ) -> Self {
        let rng = Xoshiro256PlusPlus::seed_from_u64(params.seed);
        let cache = FitnessCache::new(params.cache_size);
        let threaded = params.threads > 1;
        let mut grammar = Grammar::default();
        if params.strict_neighbours {
            grammar
                .rules
                .push(bt_core::grammar::Rule::NoSameBehaviourNeighbours);
        }
        // Leaves the world refuses (`grasp "bowl"!`) are never added.
        let mut leaves = leaves;
        leaves.retain(|l| sim.check_leaf(l).is_ok());
        Gp {
            params,
            library,
            grammar,
            sim,
            make_scorer: std::sync::Arc::new(make_scorer),
            leaves,
            planned: None,
            rng,
            seed: None,
            seed_key: String::new(),
            population: Vec::new(),
            cache,
            generation: 0,
            best: None,
            remaining: None,
            injected: Vec::new(),
            injected_taken: 0,
            restored: Vec::new(),
            traces: Default::default(),
            dropper: crate::dropper::Dropper::new(threaded),
        }
    }

    /// Lets added leaves bring their planned subtree.
    pub fn with_planned_subtrees(mut self, planned: PlannedSubtree) -> Self {
        self.planned = Some(planned);
        self
    }

    /// The population, best first.
    pub fn population(&self) -> &[Member] {
        &self.population
    }

    fn key(&self, t: &BehaviorTree) -> String {
        export(t, &self.library, Format::StringForm)
    }

    fn valid(&self, t: &BehaviorTree, seed: &BehaviorTree) -> bool {
        t.size() >= self.params.min_size
            && self.grammar.is_valid(t, seed)
            && bt_core::validate::validate(t, &self.library).is_ok()
            && t.foreign_nodes(&self.library) == seed.foreign_nodes(&self.library)
            && t.root()
                .preorder()
                .iter()
                .filter_map(|n| n.as_leaf())
                .all(|l| self.sim.check_leaf(l).is_ok())
    }

    /// One mutated child: 1 to `max_chain` chained mutations.
    fn mutant(&mut self, parent: &BehaviorTree) -> Option<BehaviorTree> {
        let p = &self.params;
        let chain = self.rng.random_range(1..=p.max_chain);
        let weights = if p.fixed_structure {
            [0.0, 0.0, 1.0, 0.0, 0.0]
        } else {
            [p.p_delete, p.p_add, p.p_param, p.p_swap, p.p_kind]
        };
        let total: f64 = weights.iter().sum();
        // The first mutation reads the parent itself: each operator returns a new tree.
        let mut mutated: Option<BehaviorTree> = None;
        for _ in 0..chain {
            let t = mutated.as_ref().unwrap_or(parent);
            let mut r = self.rng.random::<f64>() * total;
            let op = weights.iter().position(|w| {
                r -= w;
                r < 0.0
            });
            let rng = &mut self.rng;
            let next = match op.unwrap_or(2) {
                0 => operators::delete(t, rng),
                1 => operators::add(
                    t,
                    rng,
                    self.params.p_add_leaf,
                    &self.leaves,
                    self.planned
                        .as_deref()
                        .map(|f| f as &dyn Fn(&Leaf) -> Option<Node>),
                ),
                2 => operators::mutate_param(t, rng, &self.library),
                3 => operators::swap(t, rng),
                _ => operators::change_node(
                    t,
                    rng,
                    if self.params.change_leaves {
                        &self.leaves
                    } else {
                        &[]
                    },
                ),
            };
            mutated = Some(next?);
        }
        mutated.or_else(|| Some(parent.clone()))
    }

    /// Draws until a child is valid and new (at most `max_tries` times); returns it with
    /// its key, which is computed once per tree (the string form was 5 % of `solve`).
    fn child(
        &mut self,
        make: &mut dyn FnMut(&mut Self) -> Option<BehaviorTree>,
        taken: &BTreeSet<String>,
    ) -> Option<(BehaviorTree, String)> {
        // Taken out for the draws instead of cloned per child; no operator reads it.
        let seed = self.seed.take()?;
        let mut found = None;
        for _ in 0..self.params.max_tries {
            if let Some(t) = make(self) {
                let t = if self.params.trim { t.trimmed() } else { t };
                let key = self.key(&t);
                if !taken.contains(&key) && self.valid(&t, &seed) {
                    found = Some((t, key));
                    break;
                }
            }
        }
        self.seed = Some(seed);
        found
    }

    /// The trees injected since the last generation that are not `taken` yet, with their
    /// keys (now taken too).
    fn take_injected(&mut self, taken: &mut BTreeSet<String>) -> Vec<(BehaviorTree, String)> {
        let injected = std::mem::take(&mut self.injected);
        let fresh: Vec<_> = self
            .keyed(injected)
            .into_iter()
            .filter(|(_, key)| taken.insert(key.clone()))
            .collect();
        self.injected_taken += fresh.len() as u64;
        fresh
    }

    /// Rank selection: index `i` of a best-first list of `n` is drawn with weight `n - i`.
    fn rank_pick(rng: &mut impl Rng, n: usize) -> usize {
        let total = n * (n + 1) / 2;
        let mut r = rng.random_range(0..total.max(1));
        for i in 0..n {
            let w = n - i;
            if r < w {
                return i;
            }
            r -= w;
        }
        0
    }

    /// Best first: by score, or by goals reached and then score with `goals_first`; ties
    /// by key, so no two members compare equal.
    fn order(&self, a: &Member, b: &Member) -> std::cmp::Ordering {
        let goals = |m: &Member| match self.params.goals_first {
            true => m.score.goals.iter().filter(|g| g.holds).count(),
            false => 0,
        };
        goals(b)
            .cmp(&goals(a))
            .then_with(|| b.score.value.total_cmp(&a.score.value))
            .then_with(|| a.key.cmp(&b.key))
    }

    /// Sorts best first ([`Self::order`]).
    fn sort(&self, members: &mut [Member]) {
        members.sort_by(|a, b| self.order(a, b));
    }

    /// The population and best of a restored checkpoint, simulated again.
    fn rescore(&mut self) -> Result<(u64, u64), CoreError> {
        let trees = std::mem::take(&mut self.restored);
        let (mut members, evals, hits) = self.evaluate(self.keyed(trees), Vec::new())?;
        self.sort(&mut members);
        members.dedup_by(|a, b| a.key == b.key);
        if let Some(top) = highest(&members) {
            self.best = Some(Candidate {
                tree: top.tree.clone(),
                score: top.score.clone(),
            });
        }
        members.truncate(self.params.population);
        self.population = members;
        self.keep_traces();
        Ok((evals, hits))
    }

    fn first_generation(&mut self) -> Result<(u64, u64), CoreError> {
        let seed = self
            .seed
            .clone()
            .ok_or(CoreError::NotInitialised { method: "GP" })?;
        let mut trees = vec![(seed.clone(), self.seed_key.clone())];
        let mut taken: BTreeSet<String> = [self.seed_key.clone()].into();
        trees.extend(self.take_injected(&mut taken));
        let mut parents = vec![None; trees.len()];
        let seed_hash = cache::key_of(&self.seed_key);
        while trees.len() < self.params.population {
            match self.child(&mut |gp| gp.mutant(&seed), &taken) {
                Some((t, key)) => {
                    taken.insert(key.clone());
                    trees.push((t, key));
                    parents.push(Some(seed_hash));
                }
                None => break,
            }
        }
        let (mut members, evals, hits) = self.evaluate(trees, parents)?;
        self.sort(&mut members);
        self.population = members;
        self.keep_traces();
        Ok((evals, hits))
    }

    fn next_generation(&mut self) -> Result<(u64, u64), CoreError> {
        // Parents: rank selection over the population, the planned seed counted as best.
        // The population is taken out while breeding reads it (no operator looks at it).
        let population = std::mem::take(&mut self.population);
        let mut ranked: Vec<&Member> = population.iter().collect();
        if let Some(pos) = ranked.iter().position(|m| m.key == self.seed_key) {
            let seed = ranked.remove(pos);
            ranked.insert(0, seed);
        }
        let n = ranked.len();
        let mut taken: BTreeSet<String> = population.iter().map(|m| m.key.clone()).collect();
        // Each child's parent is the tree whose root it keeps: its episode resumes there.
        let (children, evals, hits) = self.evaluate_bred(|gp, emit| {
            for (t, key) in gp.take_injected(&mut taken) {
                emit(gp, t, key, None);
            }
            for _ in 0..gp.params.crossover_children / 2 {
                let a = &ranked[Self::rank_pick(&mut gp.rng, n)];
                let b = &ranked[Self::rank_pick(&mut gp.rng, n)];
                if gp.params.fixed_structure {
                    break;
                }
                for (x, y) in [(a, b), (b, a)] {
                    if let Some((t, key)) = gp.child(
                        &mut |g| operators::insert_crossover(&x.tree, &y.tree, &mut g.rng),
                        &taken,
                    ) {
                        taken.insert(key.clone());
                        emit(gp, t, key, Some(cache::key_of(&x.key)));
                    }
                }
            }
            for _ in 0..gp.params.mutation_parents {
                let parent = &ranked[Self::rank_pick(&mut gp.rng, n)];
                let parent_hash = cache::key_of(&parent.key);
                for _ in 0..gp.params.children_per_parent {
                    if let Some((t, key)) = gp.child(&mut |g| g.mutant(&parent.tree), &taken) {
                        taken.insert(key.clone());
                        emit(gp, t, key, Some(parent_hash));
                    }
                }
            }
        });
        drop(ranked);
        self.population = population;
        self.select_survivors(children);
        self.keep_traces();
        Ok((evals, hits))
    }
}

impl<S, F, Sc> Suggester for Gp<'_, S, F>
where
    S: Simulator,
    F: Fn() -> Sc + Sync,
    Sc: Scorer,
{
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        // The seed itself need not follow the grammar (a bare goal Sequence has no action,
        // NO_PLANNER starts there); every child must.
        bt_core::validate::validate(seed, &self.library)?;
        self.rng = Xoshiro256PlusPlus::seed_from_u64(self.params.seed);
        self.seed_key = self.key(seed);
        self.seed = Some(seed.clone());
        self.population.clear();
        self.generation = 0;
        self.best = None;
        self.injected.clear();
        self.injected_taken = 0;
        self.restored.clear();
        self.traces.clear();
        Ok(())
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let (evaluations, hits) = if self.generation == 0 {
            self.first_generation()?
        } else if !self.restored.is_empty() {
            let (e1, h1) = self.rescore()?;
            let (e2, h2) = self.next_generation()?;
            (e1 + e2, h1 + h2)
        } else {
            self.next_generation()?
        };
        self.generation += 1;
        let values: Vec<f64> = self
            .population
            .iter()
            .map(|m| m.score.value)
            .filter(|v| v.is_finite())
            .collect();
        let mean = if values.is_empty() {
            f64::NAN
        } else {
            values.iter().sum::<f64>() / values.len() as f64
        };
        let unique: BTreeSet<&str> = self.population.iter().map(|m| m.key.as_str()).collect();
        if let Some(top) = highest(&self.population)
            && self
                .best
                .as_ref()
                .is_none_or(|b| top.score.value > b.score.value)
        {
            self.best = Some(Candidate {
                tree: top.tree.clone(),
                score: top.score.clone(),
            });
        }
        let mut report = StepReport {
            evaluations,
            ..StepReport::default()
        };
        let m = &mut report.metrics;
        m.insert("generation".into(), self.generation as f64);
        m.insert(
            "best".into(),
            self.best.as_ref().map_or(f64::NAN, |b| b.score.value),
        );
        m.insert("mean".into(), mean);
        m.insert(
            "diversity".into(),
            unique.len() as f64 / self.population.len().max(1) as f64,
        );
        m.insert("cache_hits".into(), hits as f64);
        m.insert("cache_size".into(), self.cache.len() as f64);
        m.insert("cache_hit_rate".into(), self.cache.hit_rate());
        // This generation's episodes; `finished.evaluations` is the whole run's.
        m.insert("generation_evaluations".into(), evaluations as f64);
        m.insert("population".into(), self.population.len() as f64);
        m.insert("injected".into(), self.injected_taken as f64);
        // The episode traces children resume from, and their size (`docs/resume.md`).
        m.insert("traces".into(), self.traces.len() as f64);
        m.insert(
            "trace_bytes".into(),
            self.traces.values().map(Trace::bytes).sum::<usize>() as f64,
        );
        Ok(report)
    }

    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }

    /// Takes a tree that is valid in the library and keeps the seed's locks; it joins the
    /// next generation (evaluated and counted like a child; the grammar's other rules are
    /// not asked of it, as they are not of the seed).
    fn inject(&mut self, tree: &BehaviorTree) -> Result<bool, CoreError> {
        let Some(seed) = &self.seed else {
            return Err(CoreError::NotInitialised { method: "GP" });
        };
        bt_core::validate::validate(tree, &self.library)?;
        if !bt_core::grammar::locks_kept(tree, seed) {
            return Ok(false);
        }
        self.injected.push(tree.clone());
        Ok(true)
    }

    fn limit_evaluations(&mut self, remaining: Option<u64>) {
        self.remaining = remaining;
    }

    fn snapshot(&self) -> Option<serde_json::Value> {
        self.save()
    }

    fn restore(&mut self, snapshot: &serde_json::Value) -> Result<(), CoreError> {
        self.load(snapshot)
    }
}

/// Every behaviour of `library` over the objects of `seed`, with default numbers: the
/// leaves "add a node" draws from.
pub fn leaves_for(library: &NodeLibrary, seed: &BehaviorTree) -> Vec<Leaf> {
    let mut objects: Vec<String> = Vec::new();
    for n in seed.root().preorder() {
        if let Some(l) = n.as_leaf() {
            for v in l.params.values() {
                if let Some(o) = v.as_object()
                    && !objects.iter().any(|x| x == o)
                {
                    objects.push(o.to_string());
                }
            }
        }
    }
    let mut out = Vec::new();
    // A foreign node runs only on the robot that has it: GP never adds one.
    for b in library.behaviors().iter().filter(|b| !b.foreign) {
        let object_params: Vec<&str> = b
            .params
            .iter()
            .filter(|p| matches!(p.ty, bt_core::library::ParamType::Object { .. }))
            .map(|p| p.name.as_str())
            .collect();
        let combos: Vec<Vec<&String>> = match object_params.len() {
            0 => vec![vec![]],
            1 => objects.iter().map(|o| vec![o]).collect(),
            _ => objects
                .iter()
                .flat_map(|a| {
                    objects
                        .iter()
                        .filter(move |b| *b != a)
                        .map(move |b| vec![a, b])
                })
                .collect(),
        };
        for combo in combos {
            let mut params = BTreeMap::new();
            let mut k = 0;
            for p in &b.params {
                let v = match &p.ty {
                    bt_core::library::ParamType::Object { .. } => {
                        k += 1;
                        ParamValue::Object(combo[k - 1].clone())
                    }
                    ty => match ty.default_value() {
                        Some(v) => v,
                        None => continue,
                    },
                };
                params.insert(p.name.clone(), v);
            }
            out.push(Leaf {
                behavior: b.name.clone(),
                kind: b.kind,
                params,
                bindings: Default::default(),
            });
        }
    }
    out
}

//! GP parameters in bt-core's one pattern: [`GpParams`] (from [`GpParams::study`]) checked
//! once into [`GpValidParams`], the only kind [`crate::Gp`] accepts.

use bt_core::params::ParamError;

bt_core::algorithm_params! {
    /// Checked GP settings, the only kind [`crate::Gp`] accepts; one getter per setting.
    valid GpValidParams;
    /// Unchecked GP settings: a consuming builder starting from the study's values
    /// ([`GpParams::study`]), checked with [`bt_core::params::ParamGuard::check`].
    params GpParams;
    rules rules;
    fields {
        /// Population size (32; 1 to 10000).
        population: usize = 32,
        /// Best members that always survive (6; at most the population).
        elites: usize = 6,
        /// Crossover children per generation (4; even).
        crossover_children: usize = 4,
        /// Parents of mutation children per generation (14).
        mutation_parents: usize = 14,
        /// Mutation children per parent (2).
        children_per_parent: usize = 2,
        /// Most mutations chained into one child (3; at least 1).
        max_chain: usize = 3,
        /// Probability of deleting a node or subtree (0.2; 0 to 1).
        p_delete: f64 = 0.2,
        /// Probability of adding a node (0.2; 0 to 1).
        p_add: f64 = 0.2,
        /// Probability of mutating a parameter (0.2; 0 to 1).
        p_param: f64 = 0.2,
        /// Probability of swapping siblings (0.35; 0 to 1).
        p_swap: f64 = 0.35,
        /// Probability of changing a node (0.05; 0 to 1): see `change_leaves`.
        p_kind: f64 = 0.05,
        /// Probability that an added node is a leaf rather than a control node (0.5; 0 to 1).
        p_add_leaf: f64 = 0.5,
        /// Smallest tree a child may be (5 nodes).
        min_size: usize = 5,
        /// Redraws of an invalid or duplicate child before giving up (100).
        max_tries: usize = 100,
        /// Seed of the run's generator (0).
        seed: u64 = 0,
        /// Threads evaluating a generation (2; at least 1; results do not depend on it).
        threads: usize = 2,
        /// Scores the fitness cache keeps, least recently used evicted first (20000; 0 = no
        /// cache). About 2 KB each; a hit costs no episode. Not in the study, which does
        /// not bound it.
        cache_size: usize = 20_000,
        /// Resume each child's episode from its parent's recording while their action calls
        /// match (true; [`bt_core::simulator::Simulator::traced_episode`], `docs/resume.md`):
        /// the same scores with fewer physics steps, for a recording held per member and per
        /// child of the generation (a simulator without traces ignores it).
        resume: bool = true,
        /// The study's change-node mutation (true): a leaf may become another leaf of its
        /// kind, a Sequence a Fallback and back; false: control nodes only, as our GP did
        /// before it. Measured in ARCHITECTURE.md.
        change_leaves: bool = true,
        /// Trim every child before it is checked and scored (true; the study's `trim`:
        /// one-child Sequences and Fallbacks give way to their child, nested ones of one kind
        /// merge; `BehaviorTree::trimmed`), so the trees GP reports hold no `f( s( x ) )`.
        trim: bool = true,
        /// Also refuse two leaves of one behaviour side by side (false;
        /// `Rule::NoSameBehaviourNeighbours`, stricter than the study's rule, which forbids
        /// only an `at pos?` of the same object after an `at pos?`). Measured in
        /// ARCHITECTURE.md.
        strict_neighbours: bool = false,
        /// Parameter mutations only, structure fixed (false; the "allow structure changes"
        /// switch off).
        fixed_structure: bool = false,
        /// Rank trees by the goals they reach first and by score among equals (false: the
        /// study's plain score). A child that loses a goal its parent reached is then never
        /// preferred for being shorter; measured in bt-gp/README.md.
        goals_first: bool = false,
    }
}

impl GpParams {
    /// The study's settings (docs/algorithms.md), to adjust and check.
    pub fn study() -> Self {
        Self::default()
    }
}

fn rules(p: &GpValidParams) -> Result<(), ParamError> {
    let bad = |name, value: &dyn std::fmt::Display, rule: &str| {
        Err(ParamError::new("GP", name, value, rule))
    };
    for (name, x) in [
        ("p_delete", p.p_delete),
        ("p_add", p.p_add),
        ("p_param", p.p_param),
        ("p_swap", p.p_swap),
        ("p_kind", p.p_kind),
        ("p_add_leaf", p.p_add_leaf),
    ] {
        if !(0.0..=1.0).contains(&x) {
            return bad(name, &x, "must be a probability in [0, 1]");
        }
    }
    if p.p_delete + p.p_add + p.p_param + p.p_swap + p.p_kind <= 0.0 {
        return bad(
            "p_delete + p_add + p_param + p_swap + p_kind",
            &0,
            "at least one mutation must be possible",
        );
    }
    if !(1..=10_000).contains(&p.population) {
        return bad("population", &p.population, "must be 1 to 10000");
    }
    if p.elites > p.population {
        return bad("elites", &p.elites, "cannot exceed the population");
    }
    if p.crossover_children % 2 == 1 {
        return bad(
            "crossover_children",
            &p.crossover_children,
            "must be even: each crossover makes two",
        );
    }
    if p.max_chain == 0 {
        return bad("max_chain", &0, "must be at least 1");
    }
    if p.crossover_children + p.mutation_parents * p.children_per_parent == 0 {
        return bad("children", &0, "a generation must make at least one child");
    }
    if p.threads == 0 {
        return bad("threads", &0, "must be at least 1");
    }
    Ok(())
}

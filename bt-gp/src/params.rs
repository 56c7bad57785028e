//! GP parameters: a consuming builder with the study's defaults, checked once.

use crate::error::GpError;

/// Unchecked settings; `Gp::params()` starts from the study's values.
#[derive(Debug, Clone, PartialEq)]
pub struct GpParams {
    pub(crate) population: usize,
    pub(crate) elites: usize,
    pub(crate) crossover_children: usize,
    pub(crate) mutation_parents: usize,
    pub(crate) children_per_parent: usize,
    pub(crate) max_chain: usize,
    pub(crate) p_delete: f64,
    pub(crate) p_add: f64,
    pub(crate) p_param: f64,
    pub(crate) p_swap: f64,
    pub(crate) p_kind: f64,
    pub(crate) p_add_leaf: f64,
    pub(crate) min_size: usize,
    pub(crate) max_tries: usize,
    pub(crate) seed: u64,
    pub(crate) threads: usize,
    pub(crate) fixed_structure: bool,
}

impl Default for GpParams {
    fn default() -> Self {
        GpParams {
            population: 32,
            elites: 6,
            crossover_children: 4,
            mutation_parents: 14,
            children_per_parent: 2,
            max_chain: 3,
            p_delete: 0.2,
            p_add: 0.2,
            p_param: 0.2,
            p_swap: 0.35,
            p_kind: 0.05,
            p_add_leaf: 0.5,
            min_size: 5,
            max_tries: 100,
            seed: 0,
            threads: 2,
            fixed_structure: false,
        }
    }
}

macro_rules! setter {
    ($(#[$doc:meta])* $name:ident: $ty:ty) => {
        $(#[$doc])*
        pub fn $name(mut self, v: $ty) -> Self {
            self.$name = v;
            self
        }
    };
}

impl GpParams {
    setter!(/// Population size (32; 1 to 10000).
        population: usize);
    setter!(/// Best members that always survive (6; at most the population).
        elites: usize);
    setter!(/// Crossover children per generation (4; even).
        crossover_children: usize);
    setter!(/// Parents of mutation children per generation (14).
        mutation_parents: usize);
    setter!(/// Mutation children per parent (2).
        children_per_parent: usize);
    setter!(/// Most mutations chained into one child (3; at least 1).
        max_chain: usize);
    setter!(/// Probability of deleting a node or subtree (0.2).
        p_delete: f64);
    setter!(/// Probability of adding a node (0.2).
        p_add: f64);
    setter!(/// Probability of mutating a parameter (0.2).
        p_param: f64);
    setter!(/// Probability of swapping siblings (0.35).
        p_swap: f64);
    setter!(/// Probability of changing a node's kind (0.05).
        p_kind: f64);
    setter!(/// Probability that an added node is a leaf rather than a control node (0.5).
        p_add_leaf: f64);
    setter!(/// Smallest tree a child may be (5 nodes).
        min_size: usize);
    setter!(/// Redraws of an invalid or duplicate child before giving up (100).
        max_tries: usize);
    setter!(/// Seed of the run's generator (0).
        seed: u64);
    setter!(/// Threads evaluating a generation (2; results do not depend on it).
        threads: usize);
    setter!(/// Parameter mutations only, structure fixed (false; the "allow structure changes" switch off).
        fixed_structure: bool);

    /// Checks every value; the error names the parameter and its value.
    pub fn check(self) -> Result<CheckedGpParams, GpError> {
        let bad = |name: &'static str, value: String, message: &str| {
            Err(GpError::Param {
                name,
                value,
                message: message.into(),
            })
        };
        for (name, p) in [
            ("p_delete", self.p_delete),
            ("p_add", self.p_add),
            ("p_param", self.p_param),
            ("p_swap", self.p_swap),
            ("p_kind", self.p_kind),
            ("p_add_leaf", self.p_add_leaf),
        ] {
            if !(0.0..=1.0).contains(&p) {
                return bad(name, p.to_string(), "must be a probability in [0, 1]");
            }
        }
        if self.p_delete + self.p_add + self.p_param + self.p_swap + self.p_kind <= 0.0 {
            return bad(
                "p_delete + p_add + p_param + p_swap + p_kind",
                "0".into(),
                "at least one mutation must be possible",
            );
        }
        if !(1..=10_000).contains(&self.population) {
            return bad(
                "population",
                self.population.to_string(),
                "must be 1 to 10000",
            );
        }
        if self.elites > self.population {
            return bad(
                "elites",
                self.elites.to_string(),
                "cannot exceed the population",
            );
        }
        if self.crossover_children % 2 == 1 {
            return bad(
                "crossover_children",
                self.crossover_children.to_string(),
                "must be even: each crossover makes two",
            );
        }
        if self.max_chain == 0 {
            return bad("max_chain", "0".into(), "must be at least 1");
        }
        if self.crossover_children + self.mutation_parents * self.children_per_parent == 0 {
            return bad(
                "children",
                "0".into(),
                "a generation must make at least one child",
            );
        }
        if self.threads == 0 {
            return bad("threads", "0".into(), "must be at least 1");
        }
        Ok(CheckedGpParams(self))
    }
}

/// Checked settings, the only kind `Gp` accepts.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckedGpParams(pub(crate) GpParams);

impl std::ops::Deref for CheckedGpParams {
    type Target = GpParams;
    fn deref(&self) -> &GpParams {
        &self.0
    }
}

//! A Python optimiser inside a session: an object with `ask(n)` and `tell(scores)` (the
//! shape of Optuna's, SMAC3's and HEBO's ask-and-tell), run by the session's worker where
//! GP or BO would run, the GIL taken only around those calls.

use crate::task::Score;
use crate::tree::Tree;
use bt_assistant::OptimiserContext;
use bt_core::param_vector::{Decoding, Variable, decode, encode, variables};
use bt_core::prelude::*;
use pyo3::prelude::*;
use std::sync::Arc;

/// Which part of the tree an optimiser of one's own may change.
#[pyclass(module = "betr._betr", eq, eq_int, frozen, from_py_object)]
#[derive(Clone, Copy, PartialEq, Eq)]
#[allow(clippy::upper_case_acronyms, reason = "Python's enum style")]
pub enum Role {
    /// Structure and parameters (GP's place, with structure changes allowed).
    STRUCTURE,
    /// Parameters on a fixed structure (BO's place).
    PARAMETERS,
    /// Both.
    BOTH,
}

impl From<Role> for bt_assistant::Role {
    fn from(r: Role) -> Self {
        match r {
            Role::STRUCTURE => bt_assistant::Role::Structure,
            Role::PARAMETERS => bt_assistant::Role::Parameters,
            Role::BOTH => bt_assistant::Role::Both,
        }
    }
}

/// The Python object's failure as the session's error: its type and message.
fn failed(py: Python<'_>, call: &str, e: &PyErr) -> CoreError {
    let kind = e
        .get_type(py)
        .name()
        .map_or_else(|_| "Exception".to_string(), |n| n.to_string());
    CoreError::Method {
        method: "python optimiser",
        message: format!("{call}: {kind}: {}", e.value(py)),
    }
}

/// The session's side of a Python ask-and-tell optimiser (the object the `betr` package
/// wraps around the user's, which speaks in lists rather than numpy arrays).
pub(crate) struct PyOptimiser<'a> {
    object: Py<PyAny>,
    context: OptimiserContext<'a>,
    library: Arc<NodeLibrary>,
    seed: Option<BehaviorTree>,
    vars: Vec<Variable>,
    best: Option<Candidate>,
    remaining: Option<u64>,
}

impl<'a> PyOptimiser<'a> {
    pub(crate) fn new(object: Py<PyAny>, context: OptimiserContext<'a>) -> Self {
        let library = Arc::new(context.library.clone());
        PyOptimiser {
            object,
            context,
            library,
            seed: None,
            vars: Vec::new(),
            best: None,
            remaining: None,
        }
    }

    /// One asked candidate as a tree: a `Tree`, a string form, or a parameter vector of the
    /// seed (decoded as BO decodes: two decimals, coarse grids snapped).
    fn candidate(
        &self,
        item: &Bound<'_, PyAny>,
        seed: &BehaviorTree,
    ) -> Result<BehaviorTree, String> {
        if let Ok(t) = item.cast::<Tree>() {
            return Ok(t.get().tree.clone());
        }
        if let Ok(text) = item.extract::<String>() {
            return import(
                &text,
                &self.library,
                Format::StringForm,
                &Origin::Text("ask".into()),
            )
            .map(|r| r.tree)
            .map_err(|e| e.to_string());
        }
        let x: Vec<f64> = item.extract().map_err(|_| {
            "a candidate is a Tree, a string form or a parameter vector".to_string()
        })?;
        if x.len() != self.vars.len() {
            return Err(format!(
                "a vector of {} values; the seed has {} variables",
                x.len(),
                self.vars.len()
            ));
        }
        if let Some((i, v)) = x.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(format!("x[{i}] is {v}: not a number"));
        }
        let how = Decoding {
            decimals: Some(2),
            snap_coarse: true,
        };
        Ok(decode(seed, &self.vars, &x, how, &self.library))
    }
}

impl Suggester for PyOptimiser<'_> {
    fn init(&mut self, seed: &BehaviorTree) -> Result<(), CoreError> {
        self.vars = variables(seed, &self.library);
        self.seed = Some(seed.clone());
        self.best = None;
        let x0 = encode(seed, &self.vars);
        let rows = crate::task::variable_rows(&self.vars);
        let tree = Tree::new(seed.clone(), self.library.clone());
        Python::attach(|py| {
            self.object
                .call_method1(py, "start", (tree, x0, rows))
                .map(drop)
                .map_err(|e| failed(py, "start", &e))
        })
    }

    fn step(&mut self) -> Result<StepReport, CoreError> {
        let seed = self.seed.clone().ok_or(CoreError::NotInitialised {
            method: "python optimiser",
        })?;
        let mut report = StepReport::default();
        if self.best.is_none() {
            // The first step evaluates the seed as it is, so the run starts from its score.
            let score = (self.context.evaluate)(&seed)?;
            self.best = Some(Candidate { tree: seed, score });
            report.evaluations = 1;
            return Ok(report);
        }
        let n = self.remaining.map_or(u64::MAX, |r| r.max(1));
        let asked = Python::attach(|py| -> Result<Vec<BehaviorTree>, CoreError> {
            let items = self
                .object
                .call_method1(py, "ask", (n,))
                .map_err(|e| failed(py, "ask", &e))?;
            let items: Vec<Bound<'_, PyAny>> = items
                .bind(py)
                .extract()
                .map_err(|e| failed(py, "ask", &e))?;
            let mut trees = Vec::with_capacity(items.len());
            for (i, item) in items.iter().enumerate() {
                trees.push(self.candidate(item, &seed).map_err(|m| CoreError::Method {
                    method: "python optimiser",
                    message: format!("ask: candidate {i}: {m}"),
                })?);
            }
            Ok(trees)
        })?;
        if asked.is_empty() {
            report.finished = true;
            return Ok(report);
        }
        let n = usize::try_from(n).unwrap_or(usize::MAX);
        let mut scores = Vec::with_capacity(asked.len().min(n));
        for tree in asked.into_iter().take(n) {
            let score = (self.context.evaluate)(&tree)?;
            scores.push((tree, score));
        }
        report.evaluations = scores.len() as u64;
        Python::attach(|py| {
            let told: Vec<Score> = scores.iter().map(|(_, s)| Score::new(s, None)).collect();
            self.object
                .call_method1(py, "tell", (told,))
                .map(drop)
                .map_err(|e| failed(py, "tell", &e))
        })?;
        for (tree, score) in scores {
            if self
                .best
                .as_ref()
                .is_none_or(|b| score.value > b.score.value)
            {
                self.best = Some(Candidate { tree, score });
            }
        }
        if let Some(b) = &self.best {
            report.metrics.insert("best".into(), b.score.value);
        }
        Ok(report)
    }

    fn best(&self) -> Option<&Candidate> {
        self.best.as_ref()
    }

    fn limit_evaluations(&mut self, remaining: Option<u64>) {
        self.remaining = remaining;
    }
}

//! `betr.Session`: an assistant session on one of the study's tasks, driven from Python:
//! goals as text or conditions, trees sent, structure changes switched, the best tree,
//! events as JSON for the Python layer to type; optionally a Python optimiser in GP's or
//! BO's place. Every call that waits for the session's worker releases the GIL, since the
//! worker takes it to call a Python optimiser.

use crate::errors::{BetrError, tree_error};
use crate::optimiser::{PyOptimiser, Role};
use crate::task::Score;
use crate::tree::Tree;
use bt_assistant::{Config, SessionError, StudyTask};
use bt_core::prelude::*;
use pyo3::prelude::*;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

type Inner = bt_assistant::Session<StudyTask>;

/// How long one wait for an event lasts before Python's signals are looked at.
const SIGNAL_POLL: Duration = Duration::from_millis(100);

/// A session's error as a Python exception: a bad tree is a `TreeError`, the rest
/// `BetrError`, each with the session's message.
fn session_error(py: Python<'_>, e: SessionError) -> PyErr {
    match e {
        SessionError::Core(c @ (CoreError::Invalid { .. } | CoreError::Syntax { .. })) => {
            tree_error(py, &c)
        }
        other => BetrError::new_err(other.to_string()),
    }
}

/// An assistant session (the native half of `betr.Session`).
#[pyclass(module = "betr._betr", frozen)]
pub struct Session {
    inner: Mutex<Option<Inner>>,
    library: Arc<NodeLibrary>,
}

impl Session {
    /// Runs `f` on the open session with the GIL released.
    fn with<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&Inner) -> Result<T, SessionError> + Send,
    ) -> PyResult<T> {
        py.detach(|| {
            let guard = self.inner.lock().unwrap_or_else(PoisonError::into_inner);
            match guard.as_ref() {
                Some(s) => f(s).map_err(Err),
                None => Err(Ok(())),
            }
        })
        .map_err(|e| match e {
            Ok(()) => BetrError::new_err("the session is closed"),
            Err(e) => session_error(py, e),
        })
    }

    fn tree(&self, py: Python<'_>, tree: &Bound<'_, PyAny>) -> PyResult<BehaviorTree> {
        if let Ok(t) = tree.cast::<Tree>() {
            return Ok(t.get().tree.clone());
        }
        let text: String = tree.extract()?;
        Tree::read(
            py,
            &text,
            Format::StringForm,
            self.library.clone(),
            &Origin::Text("string form".into()),
        )
        .map(|t| t.tree)
    }
}

#[pymethods]
impl Session {
    /// Starts a session on `task` with a JSON config (`None`: the defaults) or a config file;
    /// with `optimiser`, that object (ask/tell, wrapped by the `betr` package) runs in
    /// `role` in place of GP or BO, its events' `method` being `name`.
    #[new]
    #[pyo3(signature = (task, config_json = None, config_path = None, optimiser = None, role = Role::BOTH, name = "python"))]
    fn new(
        py: Python<'_>,
        task: &str,
        config_json: Option<&str>,
        config_path: Option<&str>,
        optimiser: Option<Py<PyAny>>,
        role: Role,
        name: &str,
    ) -> PyResult<Session> {
        let config = match (config_json, config_path) {
            (Some(text), _) => Config::from_json(text, "config"),
            (None, Some(path)) => Config::load(std::path::Path::new(path)),
            (None, None) => Ok(Config::default()),
        }
        .map_err(|e| BetrError::new_err(e.to_string()))?;
        let domain = StudyTask::load(task)
            .map_err(|e| crate::errors::TaskError::new_err(format!("{task}: {e}")))?;
        let library = Arc::new(bt_assistant::Domain::library(&domain).clone());
        let mut builder = bt_assistant::Session::builder(domain).config(config);
        if let Some(object) = optimiser {
            builder = builder.optimiser(name, role.into(), move |context| {
                let object = Python::attach(|py| object.clone_ref(py));
                Ok(Box::new(PyOptimiser::new(object, context)))
            });
        }
        let inner = py
            .detach(|| builder.start())
            .map_err(|e| BetrError::new_err(e.to_string()))?;
        Ok(Session {
            inner: Mutex::new(Some(inner)),
            library,
        })
    }

    /// The task's node library.
    #[getter]
    fn library(&self) -> crate::tree::Library {
        crate::tree::Library {
            inner: self.library.clone(),
        }
    }

    /// Goals as text: what was understood, as JSON (`run`, `translator`, `goals`,
    /// `rejected`, `unparsed`, `ambiguous`); the run planning them starts.
    fn set_goals_text_json(&self, py: Python<'_>, text: &str) -> PyResult<String> {
        let t = self.with(py, |s| s.set_goals_text(text))?;
        serde_json::to_string(&t).map_err(|e| BetrError::new_err(e.to_string()))
    }

    /// Goals as a tree of conditions; the run's id.
    fn set_goals(&self, py: Python<'_>, goals: &Bound<'_, PyAny>) -> PyResult<u64> {
        let goals = self.tree(py, goals)?;
        self.with(py, |s| s.set_goals(&goals)).map(|r| r.0)
    }

    /// The study's Send: the user's tree, planned and optimised; the run's id.
    fn send(&self, py: Python<'_>, tree: &Bound<'_, PyAny>) -> PyResult<u64> {
        let tree = self.tree(py, tree)?;
        self.with(py, |s| s.send(&tree)).map(|r| r.0)
    }

    /// The structure switch: with it off, only parameters change; the run's id.
    fn allow_structure_changes(&self, py: Python<'_>, allow: bool) -> PyResult<u64> {
        self.with(py, |s| Ok(s.allow_structure_changes(allow)))
            .map(|r| r.0)
    }

    /// The best tree of the session so far and its score against the user's goals.
    fn best(&self, py: Python<'_>) -> PyResult<Option<(Tree, Score)>> {
        let best = self.with(py, |s| Ok(s.best()))?;
        Ok(best.map(|c| {
            (
                Tree::new(c.tree, self.library.clone()),
                Score::new(&c.score, None),
            )
        }))
    }

    /// One episode of `tree` scored against the user's goals.
    fn simulate(&self, py: Python<'_>, tree: &Bound<'_, PyAny>) -> PyResult<Score> {
        let tree = self.tree(py, tree)?;
        self.with(py, |s| s.simulate(&tree))
            .map(|s| Score::new(&s, None))
    }

    /// The next event as JSON, waiting at most `timeout` seconds (None when none came);
    /// Ctrl-C ends the wait with KeyboardInterrupt.
    fn next_event_json(&self, py: Python<'_>, timeout: f64) -> PyResult<Option<String>> {
        let deadline = Instant::now() + Duration::from_secs_f64(timeout.max(0.0));
        loop {
            py.check_signals()?;
            let left = deadline.saturating_duration_since(Instant::now());
            let slice = left.min(SIGNAL_POLL);
            if let Some(e) = self.with(py, |s| Ok(s.next_event(slice)))? {
                return serde_json::to_string(&e)
                    .map(Some)
                    .map_err(|e| BetrError::new_err(e.to_string()));
            }
            if left.is_zero() {
                return Ok(None);
            }
        }
    }

    /// Stops the running run (its `finished` says `cancelled`).
    fn cancel(&self, py: Python<'_>) -> PyResult<()> {
        self.with(py, |s| {
            s.cancel();
            Ok(())
        })
    }

    /// Ends the session: its remaining events as JSON. Closing twice does nothing.
    fn close(&self, py: Python<'_>) -> PyResult<Vec<String>> {
        let inner = self
            .inner
            .lock()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        let events = py.detach(|| inner.map(Inner::close).unwrap_or_default());
        events
            .iter()
            .map(|e| serde_json::to_string(e).map_err(|e| BetrError::new_err(e.to_string())))
            .collect()
    }
}

impl Drop for Session {
    fn drop(&mut self) {
        let inner = self
            .inner
            .get_mut()
            .unwrap_or_else(PoisonError::into_inner)
            .take();
        if let Some(s) = inner {
            // The worker may wait for the GIL this thread holds: release it while joining.
            Python::attach(|py| py.detach(move || drop(s.close())));
        }
    }
}

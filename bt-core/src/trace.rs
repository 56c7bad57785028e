//! Traces: what an episode leaves for the episodes of trees bred from its tree, so that a
//! child whose leaf calls match its parent's for the first k ticks starts from the parent's
//! world at tick k instead of tick 0 (`docs/resume.md`). A trace is opaque to everyone but
//! the simulator that made it; optimisers only keep it beside the tree and hand it back.

use std::any::Any;
use std::sync::Arc;

/// What a simulator keeps in a [`Trace`]: any data, with the heap bytes it holds so that
/// stores of traces can be measured and bounded.
pub trait TraceData: Any + Send + Sync {
    /// Heap bytes held, estimated (a buffer shared by two parts may count twice).
    fn bytes(&self) -> usize;
    /// The data as [`Any`], for the simulator that made it to read it back.
    fn as_any(&self) -> &dyn Any;
}

/// An episode's trace, cheap to clone (shared).
#[derive(Clone)]
pub struct Trace {
    data: Arc<dyn TraceData>,
    /// `data.bytes()`, taken once: the data cannot change, and GP reports its traces' bytes
    /// every generation (walking every snapshot each time was 0.5 % of `solve`, serial).
    bytes: usize,
}

impl Trace {
    /// A trace holding `data`.
    pub fn new(data: impl TraceData) -> Self {
        let bytes = data.bytes();
        Trace {
            data: Arc::new(data),
            bytes,
        }
    }

    /// The data, if it is a `T` (a trace of another simulator is not).
    pub fn get<T: TraceData>(&self) -> Option<&T> {
        self.data.as_any().downcast_ref::<T>()
    }

    /// Heap bytes held ([`TraceData::bytes`]); shared parts are counted in each trace.
    pub fn bytes(&self) -> usize {
        self.bytes
    }
}

impl std::fmt::Debug for Trace {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Trace({} bytes)", self.bytes())
    }
}

/// Traces of one tree in several scenes ([`crate::scenes::MultiSceneSimulator`]), `None`
/// where a scene's simulator made none.
pub(crate) struct SceneTraces(pub Vec<Option<Trace>>);

impl TraceData for SceneTraces {
    fn bytes(&self) -> usize {
        self.0.iter().flatten().map(Trace::bytes).sum::<usize>()
            + self.0.capacity() * std::mem::size_of::<Option<Trace>>()
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
}

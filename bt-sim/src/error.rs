//! Errors of bt-sim.

use thiserror::Error;

/// Errors of scenes and simulation.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum SimError {
    /// A scene file could not be read or parsed.
    #[error("scene {origin}: {message}")]
    Load {
        /// File or text description.
        origin: String,
        /// What is wrong.
        message: String,
    },
    /// A scene is inconsistent (names the object and the bad value).
    #[error("scene {scene}: {message}")]
    Scene {
        /// Scene name.
        scene: String,
        /// What is wrong.
        message: String,
    },
    /// No task of that name ships with bt-sim.
    #[error(
        "unknown task {:?}: the shipped tasks are {}, or a scene file",
        bt_core::text::clip(.0),
        crate::scene::task_names().join(", ")
    )]
    UnknownTask(String),
    /// A tree names an object the scene does not have, or misuses one.
    #[error("node {node} ({behavior}): {message}")]
    Leaf {
        /// The node id.
        node: String,
        /// Its behaviour.
        behavior: String,
        /// What is wrong.
        message: String,
    },
    /// An error from bt-core (tree validation, formats).
    #[error(transparent)]
    Core(#[from] bt_core::CoreError),
}

impl From<SimError> for bt_core::CoreError {
    fn from(e: SimError) -> Self {
        match e {
            SimError::Core(c) => c,
            SimError::Leaf {
                node,
                behavior,
                message,
            } => bt_core::CoreError::Leaf {
                node,
                behavior,
                message,
            },
            other => bt_core::CoreError::Parse {
                origin: bt_core::Origin::Text("scene".into()),
                message: other.to_string(),
            },
        }
    }
}

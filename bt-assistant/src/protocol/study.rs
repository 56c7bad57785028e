//! The study's tasks over the protocol, and what a client may open: a shipped task by
//! name, an inline scene object, or a scene file by name from a directory the server's
//! operator named (`serve --scenes DIR`). A client never names a path: its `task` string is
//! looked up among the names listed, so `/etc/shadow` and `../x` are unknown tasks, with
//! the same message whether or not such a file exists.

use super::dispatch::Dispatcher;
use crate::config::Config;
use crate::session::Session;
use bt_core::prelude::*;
use serde_json::Value;
use std::path::{Path, PathBuf};

/// What a study server opens and attaches, as its operator chose (nothing beyond the
/// shipped tasks and the offline methods by default).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct StudyOptions {
    /// Directories whose scene files (`NAME.json`, `NAME.toml`) `start` opens by `NAME`.
    pub scene_dirs: Vec<PathBuf>,
    /// Attach the language model the environment names (`BETR_LLM_BASE_URL`,
    /// `BETR_LLM_MODEL`; feature `http`) to every session. Off by default: a client must
    /// not spend the operator's model quota unless the operator asked for it.
    pub language_model: bool,
}

/// The scene files of `dirs` by name, in directory order then name order; a name the
/// shipped tasks or an earlier directory have is skipped. Names are `[A-Za-z0-9_-]+`.
pub fn scene_files(dirs: &[PathBuf]) -> Vec<(String, PathBuf)> {
    let shipped = bt_sim::task_names();
    let mut out: Vec<(String, PathBuf)> = Vec::new();
    for dir in dirs {
        let Ok(entries) = std::fs::read_dir(dir) else {
            continue;
        };
        let mut here: Vec<(String, PathBuf)> = entries
            .filter_map(Result::ok)
            .map(|e| e.path())
            .filter(|p| p.is_file())
            .filter_map(|p| Some((scene_name(&p)?, p)))
            .collect();
        here.sort();
        for (name, path) in here {
            if !shipped.contains(&name.as_str()) && !out.iter().any(|(n, _)| *n == name) {
                out.push((name, path));
            }
        }
    }
    out
}

/// `NAME` of `NAME.json` / `NAME.toml`, when it is a plain name.
fn scene_name(path: &Path) -> Option<String> {
    let ext = path.extension()?.to_str()?;
    if !matches!(ext, "json" | "toml") {
        return None;
    }
    let stem = path.file_stem()?.to_str()?;
    let plain = !stem.is_empty()
        && stem
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    plain.then(|| stem.to_string())
}

fn names(options: &StudyOptions) -> Vec<String> {
    let mut names: Vec<String> = bt_sim::task_names().iter().map(|s| s.to_string()).collect();
    names.extend(scene_files(&options.scene_dirs).into_iter().map(|(n, _)| n));
    names
}

/// The scene `task` names: a listed name or an inline scene object.
fn scene(task: &Value, options: &StudyOptions) -> Result<bt_sim::Scene, CoreError> {
    let name = match task {
        Value::String(name) => name,
        Value::Object(_) => {
            return bt_sim::Scene::from_json_str(&task.to_string(), "start.task")
                .map_err(CoreError::from);
        }
        other => {
            return Err(CoreError::Parse {
                origin: Origin::Text("start.task".into()),
                message: format!(
                    "{} is neither a task's name nor a scene object",
                    bt_core::text::clip(&other.to_string())
                ),
            });
        }
    };
    if bt_sim::task_names().contains(&name.as_str()) {
        return bt_sim::Scene::task(name).map_err(CoreError::from);
    }
    let files = scene_files(&options.scene_dirs);
    let Some((_, path)) = files.iter().find(|(n, _)| n == name) else {
        return Err(CoreError::Parse {
            origin: Origin::Text("start.task".into()),
            message: format!(
                "unknown task {:?}; the tasks are {} (a file is opened only by its name, from \
                 a directory the server was started with)",
                bt_core::text::clip(name),
                names(options).join(", ")
            ),
        });
    };
    // Errors name the scene by its name, not by where the server keeps it.
    let origin = format!("scene file {name}");
    let text = std::fs::read_to_string(path).map_err(|e| CoreError::Parse {
        origin: Origin::Text(origin.clone()),
        message: format!("cannot be read ({})", e.kind()),
    })?;
    let scene = if path.extension().is_some_and(|e| e == "toml") {
        bt_sim::Scene::from_toml_str(&text, &origin)
    } else {
        bt_sim::Scene::from_json_str(&text, &origin)
    };
    scene.map_err(CoreError::from)
}

impl Dispatcher<crate::StudyTask> {
    /// The study's tasks: `start` takes a shipped task's name or a scene object; no file
    /// is read and no language model attached ([`Dispatcher::study_with`] opens those).
    pub fn study() -> Self {
        Self::study_with(StudyOptions::default())
    }

    /// The study's tasks and what `options` allow: scene files by name from its
    /// directories (listed by `hello`), and the language model of the environment.
    pub fn study_with(options: StudyOptions) -> Self {
        let listed = options.clone();
        Dispatcher::listing(
            Box::new(move || names(&listed)),
            Box::new(move |task: &Value, config: Config| {
                let domain = crate::StudyTask::new(scene(task, &options)?);
                let builder = Session::builder(domain).config(config);
                #[cfg(feature = "http")]
                let builder = if options.language_model {
                    builder.language_model_from_env()
                } else {
                    builder
                };
                builder.start()
            }),
        )
    }
}

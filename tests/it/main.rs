//! betr's cross-crate tests, one binary (each crate's own tests live beside it): a module
//! per subject, so the workspace links rapier and the assistant once for all of them.
//! `cargo test -p bt-tests` runs them; `cargo test -p bt-tests -- editor::` runs one module;
//! the browser test is ignored unless asked for (`bash .ci/browser_check`).

mod assistant;
mod assistant_domains;
mod browser;
mod browser_canvas;
mod browser_log;
mod browser_session;
mod browser_store;
mod browser_trust;
mod editor;
mod editor_llm;
mod lidded_bin;
mod optimise;
mod own_robot;
mod phrasings;
mod protocol;
mod resume;
mod robust_cubes;
mod scenes;
mod session_logs;
mod together;
mod two_settings;
mod workspace;

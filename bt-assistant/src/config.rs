//! A session's settings and its methods' parameters, as serde types that load from JSON or
//! TOML (unknown fields refused by name, missing ones defaulted).

use crate::variant::Variant;
use bt_core::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Session settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Settings {
    /// Which methods may run (FULL).
    pub variant: Variant,
    /// Seed of every generator (0); it replaces the seed in the GP and BO parameters.
    pub seed: u64,
    /// Threads evaluating trees (2); it replaces GP's `threads`.
    pub threads: usize,
    /// The budget of each run (from a Send, new goals or the structure switch), counted by
    /// bt-core's driver; the evaluation of the run's seed counts as one (unlimited).
    pub budget: Budget,
    /// Allow structure changes: planner + GP; otherwise BO on the parameters (true).
    pub allow_structure: bool,
}

impl Default for Settings {
    fn default() -> Self {
        Settings {
            variant: Variant::Full,
            seed: 0,
            threads: 2,
            budget: Budget::default(),
            allow_structure: true,
        }
    }
}

impl Settings {
    /// These settings with a budget of `n` evaluations a run.
    pub fn evaluations(mut self, n: u64) -> Self {
        self.budget = self.budget.evaluations(n);
        self
    }

    /// These settings with seed `seed`.
    pub fn seed(mut self, seed: u64) -> Self {
        self.seed = seed;
        self
    }
}

/// A named BO setting: ours (trust region, a length scale per variable) or the study's
/// (uniform draws, one shared length scale). The preset sets `trust_region` and `ard`,
/// overriding those two fields of [`Config::bo`].
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize, schemars::JsonSchema,
)]
#[serde(rename_all = "snake_case")]
pub enum BoPreset {
    /// [`bt_bo::BoParams::default`]'s `trust_region` and `ard` as given in `bo`.
    #[default]
    Ours,
    /// The study's design ([`bt_bo::BoParams::study`]).
    Study,
}

/// Everything a session is configured with, as one file (`solve --config FILE`).
///
/// ```
/// use bt_assistant::{Config, Variant};
/// let c = Config::from_toml("[settings]\nvariant = \"NO_GP\"\n[bo]\nxi = 0.01\n", "demo")?;
/// assert_eq!(c.settings.variant, Variant::NoGp);
/// let bad = Config::from_toml("[gp]\npopulaton = 8\n", "demo").unwrap_err();
/// assert!(bad.to_string().contains("populaton"));
/// # Ok::<(), bt_core::CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// The session's settings.
    pub settings: Settings,
    /// The planner's parameters (feature `planner`).
    #[cfg(feature = "planner")]
    pub planner: bt_planner::PlannerParams,
    /// GP's parameters, the study's by default (feature `gp`).
    #[cfg(feature = "gp")]
    pub gp: bt_gp::GpParams,
    /// BO's parameters, ours by default (feature `bo`).
    #[cfg(feature = "bo")]
    pub bo: bt_bo::BoParams,
    /// The BO preset applied over `bo` (feature `bo`).
    #[cfg(feature = "bo")]
    pub bo_preset: BoPreset,
    /// GP and BO in one run for FULL with structure changes on (on by default;
    /// docs/together.md).
    pub together: crate::together::TogetherParams,
}

impl Config {
    /// BO's parameters with the preset applied.
    #[cfg(feature = "bo")]
    pub fn bo_params(&self) -> bt_bo::BoParams {
        match self.bo_preset {
            BoPreset::Ours => self.bo.clone(),
            BoPreset::Study => self.bo.clone().trust_region(false).ard(false),
        }
    }

    /// Reads a JSON config; errors name the field (`at gp.population: ...`).
    pub fn from_json(text: &str, origin: &str) -> Result<Self, CoreError> {
        bt_core::text::json_from_str(text, &Origin::Text(origin.into()))
    }

    /// Reads a TOML config; errors name the field and its line.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, CoreError> {
        bt_core::text::toml_from_str(text, &Origin::Text(origin.into()))
    }

    /// Reads `path`: TOML for `.toml`, JSON otherwise.
    pub fn load(path: &Path) -> Result<Self, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::Io {
            path: path.display().to_string(),
            source: e.into(),
        })?;
        let origin = path.display().to_string();
        if path
            .extension()
            .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
        {
            Self::from_toml(&text, &origin)
        } else {
            Self::from_json(&text, &origin)
        }
    }

    /// As pretty JSON (what `solve --json` echoes).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }
}

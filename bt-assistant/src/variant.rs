//! The study's variants (for the ablation study).

use serde::{Deserialize, Serialize};
use std::fmt;
use std::str::FromStr;

/// Which methods the assistant may use; as serde, the study's names (`"FULL"`, `"NO_GP"`).
#[derive(
    Debug,
    Clone,
    Copy,
    PartialEq,
    Eq,
    PartialOrd,
    Ord,
    Hash,
    Default,
    Serialize,
    Deserialize,
    schemars::JsonSchema,
)]
#[serde(rename_all = "SCREAMING_SNAKE_CASE")]
pub enum Variant {
    /// Everything: goal translation, planner, resolver, GP and BO together with structure
    /// changes on (`[together]`), BO with them off.
    #[default]
    Full,
    /// No Bayesian optimisation (GP also when structure changes are off, parameters only).
    NoBo,
    /// No GP: BO only (the planner still runs first when structure changes are allowed).
    NoGp,
    /// No goal translation and no resolver: goals must be given as conditions.
    NoLlm,
    /// No planner: GP starts from the goal conditions and adds no planned subtrees.
    NoPlanner,
    /// No assistant: trees are only simulated on demand.
    ManualOnly,
}

impl Variant {
    /// All variants, in the study's order.
    pub const ALL: [Variant; 6] = [
        Variant::Full,
        Variant::NoBo,
        Variant::NoGp,
        Variant::NoLlm,
        Variant::NoPlanner,
        Variant::ManualOnly,
    ];

    /// Whether the planner runs.
    pub fn plans(self) -> bool {
        !matches!(self, Variant::NoPlanner | Variant::ManualOnly)
    }
    /// Whether goals may be given as text and failed plans resolved.
    pub fn translates(self) -> bool {
        !matches!(self, Variant::NoLlm | Variant::ManualOnly)
    }
    /// Whether GP may run (with structure changes allowed).
    pub fn uses_gp(self) -> bool {
        !matches!(self, Variant::NoGp | Variant::ManualOnly)
    }
    /// Whether BO may run (with structure changes off).
    pub fn uses_bo(self) -> bool {
        !matches!(self, Variant::NoBo | Variant::ManualOnly)
    }
}

impl fmt::Display for Variant {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            Variant::Full => "FULL",
            Variant::NoBo => "NO_BO",
            Variant::NoGp => "NO_GP",
            Variant::NoLlm => "NO_LLM",
            Variant::NoPlanner => "NO_PLANNER",
            Variant::ManualOnly => "MANUAL_ONLY",
        })
    }
}

impl FromStr for Variant {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        Variant::ALL
            .into_iter()
            .find(|v| v.to_string().eq_ignore_ascii_case(s) || v.to_string().replace('_', "-").eq_ignore_ascii_case(s))
            .ok_or_else(|| format!("unknown variant {s:?}: use FULL, NO_BO, NO_GP, NO_LLM, NO_PLANNER or MANUAL_ONLY"))
    }
}

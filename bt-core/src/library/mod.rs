//! The node library: which behaviours exist, their parameters, string templates, pre- and
//! postconditions and costs. It is data: it loads from JSON or TOML and builds in code.

pub mod builtin;
mod custom;
mod file;
pub(crate) mod template;

pub use crate::format::xml::Inferred;
pub use custom::{CustomSpec, PortDirection};
pub use template::{Arg, ConditionTemplate};

use crate::error::{CoreError, Origin};
use crate::tree::LeafKind;
use crate::value::ParamValue;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::sync::LazyLock;

/// The format version written into and expected from library files.
pub const LIBRARY_VERSION: u32 = 1;

/// Which objects of a scene an object parameter accepts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum ObjectDomain {
    /// Any object of the scene.
    Any,
    /// Objects that can be grasped and moved.
    Movable,
    /// Objects that can contain others (bowl, bins, goal area).
    Container,
}

/// The type of a parameter, with its domain for editors, GP and BO.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(tag = "type", rename_all = "snake_case", deny_unknown_fields)]
pub enum ParamType {
    /// An object name from a domain.
    Object {
        /// The accepted objects.
        domain: ObjectDomain,
    },
    /// A 3-D offset.
    Vec3 {
        /// Per-axis lower bounds.
        lower: [f64; 3],
        /// Per-axis upper bounds.
        upper: [f64; 3],
        /// Grid the values snap to (0 = continuous).
        step: f64,
        /// Standard deviation of a mutation step.
        sigma: f64,
        /// The default value.
        default: [f64; 3],
    },
    /// A 2-D offset.
    Vec2 {
        /// Per-axis lower bounds.
        lower: [f64; 2],
        /// Per-axis upper bounds.
        upper: [f64; 2],
        /// Grid the values snap to (0 = continuous).
        step: f64,
        /// Standard deviation of a mutation step.
        sigma: f64,
        /// The default value.
        default: [f64; 2],
    },
    /// An angle in radians.
    Angle {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// Grid the values snap to (0 = continuous).
        step: f64,
        /// Standard deviation of a mutation step.
        sigma: f64,
        /// The default value.
        default: f64,
    },
    /// A plain number.
    Float {
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
        /// Grid the values snap to (0 = continuous).
        step: f64,
        /// Standard deviation of a mutation step.
        sigma: f64,
        /// The default value.
        default: f64,
    },
    /// An integer.
    Int {
        /// Lower bound.
        lower: i64,
        /// Upper bound.
        upper: i64,
        /// The default value.
        default: i64,
    },
    /// A flag.
    Bool {
        /// The default value.
        default: bool,
    },
    /// Free text.
    Text {
        /// The default value.
        default: String,
    },
}

impl ParamType {
    /// Short name used in messages and XML port types.
    pub fn name(&self) -> &'static str {
        match self {
            ParamType::Object { .. } => "object",
            ParamType::Vec3 { .. } => "vec3",
            ParamType::Vec2 { .. } => "vec2",
            ParamType::Angle { .. } => "angle",
            ParamType::Float { .. } => "float",
            ParamType::Int { .. } => "int",
            ParamType::Bool { .. } => "bool",
            ParamType::Text { .. } => "text",
        }
    }

    /// Numeric bounds per component, `None` for non-numeric types.
    pub fn bounds(&self) -> Option<(Vec<f64>, Vec<f64>)> {
        match self {
            ParamType::Vec3 { lower, upper, .. } => Some((lower.to_vec(), upper.to_vec())),
            ParamType::Vec2 { lower, upper, .. } => Some((lower.to_vec(), upper.to_vec())),
            ParamType::Angle { lower, upper, .. } | ParamType::Float { lower, upper, .. } => {
                Some((vec![*lower], vec![*upper]))
            }
            ParamType::Int { lower, upper, .. } => Some((vec![*lower as f64], vec![*upper as f64])),
            _ => None,
        }
    }

    /// The default value (`None` for objects, which have none).
    pub fn default_value(&self) -> Option<ParamValue> {
        Some(match self {
            ParamType::Object { .. } => return None,
            ParamType::Vec3 { default, .. } => ParamValue::Vec3(*default),
            ParamType::Vec2 { default, .. } => ParamValue::Vec2(*default),
            ParamType::Angle { default, .. } => ParamValue::Angle(*default),
            ParamType::Float { default, .. } => ParamValue::Float(*default),
            ParamType::Int { default, .. } => ParamValue::Int(*default),
            ParamType::Bool { default } => ParamValue::Bool(*default),
            ParamType::Text { default } => ParamValue::Text(default.clone()),
        })
    }

    /// Snaps a number to the grid `lower + k * step` (no grid when `step` is 0) and clamps it
    /// to `[lower, upper]`; the result is rounded to 9 decimals so that grid values print
    /// cleanly (0.7, not 0.7000000000000001).
    pub fn snap(x: f64, lower: f64, upper: f64, step: f64) -> f64 {
        let on_grid = if step > 0.0 {
            lower + ((x - lower) / step).round() * step
        } else {
            x
        };
        ((on_grid.clamp(lower, upper)) * 1e9).round() / 1e9
    }

    /// Whether `value` has this type (bounds are not checked here).
    pub fn accepts(&self, value: &ParamValue) -> bool {
        matches!(
            (self, value),
            (ParamType::Object { .. }, ParamValue::Object(_))
                | (ParamType::Vec3 { .. }, ParamValue::Vec3(_))
                | (ParamType::Vec2 { .. }, ParamValue::Vec2(_))
                | (ParamType::Angle { .. }, ParamValue::Angle(_))
                | (ParamType::Float { .. }, ParamValue::Float(_))
                | (ParamType::Int { .. }, ParamValue::Int(_))
                | (ParamType::Bool { .. }, ParamValue::Bool(_))
                | (ParamType::Text { .. }, ParamValue::Text(_))
        )
    }
}

/// One parameter of a behaviour.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct ParamSpec {
    /// Parameter (and XML port) name, e.g. `target_object`.
    pub name: String,
    /// What it means, with units; shown by editors and in the XML node model.
    #[serde(default)]
    pub description: String,
    /// Type and domain.
    #[serde(rename = "type")]
    pub ty: ParamType,
    /// Which way the port passes data (BT.CPP's input, output or in/out port).
    #[serde(default, skip_serializing_if = "PortDirection::is_input")]
    pub direction: PortDirection,
}

/// One behaviour of the library: a condition or an action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub struct Behavior {
    /// Name as used in the string form and in trees, e.g. `at pos`.
    pub name: String,
    /// Model ID for BehaviorTree.CPP XML, e.g. `AtPos`; when a library file leaves it out,
    /// the name in camel case (`at pos` -> `AtPos`).
    #[serde(default)]
    pub model_id: String,
    /// Condition or action.
    pub kind: LeafKind,
    /// What it does, for editors and prompts.
    #[serde(default)]
    pub description: String,
    /// Parameters, in the order the string form and XML write them.
    #[serde(default)]
    pub params: Vec<ParamSpec>,
    /// String form without the trailing `?`/`!`; `{name}` stands for a parameter value.
    pub template: String,
    /// Conditions that must hold before an action can run (for the planner).
    #[serde(default)]
    pub preconditions: Vec<ConditionTemplate>,
    /// Conditions an action makes true; an action succeeds at once when they all hold.
    #[serde(default)]
    pub postconditions: Vec<ConditionTemplate>,
    /// Planning cost; the planner picks the cheapest achieving action.
    #[serde(default = "default_cost")]
    pub cost: f64,
    /// A node of the user's robot that betr cannot run (inferred from a file): the
    /// assistant never adds it to a tree, and only the world that knows it runs it.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub foreign: bool,
}

fn default_cost() -> f64 {
    1.0
}

impl Behavior {
    /// The parameter called `name`.
    pub fn param(&self, name: &str) -> Option<&ParamSpec> {
        self.params.iter().find(|p| p.name == name)
    }
}

/// A set of behaviours, in library order (ties between equally cheap actions keep the first).
///
/// Files may also use `[[conditions]]` / `[[actions]]` sections, names left to the
/// template's words and pre-/postconditions in the string form:
///
/// ```
/// # use bt_core::prelude::*;
/// let lib = NodeLibrary::from_toml_str(r#"
/// version = 1
/// [[conditions]]
/// template = "holding {item}"
/// params = [{ name = "item", type = { type = "object", domain = "movable" } }]
/// [[actions]]
/// template = "drop {item}"
/// params = [{ name = "item", type = { type = "object", domain = "movable" } }]
/// preconditions = ["holding {item}"]
/// postconditions = ["not holding {item}"]
/// "#)?;
/// assert!(lib.get("drop").unwrap().postconditions[0].negated);
/// # Ok::<(), CoreError>(())
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(try_from = "file::LibraryFile")]
pub struct NodeLibrary {
    version: u32,
    behaviors: Vec<Behavior>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub(crate) custom: Vec<CustomSpec>,
}

/// The study's library, parsed once; a unit test fails loudly if the shipped file breaks.
static STUDY: LazyLock<Result<NodeLibrary, CoreError>> =
    LazyLock::new(|| NodeLibrary::from_json_str(STUDY_LIBRARY_JSON));

/// The study's library (docs/tasks.md), shipped as data.
pub const STUDY_LIBRARY_JSON: &str = include_str!("study.json");

impl NodeLibrary {
    /// Builds a library in code and checks it.
    pub fn new(behaviors: Vec<Behavior>) -> Result<Self, CoreError> {
        let lib = NodeLibrary {
            version: LIBRARY_VERSION,
            behaviors,
            custom: Vec::new(),
        };
        lib.check(&Origin::Code)?;
        Ok(lib)
    }

    /// The behaviours named in `names`, in library order (a robot's enabled skills, a
    /// task's own library); an unknown name is an error naming it.
    pub fn subset<S: AsRef<str>>(&self, names: &[S]) -> Result<NodeLibrary, CoreError> {
        if let Some(unknown) = names.iter().find(|n| self.get(n.as_ref()).is_none()) {
            let known: Vec<&str> = self.behaviors.iter().map(|b| b.name.as_str()).collect();
            return Err(CoreError::Invalid {
                path: "skills".into(),
                message: format!(
                    "{:?} is not a behaviour of the library ({})",
                    unknown.as_ref(),
                    known.join(", ")
                ),
            });
        }
        Ok(NodeLibrary {
            version: self.version,
            custom: self.custom.clone(),
            behaviors: self
                .behaviors
                .iter()
                .filter(|b| names.iter().any(|n| n.as_ref() == b.name))
                .cloned()
                .collect(),
        })
    }

    /// The study's node library (docs/tasks.md): five conditions and five actions.
    pub fn study() -> Self {
        match &*STUDY {
            Ok(lib) => lib.clone(),
            // Unreachable while `study_library_is_valid` passes: the file is compiled in.
            Err(_) => NodeLibrary {
                version: LIBRARY_VERSION,
                behaviors: Vec::new(),
                custom: Vec::new(),
            },
        }
    }

    /// A library that is known to be consistent (the test doubles'), unchecked.
    #[cfg(feature = "testing")]
    pub(crate) fn unchecked(behaviors: Vec<Behavior>) -> Self {
        NodeLibrary {
            version: LIBRARY_VERSION,
            behaviors,
            custom: Vec::new(),
        }
    }

    /// The file format version ([`LIBRARY_VERSION`]).
    pub fn version(&self) -> u32 {
        self.version
    }

    /// The behaviours, in library order.
    pub fn behaviors(&self) -> &[Behavior] {
        &self.behaviors
    }

    /// The custom controls and decorators, in library order.
    pub fn custom(&self) -> &[CustomSpec] {
        &self.custom
    }

    /// The custom control or decorator with model ID `model_id`.
    pub fn custom_node(&self, model_id: &str) -> Option<&CustomSpec> {
        self.custom
            .iter()
            .chain(builtin::builtin_custom())
            .find(|c| c.model_id == model_id)
    }

    /// This library with `other`'s behaviours and custom nodes after its own (one
    /// [`NodeLibrary::infer`]red from a file); a name both define is an error.
    pub fn extended(&self, other: &NodeLibrary) -> Result<NodeLibrary, CoreError> {
        let mut lib = self.clone();
        lib.behaviors.extend(other.behaviors.iter().cloned());
        lib.custom.extend(other.custom.iter().cloned());
        lib.check(&Origin::Code)?;
        Ok(lib)
    }

    /// Loads a library from JSON text.
    pub fn from_json_str(text: &str) -> Result<Self, CoreError> {
        let origin = Origin::Text("library JSON".into());
        let lib: NodeLibrary = crate::text::json_from_str(text, &origin)?;
        let lib = lib.with_model_ids();
        lib.check(&origin)?;
        Ok(lib)
    }

    /// Loads a library from TOML text.
    pub fn from_toml_str(text: &str) -> Result<Self, CoreError> {
        let origin = Origin::Text("library TOML".into());
        let lib: NodeLibrary = crate::text::toml_from_str(text, &origin)?;
        let lib = lib.with_model_ids();
        lib.check(&origin)?;
        Ok(lib)
    }

    /// Loads a library from a `.json` or `.toml` file.
    pub fn from_path(path: &std::path::Path) -> Result<Self, CoreError> {
        let text = std::fs::read_to_string(path).map_err(|e| CoreError::Io {
            path: path.display().to_string(),
            source: e.into(),
        })?;
        let res = if path.extension().is_some_and(|e| e == "toml") {
            Self::from_toml_str(&text)
        } else {
            Self::from_json_str(&text)
        };
        res.map_err(|e| e.in_file(path))
    }

    /// The library as pretty JSON (deterministic).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).unwrap_or_default()
    }

    /// The behaviour called `name` (the built-in `script` and `script condition` when the
    /// library has none of that name, [`builtin`]).
    pub fn get(&self, name: &str) -> Option<&Behavior> {
        self.behaviors
            .iter()
            .find(|b| b.name == name)
            .or_else(|| builtin::builtins().iter().find(|b| b.name == name))
    }

    /// The behaviour with XML model ID `model_id` (also the built-in `Script` and
    /// `ScriptCondition`).
    pub fn by_model_id(&self, model_id: &str) -> Option<&Behavior> {
        self.behaviors
            .iter()
            .find(|b| b.model_id == model_id)
            .or_else(|| builtin::builtins().iter().find(|b| b.model_id == model_id))
    }

    /// The actions whose postconditions include a condition of behaviour `condition`, cheapest
    /// first (stable: ties keep library order).
    pub fn achievers(&self, condition: &str) -> Vec<&Behavior> {
        let mut v: Vec<&Behavior> = self
            .behaviors
            .iter()
            .filter(|b| b.kind == LeafKind::Action)
            .filter(|b| {
                b.postconditions
                    .iter()
                    .any(|t| t.behavior == condition && !t.negated)
            })
            .collect();
        v.sort_by(|a, b| a.cost.total_cmp(&b.cost));
        v
    }

    /// Checks names, model IDs, templates and condition templates for consistency.
    pub fn check(&self, origin: &Origin) -> Result<(), CoreError> {
        let bad = |what: String| CoreError::Library {
            origin: origin.clone(),
            message: what,
        };
        if self.version != LIBRARY_VERSION {
            return Err(bad(format!(
                "version {} is not supported (expected {LIBRARY_VERSION})",
                self.version
            )));
        }
        let mut names = BTreeMap::new();
        let mut ids = BTreeMap::new();
        for b in &self.behaviors {
            if b.name.trim().is_empty() || b.name.contains(['"', '?', '!', '(', ')', '~']) {
                return Err(bad(format!(
                    "behaviour name {:?} is empty or contains one of \" ? ! ( ) ~",
                    b.name
                )));
            }
            if names.insert(b.name.as_str(), ()).is_some() {
                return Err(bad(format!("behaviour {:?} is defined twice", b.name)));
            }
            if !crate::text::is_valid_xml_name(&b.model_id) {
                return Err(bad(format!(
                    "model ID {:?} of {:?} breaks BT.CPP's name rules",
                    b.model_id, b.name
                )));
            }
            if ids.insert(b.model_id.as_str(), ()).is_some() {
                return Err(bad(format!("model ID {:?} is used twice", b.model_id)));
            }
            if !b.cost.is_finite() || b.cost < 0.0 {
                return Err(bad(format!(
                    "cost {} of {:?} is not a finite non-negative number",
                    b.cost, b.name
                )));
            }
            let mut pnames = BTreeMap::new();
            for p in &b.params {
                if !crate::text::is_valid_xml_name(&p.name)
                    || p.name.starts_with('_')
                    || p.name == "name"
                {
                    return Err(bad(format!(
                        "parameter name {:?} of {:?} is not a valid port name",
                        p.name, b.name
                    )));
                }
                if pnames.insert(p.name.as_str(), ()).is_some() {
                    return Err(bad(format!(
                        "parameter {:?} of {:?} is defined twice",
                        p.name, b.name
                    )));
                }
                check_param_type(&p.ty)
                    .map_err(|m| bad(format!("parameter {:?} of {:?}: {m}", p.name, b.name)))?;
                // A foreign node's string form lists its ports itself (docs/interop.md).
                if !b.foreign && !b.template.contains(&format!("{{{}}}", p.name)) {
                    return Err(bad(format!(
                        "template {:?} of {:?} does not mention {{{}}}",
                        b.template, b.name, p.name
                    )));
                }
            }
            template::check_template(&b.template, b).map_err(bad)?;
            for t in b.preconditions.iter().chain(&b.postconditions) {
                t.check(b, self).map_err(bad)?;
            }
        }
        custom::check_custom(&self.custom, |id| ids.contains_key(id)).map_err(bad)
    }
}

fn check_param_type(ty: &ParamType) -> Result<(), String> {
    let (lower, upper) = match ty.bounds() {
        Some(b) => b,
        None => return Ok(()),
    };
    let extra: Vec<f64> = match ty {
        ParamType::Vec3 {
            step,
            sigma,
            default,
            ..
        } => [*step, *sigma]
            .into_iter()
            .chain(default.iter().copied())
            .collect(),
        ParamType::Vec2 {
            step,
            sigma,
            default,
            ..
        } => [*step, *sigma]
            .into_iter()
            .chain(default.iter().copied())
            .collect(),
        ParamType::Angle {
            step,
            sigma,
            default,
            ..
        }
        | ParamType::Float {
            step,
            sigma,
            default,
            ..
        } => {
            vec![*step, *sigma, *default]
        }
        _ => Vec::new(),
    };
    for x in lower.iter().chain(&upper).chain(&extra) {
        if !x.is_finite() {
            return Err(format!("{x} is not a finite number"));
        }
    }
    for (l, u) in lower.iter().zip(&upper) {
        if l > u {
            return Err(format!("lower bound {l} is above upper bound {u}"));
        }
    }
    if let Some(default) = ty.default_value() {
        let nums = default.numbers();
        for ((x, l), u) in nums.iter().zip(&lower).zip(&upper) {
            if x < l || x > u {
                return Err(format!("default {x} lies outside [{l}, {u}]"));
            }
        }
    }
    Ok(())
}

//! Parameters of algorithms, one pattern for every crate (after linfa's param guard): an
//! unchecked builder whose setters state their default and range, checked once into the
//! valid type that is the only one the algorithm accepts. A refused value is a
//! [`ParamError`] naming the algorithm, the parameter and the value.

use std::fmt;
use thiserror::Error;

/// A parameter value that a `check` refused.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
#[error("{owner} parameter {name} = {value}: {rule}")]
pub struct ParamError {
    /// The algorithm whose parameters these are (`"GP"`, `"BO"`, `"planner"`, ...).
    pub owner: &'static str,
    /// The parameter, as its setter is named.
    pub name: &'static str,
    /// The refused value, as text.
    pub value: String,
    /// The rule it broke (the allowed range).
    pub rule: String,
}

impl ParamError {
    /// The error for parameter `name` of `owner` with `value`, which breaks `rule`.
    pub fn new(
        owner: &'static str,
        name: &'static str,
        value: impl fmt::Display,
        rule: impl Into<String>,
    ) -> Self {
        ParamError {
            owner,
            name,
            value: value.to_string(),
            rule: rule.into(),
        }
    }
}

/// Unchecked parameters that check into the valid kind an algorithm accepts.
///
/// ```
/// use bt_core::params::{ParamError, ParamGuard};
///
/// #[derive(Debug, Clone)]
/// struct StepsValid { steps: usize }
/// #[derive(Debug, Clone)]
/// struct Steps(StepsValid);
///
/// impl ParamGuard for Steps {
///     type Checked = StepsValid;
///     fn check_ref(&self) -> Result<&StepsValid, ParamError> {
///         if self.0.steps == 0 {
///             return Err(ParamError::new("demo", "steps", 0, "must be at least 1"));
///         }
///         Ok(&self.0)
///     }
///     fn check(self) -> Result<StepsValid, ParamError> {
///         self.check_ref()?;
///         Ok(self.0)
///     }
/// }
///
/// assert!(Steps(StepsValid { steps: 3 }).check().is_ok());
/// let refused = Steps(StepsValid { steps: 0 }).check().unwrap_err();
/// assert_eq!(refused.to_string(), "demo parameter steps = 0: must be at least 1");
/// ```
pub trait ParamGuard {
    /// The checked parameters.
    type Checked;
    /// Checks every value, keeping the unchecked parameters for further changes.
    fn check_ref(&self) -> Result<&Self::Checked, ParamError>;
    /// Checks every value and returns the valid parameters.
    fn check(self) -> Result<Self::Checked, ParamError>;
}

/// Declares an algorithm's parameters in the one pattern: the valid type with a getter per
/// field, the unchecked builder (a newtype over it) with a consuming setter per field, its
/// `Default` (the listed values) and [`ParamGuard`] through the crate's own `rules`
/// function (`fn(&Valid) -> Result<(), ParamError>`). Each field's doc is its setter's and
/// getter's doc and states the default and the range.
///
/// Both types are serde types (the calling crate depends on `serde`): a map of the fields,
/// missing ones taking their default, unknown ones refused by name. Deserialising does not
/// check; [`ParamGuard::check`] does.
///
/// ```
/// bt_core::algorithm_params! {
///     /// Checked settings of a demo search.
///     valid DemoValidParams;
///     /// Unchecked settings of a demo search.
///     params DemoParams;
///     rules demo_rules;
///     fields {
///         /// Steps to take (10; at least 1).
///         steps: usize = 10,
///         /// Step length (0.5; > 0).
///         length: f64 = 0.5,
///     }
/// }
/// fn demo_rules(p: &DemoValidParams) -> Result<(), bt_core::params::ParamError> {
///     if p.steps() == 0 {
///         return Err(bt_core::params::ParamError::new("demo", "steps", 0, "must be at least 1"));
///     }
///     Ok(())
/// }
/// use bt_core::params::ParamGuard;
/// let valid = DemoParams::default().steps(3).check().unwrap();
/// assert_eq!((valid.steps(), valid.length()), (3, 0.5));
/// assert!(DemoParams::default().steps(0).check().is_err());
/// ```
#[macro_export]
macro_rules! algorithm_params {
    (
        $(#[$valid_doc:meta])* valid $valid:ident;
        $(#[$params_doc:meta])* params $params:ident;
        rules $rules:path;
        fields { $( $(#[$doc:meta])* $name:ident : $ty:ty = $default:expr ),* $(,)? }
    ) => {
        $(#[$valid_doc])*
        #[derive(
            Debug, Clone, PartialEq, ::serde::Serialize, ::serde::Deserialize,
            ::schemars::JsonSchema,
        )]
        #[serde(deny_unknown_fields, default)]
        pub struct $valid {
            $( $(#[$doc])* pub(crate) $name: $ty, )*
        }

        impl Default for $valid {
            fn default() -> Self {
                $valid { $( $name: $default, )* }
            }
        }

        impl $valid {
            $( $(#[$doc])* pub fn $name(&self) -> $ty { self.$name } )*
        }

        $(#[$params_doc])*
        #[derive(
            Debug, Clone, PartialEq, Default, ::serde::Serialize, ::serde::Deserialize,
            ::schemars::JsonSchema,
        )]
        #[serde(transparent)]
        pub struct $params($valid);

        impl $params {
            $( $(#[$doc])* pub fn $name(mut self, value: $ty) -> Self {
                self.0.$name = value;
                self
            } )*
        }

        impl $crate::params::ParamGuard for $params {
            type Checked = $valid;
            fn check_ref(&self) -> Result<&$valid, $crate::params::ParamError> {
                $rules(&self.0)?;
                Ok(&self.0)
            }
            fn check(self) -> Result<$valid, $crate::params::ParamError> {
                $rules(&self.0)?;
                Ok(self.0)
            }
        }
    };
}

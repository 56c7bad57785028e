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

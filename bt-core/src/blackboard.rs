//! The blackboard: named, typed entries that a tree's nodes read and write (BehaviorTree.CPP's
//! `Blackboard`). Values follow BT.CPP's types as its scripts see them: integers, doubles and
//! strings; an assignment to an entry converts the value to the entry's type, as BT.CPP does
//! (docs/scripts.md).
//!
//! ```
//! use bt_core::blackboard::{Blackboard, Value};
//! let mut bb = Blackboard::new();
//! bb.set("count", Value::Int(2));
//! bb.assign("count", Value::Double(3.0))?; // integral: stays an integer
//! assert_eq!(bb.get("count"), Some(&Value::Int(3)));
//! assert!(bb.assign("count", Value::Double(3.5)).is_err());
//! assert_eq!(Value::Double(0.5).to_string(), "0.500000"); // as BT.CPP prints it
//! # Ok::<(), String>(())
//! ```

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt;

/// One value on the blackboard.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, schemars::JsonSchema)]
#[serde(rename_all = "snake_case")]
pub enum Value {
    /// A 64-bit integer (BT.CPP `int64_t`; script literals `3`, `0x1F`, `true`).
    Int(i64),
    /// A double (every arithmetic result of a script).
    Double(f64),
    /// A string (script literals `'text'` and `"text"`).
    Str(String),
}

impl Value {
    /// The value as a number, if it is one.
    pub fn number(&self) -> Option<f64> {
        match self {
            Value::Int(i) => Some(*i as f64),
            Value::Double(x) => Some(*x),
            Value::Str(_) => None,
        }
    }

    /// The type's name in messages.
    pub fn type_name(&self) -> &'static str {
        match self {
            Value::Int(_) => "integer",
            Value::Double(_) => "double",
            Value::Str(_) => "string",
        }
    }

    /// `self` converted to the type of `target`, as BT.CPP converts a value assigned to an
    /// entry that has one: integers to doubles, integral doubles to integers; a string only to
    /// a string.
    pub fn converted_like(self, target: &Value) -> Result<Value, String> {
        match (target, self) {
            (Value::Int(_), Value::Int(i)) => Ok(Value::Int(i)),
            (Value::Int(_), Value::Double(x)) => exact_int(x)
                .map(Value::Int)
                .ok_or_else(|| format!("the double {} is not an integer", Value::Double(x))),
            (Value::Double(_), v @ (Value::Int(_) | Value::Double(_))) => {
                Ok(Value::Double(v.number().unwrap_or_default()))
            }
            (Value::Str(_), Value::Str(s)) => Ok(Value::Str(s)),
            (t, v) => Err(format!(
                "the {} {v} cannot be converted to the entry's type, {}",
                v.type_name(),
                t.type_name()
            )),
        }
    }
}

/// `x` as an integer when it is one exactly (and in range).
pub(crate) fn exact_int(x: f64) -> Option<i64> {
    (x.fract() == 0.0 && x >= i64::MIN as f64 && x < i64::MAX as f64).then_some(x as i64)
}

/// As BT.CPP prints values: integers in decimal, doubles with six decimals (`%f`), `inf`,
/// `-inf`, `nan` (`-nan` with the sign bit set), strings as they are.
impl fmt::Display for Value {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Value::Int(i) => write!(f, "{i}"),
            Value::Double(x) if x.is_nan() => {
                f.write_str(if x.is_sign_negative() { "-nan" } else { "nan" })
            }
            Value::Double(x) if x.is_infinite() => {
                f.write_str(if *x > 0.0 { "inf" } else { "-inf" })
            }
            Value::Double(x) => write!(f, "{x:.6}"),
            Value::Str(s) => f.write_str(s),
        }
    }
}

/// Entries by key. Each entry also counts its writes (BT.CPP's `sequence_id`, what
/// `WasEntryUpdated` and `SkipUnlessUpdated` look at); two blackboards are equal when their
/// entries are, whatever their counts.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Blackboard {
    entries: BTreeMap<String, Value>,
    #[serde(skip)]
    writes: BTreeMap<String, u64>,
}

impl PartialEq for Blackboard {
    fn eq(&self, other: &Self) -> bool {
        self.entries == other.entries
    }
}

impl Blackboard {
    /// An empty blackboard.
    pub fn new() -> Self {
        Self::default()
    }

    /// The entry `key`'s value.
    pub fn get(&self, key: &str) -> Option<&Value> {
        self.entries.get(key)
    }

    /// Sets `key` to `value` whatever it held (a new entry takes the value's type).
    pub fn set(&mut self, key: &str, value: Value) {
        self.entries.insert(key.to_string(), value);
        count_write(&mut self.writes, key);
    }

    /// How many times entry `key` was written since it was created (a new entry's first
    /// value is write 1, as in BT.CPP); `None` when there is no such entry.
    pub fn writes(&self, key: &str) -> Option<u64> {
        self.entries
            .contains_key(key)
            .then(|| self.writes.get(key).copied().unwrap_or(0))
    }

    /// Replaces the value of an existing entry without counting a write: what BT.CPP's
    /// loops do when they pop the front of a queue in place. `false` when there is none.
    pub fn replace_in_place(&mut self, key: &str, value: Value) -> bool {
        match self.entries.get_mut(key) {
            Some(slot) => {
                *slot = value;
                true
            }
            None => false,
        }
    }

    /// Assigns `value` to the existing entry `key`, converted to its type
    /// ([`Value::converted_like`]); a missing entry is an error.
    pub fn assign(&mut self, key: &str, value: Value) -> Result<&Value, String> {
        let Some(slot) = self.entries.get_mut(key) else {
            return Err(format!("the blackboard has no entry {key:?}"));
        };
        *slot = value.converted_like(slot)?;
        count_write(&mut self.writes, key);
        Ok(slot)
    }

    /// Removes `key`, returning its value.
    pub fn remove(&mut self, key: &str) -> Option<Value> {
        self.writes.remove(key);
        self.entries.remove(key)
    }

    /// Every entry, by key.
    pub fn entries(&self) -> impl Iterator<Item = (&str, &Value)> {
        self.entries.iter().map(|(k, v)| (k.as_str(), v))
    }

    /// The number of entries.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// Whether there are none.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

/// One more write of `key` (its String made only on the first).
fn count_write(writes: &mut BTreeMap<String, u64>, key: &str) {
    match writes.get_mut(key) {
        Some(n) => *n += 1,
        None => {
            writes.insert(key.to_string(), 1);
        }
    }
}

/// Whether `key` can name a blackboard entry in a port (`{key}`): letters, digits, `_`,
/// `.`, `/`, `-`, not starting with a digit; a leading `@` names the root blackboard.
pub fn is_key(key: &str) -> bool {
    let body = key.strip_prefix('@').unwrap_or(key);
    body.chars()
        .next()
        .is_some_and(|c| c.is_alphabetic() || c == '_')
        && body
            .chars()
            .all(|c| c.is_alphanumeric() || matches!(c, '_' | '.' | '/' | '-'))
}

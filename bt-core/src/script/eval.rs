//! Running a parsed script over a blackboard, with BehaviorTree.CPP's rules for types
//! (docs/scripts.md): arithmetic gives doubles, comparisons and logic give 1.0 or 0.0, `+`
//! and `..` join strings, and an assignment converts to the entry's type.

use super::parser::{Expr, ExprKind};
use super::{ScriptEnums, ScriptError};
use crate::blackboard::{Blackboard, Value, exact_int};

pub(super) struct Run<'a> {
    pub(super) code: &'a str,
    pub(super) blackboard: &'a mut Blackboard,
    pub(super) enums: &'a ScriptEnums,
    /// Where the entry a script names is stored (the identity outside SubTrees).
    pub(super) key: &'a dyn Fn(&str) -> String,
}

fn truth(b: bool) -> Value {
    Value::Double(if b { 1.0 } else { 0.0 })
}

impl Run<'_> {
    fn error(&self, e: &Expr, message: impl Into<String>) -> ScriptError {
        ScriptError::at(self.code, e.at, message)
    }

    pub(super) fn eval(&mut self, e: &Expr) -> Result<Value, ScriptError> {
        match &e.kind {
            ExprKind::Literal(v) => Ok(v.clone()),
            ExprKind::Name(name) => {
                if let Some(v) = self.enums.get(name) {
                    return Ok(Value::Double(*v as f64));
                }
                self.blackboard
                    .get(&(self.key)(name))
                    .cloned()
                    .ok_or_else(|| self.error(e, format!("the blackboard has no entry {name:?}")))
            }
            ExprKind::Unary(op, operand) => {
                let v = self.eval(operand)?;
                let Some(x) = v.number() else {
                    return Err(self.error(e, format!("{op} cannot apply to a string")));
                };
                match *op {
                    "-" => Ok(Value::Double(-x)),
                    "!" => Ok(truth(x == 0.0)),
                    _ => {
                        // BT.CPP refuses values past the integers' range, then truncates;
                        // NaN (which its range check lets through) and 2^63 become the
                        // smallest integer, as its cast does on x86.
                        let limit = 2f64.powi(63);
                        if x.abs() > limit {
                            return Err(self.error(e, format!("~ of {v}: out of range")));
                        }
                        let i = if x.is_nan() || x >= limit {
                            i64::MIN
                        } else {
                            x as i64
                        };
                        Ok(Value::Double(!i as f64))
                    }
                }
            }
            ExprKind::Binary(op, left, right) => {
                // Both sides are evaluated, `&&` and `||` included, as in BT.CPP.
                let l = self.eval(left)?;
                let r = self.eval(right)?;
                self.binary(e, op, l, r)
            }
            ExprKind::Compare(ops, operands) => {
                let mut left = self.eval(&operands[0])?;
                for (op, operand) in ops.iter().zip(&operands[1..]) {
                    let right = self.eval(operand)?;
                    if !self.compare(operand, op, &left, &right)? {
                        return Ok(truth(false));
                    }
                    left = right;
                }
                Ok(truth(true))
            }
            ExprKind::If(condition, then, otherwise) => {
                // BT.CPP casts the condition to a double: a string only as digits, not
                // as `true` or an enum name.
                let x = match self.eval(condition)? {
                    Value::Str(s) => leading_number(&s).ok_or_else(|| {
                        self.error(condition, format!("the string {s:?} is not a number"))
                    })?,
                    v => v.number().unwrap_or_default(),
                };
                if x != 0.0 {
                    self.eval(then)
                } else {
                    self.eval(otherwise)
                }
            }
            ExprKind::Assign(key, op, value) => self.assign(e, key, op, value),
        }
    }

    /// A number, or a string read as one (`true`, `false`, an enum, a number).
    fn number_of(&self, at: &Expr, v: &Value) -> Result<f64, ScriptError> {
        match v {
            Value::Str(s) => match s.as_str() {
                "true" => Ok(1.0),
                "false" => Ok(0.0),
                _ => match self.enums.get(s) {
                    Some(x) => Ok(*x as f64),
                    None => leading_number(s)
                        .ok_or_else(|| self.error(at, format!("the string {s:?} is not a number"))),
                },
            },
            other => Ok(other.number().unwrap_or_default()),
        }
    }

    fn binary(&self, e: &Expr, op: &str, l: Value, r: Value) -> Result<Value, ScriptError> {
        match (l.number(), r.number()) {
            (Some(a), Some(b)) => match op {
                "+" => Ok(Value::Double(a + b)),
                "-" => Ok(Value::Double(a - b)),
                "*" => Ok(Value::Double(a * b)),
                "/" => Ok(Value::Double(a / b)),
                "&" | "|" | "^" => {
                    let (Some(a), Some(b)) = (exact_int(a), exact_int(b)) else {
                        return Err(self.error(e, format!("{l} {op} {r}: not integers")));
                    };
                    let v = match op {
                        "&" => a & b,
                        "|" => a | b,
                        _ => a ^ b,
                    };
                    Ok(Value::Double(v as f64))
                }
                "&&" | "||" => {
                    let (Some(a), Some(b)) = (boolean(&l), boolean(&r)) else {
                        return Err(self.error(e, format!("{l} {op} {r}: not true or false")));
                    };
                    Ok(truth(if op == "&&" { a && b } else { a || b }))
                }
                _ => Err(self.error(e, format!("{l} .. {r}: joining needs a string"))),
            },
            (None, None) if op == "+" || op == ".." => Ok(Value::Str(format!("{l}{r}"))),
            (None, _) | (_, None) if op == ".." => Ok(Value::Str(format!("{l}{r}"))),
            _ => Err(self.error(
                e,
                format!("{} {op} {}: not permitted", l.type_name(), r.type_name()),
            )),
        }
    }

    fn compare(&self, at: &Expr, op: &str, l: &Value, r: &Value) -> Result<bool, ScriptError> {
        if let (Value::Str(a), Value::Str(b)) = (l, r) {
            return Ok(ordered(op, a.cmp(b)));
        }
        let a = self.number_of(at, l)?;
        let b = self.number_of(at, r)?;
        // Equality within a float's epsilon; each order as BT.CPP writes it, the negation of
        // its opposite (so NaN is less, greater, at most and at least anything).
        use std::cmp::Ordering::{Greater, Less};
        let same = (a - b).abs() <= f64::from(f32::EPSILON);
        let order = a.partial_cmp(&b);
        Ok(match op {
            "==" => same,
            "!=" => !same,
            "<" => matches!(order, Some(Less) | None),
            ">" => matches!(order, Some(Greater) | None),
            "<=" => order != Some(Greater),
            _ => order != Some(Less),
        })
    }

    fn assign(
        &mut self,
        e: &Expr,
        key: &str,
        op: &str,
        value: &Expr,
    ) -> Result<Value, ScriptError> {
        let stored = (self.key)(key);
        let Some(old) = self.blackboard.get(&stored).cloned() else {
            if op != ":=" {
                return Err(self.error(
                    e,
                    format!("the blackboard has no entry {key:?}; := creates one, {op} does not"),
                ));
            }
            let v = self.eval(value)?;
            self.blackboard.set(&stored, v.clone());
            return Ok(v);
        };
        let v = self.eval(value)?;
        let new = match (op, &v) {
            // A string given to a number entry is read as a number and makes it a double.
            (":=" | "=", Value::Str(_)) if !matches!(old, Value::Str(_)) => {
                Value::Double(self.number_of(value, &v)?)
            }
            (":=" | "=", _) => v.converted_like(&old).map_err(|m| self.error(e, m))?,
            (_, Value::Str(s)) if op == "+=" => Value::Str(format!("{old}{s}"))
                .converted_like(&old)
                .map_err(|m| self.error(e, m))?,
            (_, Value::Str(_)) => {
                return Err(self.error(e, format!("{op} does not apply to strings")));
            }
            _ => {
                let (Some(a), Some(b)) = (old.number(), v.number()) else {
                    return Err(self.error(e, format!("{op} needs a number in {key:?}")));
                };
                let x = match op {
                    "+=" => a + b,
                    "-=" => a - b,
                    "*=" => a * b,
                    _ => a / b,
                };
                Value::Double(x)
                    .converted_like(&old)
                    .map_err(|m| self.error(e, m))?
            }
        };
        self.blackboard.set(&stored, new.clone());
        Ok(new)
    }
}

/// A number as a truth value, as BT.CPP casts: an integer only as 0 or 1, a double when it
/// is not negative (`!= 0`, so NaN is true).
pub(crate) fn boolean(v: &Value) -> Option<bool> {
    match v {
        Value::Int(0) => Some(false),
        Value::Int(1) => Some(true),
        Value::Double(x) if x.is_nan() || *x >= 0.0 => Some(*x != 0.0),
        _ => None,
    }
}

fn ordered(op: &str, order: std::cmp::Ordering) -> bool {
    use std::cmp::Ordering::{Equal, Greater, Less};
    match op {
        "==" => order == Equal,
        "!=" => order != Equal,
        "<" => order == Less,
        ">" => order == Greater,
        "<=" => order != Greater,
        _ => order != Less,
    }
}

/// The number `s` starts with (`12` of `"12 cm"`), as BT.CPP reads a string as a double: a
/// sign, digits, a fraction and an exponent, and nothing before them.
fn leading_number(s: &str) -> Option<f64> {
    let b = s.as_bytes();
    let digits = |mut i: usize| {
        let start = i;
        while b.get(i).is_some_and(u8::is_ascii_digit) {
            i += 1;
        }
        (i, i > start)
    };
    let sign = usize::from(matches!(b.first(), Some(b'+' | b'-')));
    let (mut end, mut any) = digits(sign);
    if b.get(end) == Some(&b'.') {
        let (after, some) = digits(end + 1);
        if any || some {
            end = after;
            any = true;
        }
    }
    if !any {
        return None;
    }
    if matches!(b.get(end), Some(b'e' | b'E')) {
        let sign = usize::from(matches!(b.get(end + 1), Some(b'+' | b'-')));
        let (after, some) = digits(end + 1 + sign);
        if some {
            end = after;
        }
    }
    s[..end].parse().ok()
}

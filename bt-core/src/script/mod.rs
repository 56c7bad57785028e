//! BehaviorTree.CPP's scripting language (docs/scripts.md): the code of `Script`,
//! `ScriptCondition` and the `_skipIf`/`_post`-style attributes. A [`Script`] is parsed once
//! and run any number of times over a [`Blackboard`].
//!
//! ```
//! use bt_core::blackboard::{Blackboard, Value};
//! use bt_core::script::Script;
//! let mut bb = Blackboard::new();
//! let script = Script::parse("count := 2; count += 1; label := 'n=' .. count")?;
//! script.run(&mut bb)?;
//! assert_eq!(bb.get("count"), Some(&Value::Int(3)));
//! assert_eq!(bb.get("label"), Some(&Value::Str("n=3".into())));
//! let check = Script::parse("count > 2 && label != 'none'")?;
//! assert_eq!(check.run(&mut bb)?, Value::Double(1.0));
//! let bad = Script::parse("count := 1 +").unwrap_err();
//! assert_eq!(bad.to_string(), "script \"count := 1 +\", column 13: expected an operand, found the end of the script");
//! # Ok::<(), bt_core::script::ScriptError>(())
//! ```

mod eval;
mod lexer;
mod parser;

use crate::blackboard::{Blackboard, Value};
use std::collections::BTreeMap;

/// The binary operators by level, loosest first (a comparison chain sits between `&&` and
/// `|`).
pub(crate) const LEVELS: [&[&str]; 6] = [
    &["||"],
    &["&&"],
    &["|", "^"],
    &["&"],
    &["+", "-", ".."],
    &["*", "/"],
];
/// The comparisons.
pub(crate) const COMPARISON: [&str; 6] = ["==", "!=", "<=", ">=", "<", ">"];
/// The assignments.
pub(crate) const ASSIGNMENT: [&str; 6] = [":=", "=", "+=", "-=", "*=", "/="];

/// A script's value as a `ScriptCondition` reads it (BT.CPP casts it to `bool`): an integer
/// 0 or 1, a double not negative (true when not 0), or the strings `true`/`false`/`1`/`0`;
/// `None` for anything else.
pub fn truth(value: &Value) -> Option<bool> {
    match value {
        Value::Str(s) => match s.as_str() {
            "true" | "1" => Some(true),
            "false" | "0" => Some(false),
            _ => None,
        },
        number => eval::boolean(number),
    }
}

/// Enum names a script may use as numbers (BT.CPP's `registerScriptingEnum`).
pub type ScriptEnums = BTreeMap<String, i64>;

/// A script that does not parse or fails while it runs: the script (clipped), the column
/// (1-based, in characters) of the token or expression at fault, and what is wrong.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("script {code:?}, column {column}: {message}")]
pub struct ScriptError {
    /// The script, clipped to 80 characters.
    pub code: String,
    /// 1-based column.
    pub column: usize,
    /// What is wrong, naming the value.
    pub message: String,
}

impl ScriptError {
    pub(crate) fn at(code: &str, offset: usize, message: impl Into<String>) -> Self {
        let column = code.get(..offset).map_or(1, |s| s.chars().count() + 1);
        ScriptError {
            code: crate::text::clip(code),
            column,
            message: message.into(),
        }
    }
}

/// A parsed script: statements separated by `;`.
#[derive(Debug, Clone, PartialEq)]
pub struct Script {
    code: String,
    statements: Vec<parser::Expr>,
}

impl Script {
    /// Parses `code`.
    pub fn parse(code: &str) -> Result<Script, ScriptError> {
        let tokens = lexer::tokens(code)?;
        let statements = parser::Parser::new(code, tokens).statements()?;
        Ok(Script {
            code: code.to_string(),
            statements,
        })
    }

    /// The script as written.
    pub fn code(&self) -> &str {
        &self.code
    }

    /// Runs every statement over `blackboard`, returning the last one's value. A statement
    /// that fails stops the script; what the earlier ones wrote stays, as in BT.CPP.
    pub fn run(&self, blackboard: &mut Blackboard) -> Result<Value, ScriptError> {
        self.run_with(blackboard, &ScriptEnums::new())
    }

    /// As [`Script::run`], with enum names resolved to their numbers.
    pub fn run_with(
        &self,
        blackboard: &mut Blackboard,
        enums: &ScriptEnums,
    ) -> Result<Value, ScriptError> {
        self.run_scoped(blackboard, enums, &|k| {
            k.trim_start_matches('@').to_string()
        })
    }

    /// As [`Script::run_with`], each entry the script names stored under `key(name)`
    /// (a SubTree's scope: its remapped, autoremapped and own entries).
    pub fn run_scoped(
        &self,
        blackboard: &mut Blackboard,
        enums: &ScriptEnums,
        key: &dyn Fn(&str) -> String,
    ) -> Result<Value, ScriptError> {
        let mut run = eval::Run {
            code: &self.code,
            blackboard,
            enums,
            key,
        };
        let mut last = Value::Int(0);
        for statement in &self.statements {
            last = run.eval(statement)?;
        }
        Ok(last)
    }
}

//! The script's grammar (docs/scripts.md), by precedence climbing over the tokens:
//! statements separated by `;`, each an assignment to a blackboard entry or an expression.

use super::ScriptError;
use super::lexer::Token;
use crate::blackboard::Value;

/// An expression, with the byte offset it starts at (for messages).
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Expr {
    pub(super) at: usize,
    pub(super) kind: ExprKind,
}

#[derive(Debug, Clone, PartialEq)]
pub(super) enum ExprKind {
    Literal(Value),
    /// A blackboard entry (a leading `@`, the root blackboard's, removed).
    Name(String),
    /// `-`, `!` or `~`.
    Unary(&'static str, Box<Expr>),
    /// `+ - * / .. & | ^ && ||`.
    Binary(&'static str, Box<Expr>, Box<Expr>),
    /// A chain `a < b <= c`: every neighbouring pair must hold.
    Compare(Vec<&'static str>, Vec<Expr>),
    /// `condition ? then : otherwise`.
    If(Box<Expr>, Box<Expr>, Box<Expr>),
    /// `key OP value` with OP one of `:= = += -= *= /=`.
    Assign(String, &'static str, Box<Expr>),
}

use super::{ASSIGNMENT, COMPARISON, LEVELS};

pub(super) struct Parser<'a> {
    code: &'a str,
    tokens: Vec<(Token, usize)>,
    next: usize,
}

impl<'a> Parser<'a> {
    pub(super) fn new(code: &'a str, tokens: Vec<(Token, usize)>) -> Self {
        Parser {
            code,
            tokens,
            next: 0,
        }
    }

    fn peek(&self) -> &Token {
        self.tokens.get(self.next).map_or(&Token::End, |(t, _)| t)
    }

    fn offset(&self) -> usize {
        self.tokens
            .get(self.next)
            .map_or(self.code.len(), |(_, at)| *at)
    }

    fn op(&self) -> Option<&'static str> {
        match self.peek() {
            Token::Op(op) => Some(op),
            _ => None,
        }
    }

    fn error(&self, message: impl Into<String>) -> ScriptError {
        ScriptError::at(self.code, self.offset(), message)
    }

    fn expect(&mut self, op: &str) -> Result<(), ScriptError> {
        if self.op() == Some(op) {
            self.next += 1;
            Ok(())
        } else {
            Err(self.error(format!("expected {op:?}, found {}", self.shown())))
        }
    }

    fn shown(&self) -> String {
        match self.peek() {
            Token::End => "the end of the script".into(),
            Token::Op(op) => format!("{op:?}"),
            Token::Name(n) => format!("{n:?}"),
            Token::Str(s) => format!("the string {s:?}"),
            Token::Int(i) => format!("the number {i}"),
            Token::Real(x) => format!("the number {x}"),
        }
    }

    /// Every statement; an empty script, an empty statement (`;;`) and a trailing `;` are
    /// refused, as BT.CPP refuses them.
    pub(super) fn statements(mut self) -> Result<Vec<Expr>, ScriptError> {
        if self.peek() == &Token::End {
            return Err(self.error("the script is empty"));
        }
        let mut out = vec![self.statement()?];
        while self.op() == Some(";") {
            self.next += 1;
            out.push(self.statement()?);
        }
        if self.peek() != &Token::End {
            return Err(self.error(format!("expected \";\", found {}", self.shown())));
        }
        Ok(out)
    }

    fn statement(&mut self) -> Result<Expr, ScriptError> {
        let at = self.offset();
        if let Token::Name(name) = self.peek().clone()
            && let Some((Token::Op(op), _)) = self.tokens.get(self.next + 1)
            && ASSIGNMENT.contains(op)
        {
            let op = *op;
            self.next += 2;
            let value = self.expression()?;
            // `@key` (the root blackboard's) keeps its `@` for the executor's scopes.
            let key = name.to_string();
            return Ok(Expr {
                at,
                kind: ExprKind::Assign(key, op, Box::new(value)),
            });
        }
        self.expression()
    }

    /// A ternary or anything tighter. A ternary may nest in its `then` branch; in its `else`
    /// branch only within parentheses (BT.CPP: "operator cannot be chained").
    fn expression(&mut self) -> Result<Expr, ScriptError> {
        let at = self.offset();
        let condition = self.level(0)?;
        if self.op() != Some("?") {
            return Ok(condition);
        }
        self.next += 1;
        let then = self.expression()?;
        self.expect(":")?;
        let otherwise = self.level(0)?;
        if self.op() == Some("?") {
            return Err(
                self.error("a ternary cannot be chained in its else branch; add parentheses")
            );
        }
        Ok(Expr {
            at,
            kind: ExprKind::If(Box::new(condition), Box::new(then), Box::new(otherwise)),
        })
    }

    /// Binary level `i` and tighter, each level left-associative; the comparisons come
    /// between level 1 (`&&`) and level 2 (`| ^`).
    fn level(&mut self, i: usize) -> Result<Expr, ScriptError> {
        let at = self.offset();
        let mut left = self.tighter(i)?;
        while let Some(op) = self.op().filter(|op| LEVELS[i].contains(op)) {
            self.next += 1;
            let right = self.tighter(i)?;
            left = Expr {
                at,
                kind: ExprKind::Binary(op, Box::new(left), Box::new(right)),
            };
        }
        Ok(left)
    }

    /// What binds tighter than level `i`.
    fn tighter(&mut self, i: usize) -> Result<Expr, ScriptError> {
        match i {
            1 => self.comparison(),
            _ if i + 1 == LEVELS.len() => self.unary(),
            _ => self.level(i + 1),
        }
    }

    fn comparison(&mut self) -> Result<Expr, ScriptError> {
        let at = self.offset();
        let mut operands = vec![self.level(2)?];
        let mut ops = Vec::new();
        while let Some(op) = self.op().filter(|op| COMPARISON.contains(op)) {
            self.next += 1;
            ops.push(op);
            operands.push(self.level(2)?);
        }
        if ops.is_empty() {
            return Ok(operands.remove(0));
        }
        Ok(Expr {
            at,
            kind: ExprKind::Compare(ops, operands),
        })
    }

    fn unary(&mut self) -> Result<Expr, ScriptError> {
        let at = self.offset();
        if let Some(op @ ("-" | "!" | "~")) = self.op() {
            self.next += 1;
            let operand = self.unary()?;
            return Ok(Expr {
                at,
                kind: ExprKind::Unary(op, Box::new(operand)),
            });
        }
        let kind = match self.peek().clone() {
            Token::Int(i) => ExprKind::Literal(Value::Int(i)),
            Token::Real(x) => ExprKind::Literal(Value::Double(x)),
            Token::Str(s) => ExprKind::Literal(Value::Str(s)),
            Token::Name(n) => ExprKind::Name(n.to_string()),
            Token::Op("(") => {
                self.next += 1;
                let inner = self.expression()?;
                self.expect(")")?;
                return Ok(inner);
            }
            _ => return Err(self.error(format!("expected an operand, found {}", self.shown()))),
        };
        self.next += 1;
        Ok(Expr { at, kind })
    }
}

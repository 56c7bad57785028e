//! The study's string form: a pre-order token list.
//!
//! `s(` Sequence, `f(` Fallback (memoryless), `sm(` / `fm(` with memory, `p(` Parallel,
//! `)` closes the last open control node; leaves are their library templates ending in `?`
//! (conditions) or `!` (actions), object names in double quotes, `~` negating a condition.
//! Our extensions, for nodes the study did not have: `ss(` (BT.CPP `SequenceWithMemory`),
//! `p:S:F(` for a Parallel with thresholds other than (-1, 1), and the decorators
//! `inverter(`, `force_success(`, `force_failure(`, `repeat:N(`, `retry:N(`, `timeout:N(`;
//! BT.CPP's `if_then_else(`, `while_do_else(`, `parallel_all(` / `parallel_all:N(`,
//! `keep_running_until_failure(`, `run_once(` / `run_once:keep(` (then_skip false).
//! `~cond?` is an Inverter over a condition. A node's pre- and post-condition scripts come
//! before it, each as its BT.CPP attribute and the code in double quotes:
//! `_skipIf "x > 2" grasp "cup"!`. A parameter bound to a blackboard entry is the key in
//! braces: `grasp {target}!`. Nodes without a template (a robot's own) list their ports:
//! `@RecoveryNode[number_of_retries="6"](` for a custom control or decorator,
//! `ComputePathToPose[goal={goal}]!` for a foreign leaf; a SubTree is
//! `subtree:Talk[message="{msg}" _autoremap="true"]( ... )` over its tree's root. Ids,
//! locks and names are not kept.

use crate::error::{CoreError, Origin};
use crate::library::template::{Piece, pieces, render};
use crate::library::{NodeLibrary, ParamType};
use crate::text::{clip, line_col};
use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Control, Decorator, Hook, Leaf, Node, NodeKind, Tree};
use crate::value::ParamValue;
use std::collections::BTreeMap;
use std::fmt::Write as _;

fn parse_opener(word: &str) -> Option<NodeKind> {
    let body = word.strip_suffix('(')?;
    let (head, args) = match body.split_once(':') {
        Some((h, a)) => (h, Some(a)),
        None => (body, None),
    };
    let int = |s: &str| s.parse::<i32>().ok();
    Some(match (head, args) {
        ("s", None) => NodeKind::Control(Control::Sequence),
        ("f", None) => NodeKind::Control(Control::Fallback),
        ("sm", None) => NodeKind::Control(Control::SequenceWithMemory),
        ("fm", None) => NodeKind::Control(Control::FallbackWithMemory),
        ("ss", None) => NodeKind::Control(Control::SequenceStar),
        ("p", None) => NodeKind::Control(Control::Parallel {
            success_threshold: -1,
            failure_threshold: 1,
        }),
        ("p", Some(a)) => {
            let (s, f) = a.split_once(':')?;
            NodeKind::Control(Control::Parallel {
                success_threshold: int(s)?,
                failure_threshold: int(f)?,
            })
        }
        ("if_then_else", None) => NodeKind::Control(Control::IfThenElse),
        ("while_do_else", None) => NodeKind::Control(Control::WhileDoElse),
        ("parallel_all", None) => NodeKind::Control(Control::ParallelAll { max_failures: 1 }),
        ("parallel_all", Some(n)) => NodeKind::Control(Control::ParallelAll {
            max_failures: int(n)?,
        }),
        ("keep_running_until_failure", None) => {
            NodeKind::Decorator(Decorator::KeepRunningUntilFailure)
        }
        ("run_once", None) => NodeKind::Decorator(Decorator::RunOnce { then_skip: true }),
        ("run_once", Some("keep")) => NodeKind::Decorator(Decorator::RunOnce { then_skip: false }),
        ("inverter", None) => NodeKind::Decorator(Decorator::Inverter),
        ("force_success", None) => NodeKind::Decorator(Decorator::ForceSuccess),
        ("force_failure", None) => NodeKind::Decorator(Decorator::ForceFailure),
        ("repeat", Some(n)) => NodeKind::Decorator(Decorator::Repeat { cycles: int(n)? }),
        ("retry", Some(n)) => {
            NodeKind::Decorator(Decorator::RetryUntilSuccessful { attempts: int(n)? })
        }
        ("timeout", Some(n)) => NodeKind::Decorator(Decorator::Timeout {
            ticks: n.parse().ok()?,
        }),
        _ => return None,
    })
}

/// The text of one leaf, e.g. `grasp "red cube"!`.
pub fn leaf_to_string(leaf: &Leaf, library: &NodeLibrary) -> String {
    let mut out = String::new();
    push_leaf(leaf, library, &mut out);
    out
}

/// Appends [`leaf_to_string`]'s text to `out`.
fn push_leaf(leaf: &Leaf, library: &NodeLibrary, out: &mut String) {
    match library.get(&leaf.behavior) {
        Some(b) if b.foreign => out.push_str(&super::port_list::foreign_leaf(leaf, b)),
        Some(b) => render(&b.template, &leaf.params, &leaf.bindings, out),
        None => out.push_str(&leaf.behavior),
    }
    out.push(if leaf.kind == LeafKind::Condition {
        '?'
    } else {
        '!'
    });
}

pub(super) fn escape(s: &str) -> String {
    s.replace('\\', "\\\\").replace('"', "\\\"")
}

/// The string form of any [`Tree`] (an editor's own document model, say).
pub fn of_tree<T: Tree + ?Sized>(tree: &T, library: &NodeLibrary) -> Result<String, CoreError> {
    Ok(to_string(&tree.to_behavior_tree()?, library))
}

/// The tree in the string form (the canonical key for caches and comparisons).
pub fn to_string(tree: &BehaviorTree, library: &NodeLibrary) -> String {
    let mut out = String::with_capacity(256);
    write_node(tree.root(), library, &mut out);
    out
}

/// Starts a token of the string form: tokens are separated by one space.
fn token(out: &mut String) -> &mut String {
    if !out.is_empty() {
        out.push(' ');
    }
    out
}

/// Appends the node's tokens (written into one string: as a list of token strings joined,
/// this was a third of GP's breeding).
fn write_node(n: &Node, library: &NodeLibrary, out: &mut String) {
    for (hook, code) in n.hooks() {
        let _ = write!(token(out), "{hook} \"{}\"", escape(code));
    }
    let opener = match n.kind() {
        NodeKind::Leaf(l) => return push_leaf(l, library, token(out)),
        NodeKind::Decorator(Decorator::Inverter)
            if n.children().len() == 1
                && n.children()[0].hooks().is_empty()
                && n.children()[0]
                    .as_leaf()
                    .is_some_and(|l| l.kind == LeafKind::Condition) =>
        {
            if let Some(l) = n.children()[0].as_leaf() {
                token(out).push('~');
                push_leaf(l, library, out);
            }
            return;
        }
        NodeKind::Control(c) => c.token(),
        NodeKind::Decorator(d) => d.token(),
        NodeKind::Custom(c) => super::port_list::custom_opener(c),
        NodeKind::SubTree(t) => super::port_list::subtree_opener(t),
    };
    token(out).push_str(&opener);
    for c in n.children() {
        write_node(c, library, out);
    }
    token(out).push(')');
}

struct Parser<'a> {
    text: &'a str,
    pos: usize,
    library: &'a NodeLibrary,
    origin: &'a Origin,
}

impl<'a> Parser<'a> {
    fn err(&self, at: usize, message: String) -> CoreError {
        let (line, column) = line_col(self.text, at);
        CoreError::Syntax {
            origin: self.origin.clone(),
            line,
            column,
            message,
        }
    }

    fn skip_ws(&mut self) {
        let rest = &self.text[self.pos..];
        self.pos += rest.len() - rest.trim_start().len();
    }

    fn node(&mut self, depth: usize) -> Result<Node, CoreError> {
        if depth > 200 {
            return Err(self.err(self.pos, "nesting deeper than 200 levels".into()));
        }
        let hooks = self.hooks()?;
        let mut node = self.bare_node(depth)?;
        node.hooks = hooks;
        Ok(node)
    }

    /// The `_skipIf "code"` prefixes of a node, if any.
    fn hooks(&mut self) -> Result<BTreeMap<Hook, String>, CoreError> {
        let mut hooks = BTreeMap::new();
        loop {
            self.skip_ws();
            let start = self.pos;
            let rest = &self.text[start..];
            let word = rest.split(char::is_whitespace).next().unwrap_or("");
            let Some(hook) = Hook::from_attribute(word) else {
                return Ok(hooks);
            };
            self.pos += word.len();
            self.skip_ws();
            let (code, after) = parse_quoted(&self.text[self.pos..]).ok_or_else(|| {
                self.err(
                    self.pos,
                    format!("{word} needs its script in double quotes"),
                )
            })?;
            if hooks.insert(hook, code).is_some() {
                return Err(self.err(start, format!("{word} given twice for one node")));
            }
            self.pos = self.text.len() - after.len();
        }
    }

    fn bare_node(&mut self, depth: usize) -> Result<Node, CoreError> {
        self.skip_ws();
        let start = self.pos;
        let rest = &self.text[start..];
        if rest.is_empty() {
            return Err(self.err(start, "expected a node, found the end of the text".into()));
        }
        if rest.starts_with(')') {
            return Err(self.err(start, "unexpected ')'".into()));
        }
        let word = rest.split(char::is_whitespace).next().unwrap_or("");
        let opener = match rest.starts_with('@') {
            _ if rest.starts_with("subtree:") => {
                let (t, after) = super::port_list::read_subtree_opener(rest).ok_or_else(|| {
                    self.err(
                        start,
                        format!("{:?} is not a subtree:Id[port=\"value\" ...](", clip(word)),
                    )
                })?;
                Some((NodeKind::SubTree(t), rest.len() - after.len()))
            }
            true => Some(self.custom_opener(start)?),
            false if word.ends_with('(') && !word.starts_with('"') => {
                let kind = parse_opener(word)
                    .ok_or_else(|| self.err(start, format!("unknown node {:?}", clip(word))))?;
                Some((kind, word.len()))
            }
            false => None,
        };
        if let Some((kind, len)) = opener {
            self.pos += len;
            let mut children = Vec::new();
            loop {
                self.skip_ws();
                if self.text[self.pos..].starts_with(')') {
                    self.pos += 1;
                    break;
                }
                if self.pos >= self.text.len() {
                    return Err(
                        self.err(start, format!("{:?} is never closed with ')'", clip(word)))
                    );
                }
                children.push(self.node(depth + 1)?);
            }
            let node = Node {
                id: crate::tree::NodeId(0),
                kind,
                locked: false,
                name: None,
                hooks: Default::default(),
                layout: None,
                children,
            };
            return Ok(node);
        }
        self.leaf(start)
    }

    /// A custom node's `@Id[ports](`: its kind and the opener's length.
    fn custom_opener(&self, start: usize) -> Result<(NodeKind, usize), CoreError> {
        let rest = &self.text[start..];
        let (id, ports, after) = super::port_list::read_custom_opener(rest).ok_or_else(|| {
            self.err(
                start,
                format!(
                    "{:?} is not a custom node @Id[port=\"value\" ...](",
                    clip(rest.split(char::is_whitespace).next().unwrap_or(""))
                ),
            )
        })?;
        let spec = self.library.custom_node(id).ok_or_else(|| {
            self.err(
                start,
                format!("unknown custom node @{id}: the node library does not declare it"),
            )
        })?;
        let kind = NodeKind::Custom(crate::tree::Custom {
            model_id: id.to_string(),
            category: spec.category,
            ports,
        });
        Ok((kind, rest.len() - after.len()))
    }

    fn leaf(&mut self, start: usize) -> Result<Node, CoreError> {
        let rest = &self.text[start..];
        let (negated, body_start) = if rest.starts_with('~') {
            (true, start + 1)
        } else {
            (false, start)
        };
        let mut in_quotes = false;
        let mut escaped = false;
        let mut end = None;
        for (i, ch) in self.text[body_start..].char_indices() {
            match ch {
                _ if escaped => escaped = false,
                '\\' if in_quotes => escaped = true,
                '"' => in_quotes = !in_quotes,
                '?' | '!' if !in_quotes => {
                    end = Some((body_start + i, ch));
                    break;
                }
                _ => {}
            }
        }
        let (end, mark) = end.ok_or_else(|| {
            self.err(
                start,
                format!("leaf {:?} does not end with '?' or '!'", clip(rest)),
            )
        })?;
        let body = &self.text[body_start..end];
        let kind = if mark == '?' {
            LeafKind::Condition
        } else {
            LeafKind::Action
        };
        let leaf = match_leaf(body, kind, self.library).ok_or_else(|| {
            let what = if kind == LeafKind::Condition {
                "condition"
            } else {
                "action"
            };
            self.err(
                start,
                format!(
                    "no {what} of the node library matches {:?}",
                    clip(&self.text[start..=end])
                ),
            )
        })?;
        self.pos = end + 1;
        if negated {
            if kind != LeafKind::Condition {
                return Err(self.err(start, "'~' negates conditions only".into()));
            }
            return Ok(Node::decorator(Decorator::Inverter, Node::leaf(leaf)));
        }
        Ok(Node::leaf(leaf))
    }
}

/// Matches leaf text (without `?`/`!`) against the library's templates of `kind`.
pub fn match_leaf(body: &str, kind: LeafKind, library: &NodeLibrary) -> Option<Leaf> {
    library
        .behaviors()
        .iter()
        .chain(crate::library::builtin::builtins())
        .filter(|b| b.kind == kind)
        .find_map(|b| {
            if b.foreign {
                return super::port_list::read_foreign_leaf(body, kind, b);
            }
            let mut cursor = body;
            let mut params = BTreeMap::new();
            let mut bindings = BTreeMap::new();
            for piece in pieces(&b.template).ok()? {
                match piece {
                    Piece::Text(t) => {
                        for word in t.split_whitespace() {
                            cursor = cursor.trim_start().strip_prefix(word)?;
                        }
                    }
                    Piece::Param(name) => {
                        let spec = b.param(name)?;
                        let here = cursor.trim_start();
                        if let Some((key, rest)) = parse_binding(here) {
                            bindings.insert(name.to_string(), key.to_string());
                            cursor = rest;
                            continue;
                        }
                        let (v, rest) = parse_value(here, &spec.ty)?;
                        params.insert(name.to_string(), v);
                        cursor = rest;
                    }
                }
            }
            cursor.trim().is_empty().then(|| Leaf {
                behavior: b.name.clone(),
                kind,
                params,
                bindings,
            })
        })
}

/// `{key}` at the start of `s`: a parameter bound to a blackboard entry.
pub(super) fn parse_binding(s: &str) -> Option<(&str, &str)> {
    let body = s.strip_prefix('{')?;
    let end = body.find('}')?;
    let key = &body[..end];
    crate::blackboard::is_key(key).then(|| (key, &body[end + 1..]))
}

pub(super) fn parse_quoted(s: &str) -> Option<(String, &str)> {
    let mut chars = s.strip_prefix('"')?.char_indices();
    let mut out = String::new();
    while let Some((i, ch)) = chars.next() {
        match ch {
            '\\' => out.push(chars.next()?.1),
            '"' => return Some((out, &s[i + 2..])),
            c => out.push(c),
        }
    }
    None
}

fn parse_number(s: &str) -> Option<(f64, &str)> {
    let end = s
        .find(|c: char| !(c.is_ascii_digit() || "+-.eE".contains(c)))
        .unwrap_or(s.len());
    let x: f64 = s[..end].parse().ok()?;
    Some((x, &s[end..]))
}

fn parse_tuple<const N: usize>(s: &str) -> Option<([f64; N], &str)> {
    let mut rest = s.strip_prefix('(')?;
    let mut out = [0.0; N];
    for (i, slot) in out.iter_mut().enumerate() {
        let (x, r) = parse_number(rest.trim_start())?;
        *slot = x;
        rest = r.trim_start();
        rest = if i + 1 < N {
            rest.strip_prefix(',')?
        } else {
            rest.strip_prefix(')')?
        };
    }
    Some((out, rest))
}

pub(super) fn parse_value<'s>(s: &'s str, ty: &ParamType) -> Option<(ParamValue, &'s str)> {
    Some(match ty {
        ParamType::Object { .. } => {
            let (v, r) = parse_quoted(s)?;
            (ParamValue::Object(v), r)
        }
        ParamType::Text { .. } => {
            let (v, r) = parse_quoted(s)?;
            (ParamValue::Text(v), r)
        }
        ParamType::Vec3 { .. } => {
            let (v, r) = parse_tuple::<3>(s)?;
            (ParamValue::Vec3(v), r)
        }
        ParamType::Vec2 { .. } => {
            let (v, r) = parse_tuple::<2>(s)?;
            (ParamValue::Vec2(v), r)
        }
        ParamType::Angle { .. } => {
            let (v, r) = parse_number(s)?;
            (ParamValue::Angle(v), r)
        }
        ParamType::Float { .. } => {
            let (v, r) = parse_number(s)?;
            (ParamValue::Float(v), r)
        }
        ParamType::Int { .. } => {
            let end = s
                .find(|c: char| !(c.is_ascii_digit() || c == '-' || c == '+'))
                .unwrap_or(s.len());
            (ParamValue::Int(s[..end].parse().ok()?), &s[end..])
        }
        ParamType::Bool { .. } => {
            if let Some(r) = s.strip_prefix("true") {
                (ParamValue::Bool(true), r)
            } else {
                (ParamValue::Bool(false), s.strip_prefix("false")?)
            }
        }
    })
}

/// Reads a tree in the string form; ids are assigned in pre-order.
pub fn from_str(
    text: &str,
    library: &NodeLibrary,
    origin: &Origin,
) -> Result<BehaviorTree, CoreError> {
    // A byte-order mark is skipped, as in JSON and XML.
    let text = crate::text::strip_bom(text);
    let mut p = Parser {
        text,
        pos: 0,
        library,
        origin,
    };
    let root = p.node(0)?;
    p.skip_ws();
    if p.pos < text.len() {
        return Err(p.err(
            p.pos,
            format!(
                "unexpected text after the root node: {:?}",
                clip(&text[p.pos..])
            ),
        ));
    }
    BehaviorTree::new(root).map_err(|e| CoreError::Parse {
        origin: origin.clone(),
        message: e.to_string(),
    })
}

//! BehaviorTree.CPP v4 XML, with a `<TreeNodesModel>` for Groot2.
//!
//! Mapping: Sequence/Fallback = `ReactiveSequence`/`ReactiveFallback`; SequenceWithMemory /
//! FallbackWithMemory = BT.CPP `Sequence` / `Fallback`; SequenceStar = `SequenceWithMemory`;
//! Parallel = `Parallel` (`success_count`, `failure_count`); decorators by their BT.CPP names
//! (`Repeat num_cycles`, `RetryUntilSuccessful num_attempts`, `Timeout msec` with one tick =
//! 200 ms). Leaves in compact form with ports as attributes: objects as names, vectors as
//! `;`-separated numbers.

use crate::error::{CoreError, Origin, line_col};
use crate::library::{LeafKind, NodeLibrary, ParamType};
use crate::tree::{BehaviorTree, Control, Decorator, Leaf, Node, NodeId, NodeKind};
use crate::value::{ParamValue, fmt_number};
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use std::collections::BTreeMap;

/// Milliseconds per tick used to map `Timeout(ticks)` to BT.CPP's `msec`.
pub const MSEC_PER_TICK: u32 = 200;

/// BT.CPP's reserved attributes: kept (`name`) or reported, never an error.
const RESERVED: &[&str] = &[
    "_skipIf",
    "_successIf",
    "_failureIf",
    "_while",
    "_onSuccess",
    "_onFailure",
    "_onHalted",
    "_post",
    "_description",
    "_autoremap",
    "_uid",
    "_fullpath",
];

/// Export options.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct XmlOptions {
    /// The `ID` of the tree (default `MainTree`).
    pub tree_id: String,
    /// Write leaf ports (set to false for BT.CPP's port-less simple nodes).
    pub ports: bool,
    /// Write the `<TreeNodesModel>`.
    pub model: bool,
}

impl Default for XmlOptions {
    fn default() -> Self {
        XmlOptions {
            tree_id: "MainTree".into(),
            ports: true,
            model: true,
        }
    }
}

/// Whether `name` follows BT.CPP's (and XML's) rules for IDs and port names; we allow the
/// safe subset `[A-Za-z_][A-Za-z0-9_]*`.
pub fn is_valid_xml_name(name: &str) -> bool {
    let mut chars = name.chars();
    chars
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
}

fn esc(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            '\'' => o.push_str("&apos;"),
            '\n' => o.push_str("&#10;"),
            '\t' => o.push_str("&#9;"),
            '\r' => o.push_str("&#13;"),
            c => o.push(c),
        }
    }
    o
}

/// The XML text of a parameter value.
pub fn value_text(v: &ParamValue) -> String {
    match v {
        ParamValue::Object(s) | ParamValue::Text(s) => s.clone(),
        ParamValue::Vec3(a) => a
            .iter()
            .map(|x| fmt_number(*x))
            .collect::<Vec<_>>()
            .join(";"),
        ParamValue::Vec2(a) => a
            .iter()
            .map(|x| fmt_number(*x))
            .collect::<Vec<_>>()
            .join(";"),
        ParamValue::Angle(x) | ParamValue::Float(x) => fmt_number(*x),
        ParamValue::Int(i) => i.to_string(),
        ParamValue::Bool(b) => b.to_string(),
    }
}

fn element_name(kind: &NodeKind, library: &NodeLibrary) -> String {
    match kind {
        NodeKind::Control(c) => match c {
            Control::Sequence => "ReactiveSequence",
            Control::Fallback => "ReactiveFallback",
            Control::SequenceWithMemory => "Sequence",
            Control::FallbackWithMemory => "Fallback",
            Control::SequenceStar => "SequenceWithMemory",
            Control::Parallel { .. } => "Parallel",
        }
        .to_string(),
        NodeKind::Decorator(d) => match d {
            Decorator::Inverter => "Inverter",
            Decorator::ForceSuccess => "ForceSuccess",
            Decorator::ForceFailure => "ForceFailure",
            Decorator::Repeat { .. } => "Repeat",
            Decorator::RetryUntilSuccessful { .. } => "RetryUntilSuccessful",
            Decorator::Timeout { .. } => "Timeout",
        }
        .to_string(),
        NodeKind::Leaf(l) => library
            .get(&l.behavior)
            .map_or_else(|| l.behavior.clone(), |b| b.model_id.clone()),
    }
}

fn attributes(n: &Node, library: &NodeLibrary, opts: &XmlOptions) -> Vec<(String, String)> {
    let mut a = Vec::new();
    if let Some(name) = n.name() {
        a.push(("name".to_string(), name.to_string()));
    }
    match n.kind() {
        NodeKind::Control(Control::Parallel {
            success_threshold,
            failure_threshold,
        }) => {
            a.push(("success_count".into(), success_threshold.to_string()));
            a.push(("failure_count".into(), failure_threshold.to_string()));
        }
        NodeKind::Decorator(Decorator::Repeat { cycles }) => {
            a.push(("num_cycles".into(), cycles.to_string()))
        }
        NodeKind::Decorator(Decorator::RetryUntilSuccessful { attempts }) => {
            a.push(("num_attempts".into(), attempts.to_string()))
        }
        NodeKind::Decorator(Decorator::Timeout { ticks }) => a.push((
            "msec".into(),
            (u64::from(*ticks) * u64::from(MSEC_PER_TICK)).to_string(),
        )),
        NodeKind::Leaf(l) if opts.ports => {
            // Library order, so that the output does not depend on map order.
            if let Some(b) = library.get(&l.behavior) {
                for p in &b.params {
                    if let Some(v) = l.params.get(&p.name) {
                        a.push((p.name.clone(), value_text(v)));
                    }
                }
            }
        }
        _ => {}
    }
    a
}

fn write_node(n: &Node, library: &NodeLibrary, opts: &XmlOptions, indent: usize, out: &mut String) {
    let pad = "  ".repeat(indent);
    let name = element_name(n.kind(), library);
    out.push_str(&format!("{pad}<{name}"));
    for (k, v) in attributes(n, library, opts) {
        out.push_str(&format!(" {k}=\"{}\"", esc(&v)));
    }
    if n.children().is_empty() {
        out.push_str("/>\n");
    } else {
        out.push_str(">\n");
        for c in n.children() {
            write_node(c, library, opts, indent + 1, out);
        }
        out.push_str(&format!("{pad}</{name}>\n"));
    }
}

fn port_type(ty: &ParamType) -> &'static str {
    match ty {
        ParamType::Angle { .. } | ParamType::Float { .. } => "double",
        ParamType::Int { .. } => "int",
        ParamType::Bool { .. } => "bool",
        _ => "std::string",
    }
}

/// The tree as BT.CPP v4 XML.
pub fn to_string(tree: &BehaviorTree, library: &NodeLibrary, opts: &XmlOptions) -> String {
    let mut out = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    out.push_str(&format!(
        "<root BTCPP_format=\"4\" main_tree_to_execute=\"{}\">\n",
        esc(&opts.tree_id)
    ));
    out.push_str(&format!("  <BehaviorTree ID=\"{}\">\n", esc(&opts.tree_id)));
    write_node(tree.root(), library, opts, 2, &mut out);
    out.push_str("  </BehaviorTree>\n");
    if opts.model {
        out.push_str("  <TreeNodesModel>\n");
        for b in &library.behaviors {
            let tag = if b.kind == LeafKind::Condition {
                "Condition"
            } else {
                "Action"
            };
            let ports: Vec<_> = if opts.ports {
                b.params.iter().collect()
            } else {
                Vec::new()
            };
            if ports.is_empty() {
                out.push_str(&format!("    <{tag} ID=\"{}\"/>\n", esc(&b.model_id)));
                continue;
            }
            out.push_str(&format!("    <{tag} ID=\"{}\">\n", esc(&b.model_id)));
            for p in ports {
                let default =
                    p.ty.default_value()
                        .map(|v| format!(" default=\"{}\"", esc(&value_text(&v))))
                        .unwrap_or_default();
                out.push_str(&format!(
                    "      <input_port name=\"{}\" type=\"{}\"{default}>{}</input_port>\n",
                    esc(&p.name),
                    port_type(&p.ty),
                    esc(&p.description)
                ));
            }
            out.push_str(&format!("    </{tag}>\n"));
        }
        out.push_str("  </TreeNodesModel>\n");
    }
    out.push_str("</root>\n");
    out
}

/// A parsed file: the tree and notes about BT.CPP attributes that were not kept.
#[derive(Debug, Clone, PartialEq)]
pub struct XmlImport {
    /// The tree (ids in pre-order).
    pub tree: BehaviorTree,
    /// Reserved attributes that have no equivalent here, with their lines.
    pub warnings: Vec<String>,
}

struct Element {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Element>,
    pos: usize,
}

struct Ctx<'a> {
    text: &'a str,
    origin: &'a Origin,
    library: &'a NodeLibrary,
    warnings: Vec<String>,
}

impl Ctx<'_> {
    fn err(&self, pos: usize, message: String) -> CoreError {
        let (line, column) = line_col(self.text, pos);
        CoreError::Syntax {
            origin: self.origin.clone(),
            line,
            column,
            message,
        }
    }
}

fn read_attrs(
    e: &BytesStart<'_>,
    ctx: &Ctx<'_>,
    pos: usize,
) -> Result<Vec<(String, String)>, CoreError> {
    let mut out = Vec::new();
    for a in e.attributes() {
        let a = a.map_err(|err| ctx.err(pos, format!("bad attribute: {err}")))?;
        let key = a.key.as_ref().to_string();
        let value = a
            .normalized_value(XmlVersion::Implicit1_0)
            .map_err(|err| ctx.err(pos, format!("bad value of attribute {key:?}: {err}")))?
            .to_string();
        out.push((key, value));
    }
    Ok(out)
}

fn parse_dom(ctx: &Ctx<'_>) -> Result<Element, CoreError> {
    let mut reader = quick_xml::Reader::from_str(ctx.text);
    reader.config_mut().trim_text(true);
    let mut stack: Vec<Element> = Vec::new();
    let mut root: Option<Element> = None;
    loop {
        let before = reader.buffer_position() as usize;
        let pos = before
            + ctx
                .text
                .get(before..)
                .map_or(0, |r| r.len() - r.trim_start().len());
        let event = reader.read_event().map_err(|e| {
            ctx.err(
                reader.buffer_position() as usize,
                format!("malformed XML: {e}"),
            )
        })?;
        match event {
            Event::Start(e) | Event::Empty(e) if root.is_some() => {
                let _ = e;
                return Err(ctx.err(pos, "content after the root element".into()));
            }
            Event::Start(e) => {
                let name = e.name().as_ref().to_string();
                let attrs = read_attrs(&e, ctx, pos)?;
                if stack.len() > 200 {
                    return Err(ctx.err(pos, "nesting deeper than 200 levels".into()));
                }
                stack.push(Element {
                    name,
                    attrs,
                    children: Vec::new(),
                    pos,
                });
            }
            Event::Empty(e) => {
                let name = e.name().as_ref().to_string();
                let attrs = read_attrs(&e, ctx, pos)?;
                let el = Element {
                    name,
                    attrs,
                    children: Vec::new(),
                    pos,
                };
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::End(_) => {
                let el = stack
                    .pop()
                    .ok_or_else(|| ctx.err(pos, "closing tag without an opening one".into()))?;
                match stack.last_mut() {
                    Some(p) => p.children.push(el),
                    None => root = Some(el),
                }
            }
            Event::Text(t) => {
                // Text is allowed only as a port description inside the node model.
                let inside_port = stack.last().is_some_and(|e| e.name.ends_with("_port"));
                if !inside_port && !t.xml_content(XmlVersion::Implicit1_0).trim().is_empty() {
                    return Err(ctx.err(pos, "unexpected text".into()));
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    if let Some(open) = stack.last() {
        return Err(ctx.err(open.pos, format!("element <{}> is never closed", open.name)));
    }
    root.ok_or_else(|| ctx.err(0, "no root element".into()))
}

/// Reads BT.CPP v4 XML as BT.CPP or Groot2 write it (`main_tree_to_execute` optional, `name`
/// on every node, attributes in any order).
pub fn from_str(
    text: &str,
    library: &NodeLibrary,
    origin: &Origin,
) -> Result<XmlImport, CoreError> {
    let mut ctx = Ctx {
        text,
        origin,
        library,
        warnings: Vec::new(),
    };
    let root = parse_dom(&ctx)?;
    if root.name != "root" {
        return Err(ctx.err(
            root.pos,
            format!("the root element is <{}>, expected <root>", root.name),
        ));
    }
    let attr = |e: &Element, k: &str| e.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
    if let Some(v) = attr(&root, "BTCPP_format")
        && v != "4"
    {
        return Err(ctx.err(
            root.pos,
            format!("BTCPP_format=\"{v}\" is not supported (expected \"4\")"),
        ));
    }
    let main = attr(&root, "main_tree_to_execute");
    let trees: Vec<&Element> = root
        .children
        .iter()
        .filter(|c| c.name == "BehaviorTree")
        .collect();
    for c in &root.children {
        if !matches!(
            c.name.as_str(),
            "BehaviorTree" | "TreeNodesModel" | "include"
        ) {
            return Err(ctx.err(
                c.pos,
                format!("unsupported element <{}> under <root>", c.name),
            ));
        }
    }
    let tree_el = match &main {
        Some(id) => trees
            .iter()
            .find(|t| attr(t, "ID").as_deref() == Some(id))
            .ok_or_else(|| {
                ctx.err(
                    root.pos,
                    format!("main_tree_to_execute names {id:?}, but no <BehaviorTree> has that ID"),
                )
            })?,
        None => trees
            .first()
            .ok_or_else(|| ctx.err(root.pos, "no <BehaviorTree> element".into()))?,
    };
    if tree_el.children.len() != 1 {
        return Err(ctx.err(
            tree_el.pos,
            format!(
                "<BehaviorTree> must have exactly one child, has {}",
                tree_el.children.len()
            ),
        ));
    }
    let node = to_node(&tree_el.children[0], &mut ctx)?;
    let tree = BehaviorTree::new(node).map_err(|e| CoreError::Parse {
        origin: origin.clone(),
        message: e.to_string(),
    })?;
    Ok(XmlImport {
        tree,
        warnings: ctx.warnings,
    })
}

fn to_node(e: &Element, ctx: &mut Ctx<'_>) -> Result<Node, CoreError> {
    let mut attrs: BTreeMap<&str, &str> = BTreeMap::new();
    let mut name = None;
    for (k, v) in &e.attrs {
        if k == "name" {
            name = Some(v.clone());
        } else if RESERVED.contains(&k.as_str()) {
            let (line, _) = line_col(ctx.text, e.pos);
            ctx.warnings.push(format!(
                "line {line}: attribute {k}=\"{v}\" on <{}> is not supported and was not kept",
                e.name
            ));
        } else {
            attrs.insert(k, v);
        }
    }
    // Explicit form: <Action ID="Grasp" .../>, <Condition ID=.../>, <Control ID=.../> ...
    let (tag, explicit) = match e.name.as_str() {
        "Action" | "Condition" | "Control" | "Decorator" => match attrs.remove("ID") {
            Some(id) => (id.to_string(), true),
            None => return Err(ctx.err(e.pos, format!("<{}> without an ID attribute", e.name))),
        },
        other => (other.to_string(), false),
    };
    let _ = explicit;
    let int =
        |ctx: &Ctx<'_>,
         attrs: &mut BTreeMap<&str, &str>,
         key: &str,
         default: Option<i64>|
         -> Result<i64, CoreError> {
            match attrs.remove(key) {
                Some(v) => v.trim().parse::<i64>().map_err(|_| {
                    ctx.err(e.pos, format!("{key}=\"{v}\" on <{tag}> is not an integer"))
                }),
                None => default
                    .ok_or_else(|| ctx.err(e.pos, format!("<{tag}> needs the attribute {key}"))),
            }
        };
    let to_i32 = |ctx: &Ctx<'_>, x: i64, key: &str| {
        i32::try_from(x)
            .map_err(|_| ctx.err(e.pos, format!("{key}=\"{x}\" on <{tag}> is out of range")))
    };
    let kind = match tag.as_str() {
        "ReactiveSequence" => NodeKind::Control(Control::Sequence),
        "ReactiveFallback" => NodeKind::Control(Control::Fallback),
        "Sequence" => NodeKind::Control(Control::SequenceWithMemory),
        "Fallback" => NodeKind::Control(Control::FallbackWithMemory),
        "SequenceWithMemory" | "SequenceStar" => NodeKind::Control(Control::SequenceStar),
        "Parallel" => {
            let s = int(ctx, &mut attrs, "success_count", Some(-1))?;
            let f = int(ctx, &mut attrs, "failure_count", Some(1))?;
            NodeKind::Control(Control::Parallel {
                success_threshold: to_i32(ctx, s, "success_count")?,
                failure_threshold: to_i32(ctx, f, "failure_count")?,
            })
        }
        "Inverter" => NodeKind::Decorator(Decorator::Inverter),
        "ForceSuccess" => NodeKind::Decorator(Decorator::ForceSuccess),
        "ForceFailure" => NodeKind::Decorator(Decorator::ForceFailure),
        "Repeat" => {
            let n = int(ctx, &mut attrs, "num_cycles", None)?;
            NodeKind::Decorator(Decorator::Repeat {
                cycles: to_i32(ctx, n, "num_cycles")?,
            })
        }
        "RetryUntilSuccessful" => {
            let n = int(ctx, &mut attrs, "num_attempts", None)?;
            NodeKind::Decorator(Decorator::RetryUntilSuccessful {
                attempts: to_i32(ctx, n, "num_attempts")?,
            })
        }
        "Timeout" => {
            let ms = int(ctx, &mut attrs, "msec", None)?;
            if ms <= 0
                || ms % i64::from(MSEC_PER_TICK) != 0
                || ms / i64::from(MSEC_PER_TICK) > i64::from(u32::MAX)
            {
                return Err(ctx.err(e.pos, format!("Timeout msec=\"{ms}\" is not a positive multiple of {MSEC_PER_TICK} ms (one tick)")));
            }
            NodeKind::Decorator(Decorator::Timeout {
                ticks: (ms / i64::from(MSEC_PER_TICK)) as u32,
            })
        }
        model => {
            let b = ctx
                .library
                .by_model_id(model)
                .ok_or_else(|| ctx.err(e.pos, format!("unknown node <{model}>: not a BT.CPP node we support nor in the node library")))?;
            let mut params = BTreeMap::new();
            for p in &b.params {
                let value = match attrs.remove(p.name.as_str()) {
                    Some(v) => parse_port(v, &p.ty).map_err(|m| {
                        ctx.err(e.pos, format!("port {}=\"{v}\" of <{model}>: {m}", p.name))
                    })?,
                    None => p.ty.default_value().ok_or_else(|| {
                        ctx.err(e.pos, format!("<{model}> needs the port {}", p.name))
                    })?,
                };
                params.insert(p.name.clone(), value);
            }
            if !e.children.is_empty() {
                return Err(ctx.err(e.pos, format!("leaf <{model}> has child elements")));
            }
            NodeKind::Leaf(Leaf {
                behavior: b.name.clone(),
                kind: b.kind,
                params,
            })
        }
    };
    if let Some((k, v)) = attrs.iter().next() {
        return Err(ctx.err(
            e.pos,
            format!("unknown attribute {k}=\"{v}\" on <{}>", e.name),
        ));
    }
    let children = e
        .children
        .iter()
        .map(|c| to_node(c, ctx))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Node {
        id: NodeId(0),
        kind,
        locked: false,
        name,
        children,
    })
}

fn parse_port(v: &str, ty: &ParamType) -> Result<ParamValue, String> {
    if v.trim_start().starts_with('{') {
        return Err("blackboard references are not supported; give the value".into());
    }
    let num = |s: &str| {
        s.trim()
            .parse::<f64>()
            .map_err(|_| format!("{s:?} is not a number"))
    };
    let nums = |n: usize| -> Result<Vec<f64>, String> {
        let parts: Vec<&str> = v.split(';').collect();
        if parts.len() != n {
            return Err(format!("expected {n} numbers separated by ';'"));
        }
        parts.into_iter().map(num).collect()
    };
    Ok(match ty {
        ParamType::Object { .. } => ParamValue::Object(v.to_string()),
        ParamType::Text { .. } => ParamValue::Text(v.to_string()),
        ParamType::Vec3 { .. } => {
            let x = nums(3)?;
            ParamValue::Vec3([x[0], x[1], x[2]])
        }
        ParamType::Vec2 { .. } => {
            let x = nums(2)?;
            ParamValue::Vec2([x[0], x[1]])
        }
        ParamType::Angle { .. } => ParamValue::Angle(num(v)?),
        ParamType::Float { .. } => ParamValue::Float(num(v)?),
        ParamType::Int { .. } => ParamValue::Int(
            v.trim()
                .parse()
                .map_err(|_| format!("{v:?} is not an integer"))?,
        ),
        ParamType::Bool { .. } => match v.trim() {
            "true" | "1" => ParamValue::Bool(true),
            "false" | "0" => ParamValue::Bool(false),
            _ => return Err(format!("{v:?} is not true or false")),
        },
    })
}

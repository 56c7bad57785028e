//! Reading BT.CPP v4 XML into a tree: quick_xml's reader into a small element tree, then
//! nodes by the mapping of the module doc.

use super::ports::{parse_port, port_key};
use super::subtree::{Defs, subtree_node};
use super::{MSEC_PER_TICK, RESERVED};
use crate::error::{CoreError, Origin};
use crate::library::NodeLibrary;
use crate::text::{clip, clip_to, line_col};
use crate::tree::{
    BehaviorTree, Control, Custom, CustomPort, Decorator, Hook, Leaf, Node, NodeId, NodeKind,
};
use quick_xml::XmlVersion;
use quick_xml::events::{BytesStart, Event};
use std::collections::BTreeMap;

/// A parsed file: the tree and notes about BT.CPP attributes that were not kept.
#[derive(Debug, Clone, PartialEq)]
pub struct XmlImport {
    /// The tree (ids in pre-order).
    pub tree: BehaviorTree,
    /// Reserved attributes that have no equivalent here, with their lines.
    pub warnings: Vec<String>,
}

pub(super) struct Element {
    pub(super) name: String,
    pub(super) attrs: Vec<(String, String)>,
    pub(super) children: Vec<Element>,
    pub(super) pos: usize,
    /// Text inside a `<TreeNodesModel>` port element: the port's description.
    pub(super) text: String,
}

impl Element {
    pub(super) fn attr(&self, key: &str) -> Option<&str> {
        self.attrs
            .iter()
            .find(|(k, _)| k == key)
            .map(|(_, v)| v.as_str())
    }
}

/// The elements BT.CPP itself knows, read by [`to_node`] without the node library (v3's
/// names included).
pub(crate) const BUILT_IN: &[&str] = &[
    "ReactiveSequence",
    "ReactiveFallback",
    "Sequence",
    "Fallback",
    "SequenceWithMemory",
    "SequenceStar",
    "Parallel",
    "IfThenElse",
    "WhileDoElse",
    "ParallelAll",
    "KeepRunningUntilFailure",
    "RunOnce",
    "Inverter",
    "ForceSuccess",
    "ForceFailure",
    "Repeat",
    "RetryUntilSuccessful",
    "RetryUntilSuccesful",
    "Timeout",
    "Script",
    "ScriptCondition",
    "AlwaysSuccess",
    "AlwaysFailure",
    "SubTree",
    "SubTreePlus",
    "ManualSelector",
];

pub(super) struct Ctx<'a> {
    pub(super) text: &'a str,
    pub(super) origin: &'a Origin,
    pub(super) library: &'a NodeLibrary,
    pub(super) warnings: Vec<String>,
    /// The file may be BT.CPP 3's (`BTCPP_format="3"` or none): its names are read too.
    pub(super) v3: bool,
}

impl Ctx<'_> {
    /// Notes that BT.CPP 3's `old` was read as v4's `new`.
    pub(super) fn converted(&mut self, pos: usize, old: &str, new: &str) {
        let (line, _) = line_col(self.text, pos);
        self.warnings.push(format!(
            "line {line}: BT.CPP 3's {old} was read as v4's {new}"
        ));
    }

    pub(super) fn err(&self, pos: usize, message: String) -> CoreError {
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

pub(super) fn parse_dom(ctx: &Ctx<'_>) -> Result<Element, CoreError> {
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
                // The parser's message quotes names from the text, which may be long.
                format!("malformed XML: {}", clip_to(&e.to_string(), 300)),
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
                    text: String::new(),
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
                    text: String::new(),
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
                let content = t.xml_content(XmlVersion::Implicit1_0);
                match stack.last_mut() {
                    Some(port) if port.name.ends_with("_port") => port.text.push_str(&content),
                    _ if content.trim().is_empty() => {}
                    _ => return Err(ctx.err(pos, "unexpected text".into())),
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
/// on every node, attributes in any order), and BT.CPP 3 / Groot1 files (`BTCPP_format="3"`
/// or none): their `RetryUntilSuccesful`, `SequenceStar` and Parallel's
/// `success_threshold`/`failure_threshold` are read as v4's, each conversion named in the
/// warnings.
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
        v3: true,
    };
    let root = parse_dom(&ctx)?;
    if root.name != "root" {
        return Err(ctx.err(
            root.pos,
            format!("the root element is <{}>, expected <root>", root.name),
        ));
    }
    let attr = |e: &Element, k: &str| e.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.clone());
    match attr(&root, "BTCPP_format").as_deref() {
        None | Some("3") => {}
        Some("4") => ctx.v3 = false,
        Some(v) => {
            return Err(ctx.err(
                root.pos,
                format!(
                    "BTCPP_format=\"{}\" is not supported (expected \"4\" or \"3\")",
                    clip(v)
                ),
            ));
        }
    }
    let main = attr(&root, "main_tree_to_execute");
    let trees: Vec<&Element> = root
        .children
        .iter()
        .filter(|c| c.name == "BehaviorTree")
        .collect();
    for c in &root.children {
        if c.name == "include" {
            // It used to be skipped, so the tree it names silently went missing.
            return Err(ctx.err(
                c.pos,
                "<include> is not supported: put the included trees into this file".into(),
            ));
        }
        if !matches!(c.name.as_str(), "BehaviorTree" | "TreeNodesModel") {
            return Err(ctx.err(
                c.pos,
                format!("unsupported element <{}> under <root>", clip(&c.name)),
            ));
        }
    }
    for (k, t) in trees.iter().enumerate() {
        let id = attr(t, "ID");
        // BT.CPP's XML with metadata (a log's, Groot2's monitor's) has one tree per SubTree
        // instance, each with its `_fullpath`; they are the same tree, the first is read.
        let instance = |u: &Element| attr(u, "_fullpath").is_some();
        if trees[..k]
            .iter()
            .any(|u| attr(u, "ID") == id && !(instance(u) && instance(t)))
        {
            return Err(ctx.err(
                t.pos,
                format!(
                    "a second <BehaviorTree> with ID {:?}",
                    clip(id.as_deref().unwrap_or(""))
                ),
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
    let mut defs = Defs {
        trees: trees
            .iter()
            .map(|t| (attr(t, "ID").unwrap_or_default(), *t))
            .collect(),
        stack: vec![attr(tree_el, "ID").unwrap_or_default()],
    };
    let node = to_node(&tree_el.children[0], &mut ctx, &mut defs)?;
    let mut tree = BehaviorTree::new(node).map_err(|e| CoreError::Parse {
        origin: origin.clone(),
        message: e.to_string(),
    })?;
    tree.set_id(attr(tree_el, "ID").as_deref().filter(|id| !id.is_empty()));
    Ok(XmlImport {
        tree,
        warnings: ctx.warnings,
    })
}

pub(super) fn to_node(
    e: &Element,
    ctx: &mut Ctx<'_>,
    defs: &mut Defs<'_>,
) -> Result<Node, CoreError> {
    if matches!(e.name.as_str(), "SubTree" | "SubTreePlus") {
        return subtree_node(e, ctx, defs);
    }
    let mut attrs: BTreeMap<&str, &str> = BTreeMap::new();
    let mut name = None;
    let mut hooks = BTreeMap::new();
    let mut metadata = false;
    for (k, v) in &e.attrs {
        if k == "name" {
            name = Some(v.clone()).filter(|n| !(metadata && *n == e.name));
        } else if let Some(hook) = Hook::from_attribute(k) {
            hooks.insert(hook, v.clone());
        } else if k == "_uid" {
            // BT.CPP's metadata (a log's tree) names every node, by its ID when it had no
            // name of its own: such a name is dropped again.
            if name.as_deref() == Some(e.name.as_str()) {
                name = None;
            }
            metadata = true;
        } else if RESERVED.contains(&k.as_str()) {
            let (line, _) = line_col(ctx.text, e.pos);
            ctx.warnings.push(format!(
                "line {line}: attribute {k}=\"{}\" on <{}> is not supported and was not kept",
                clip(v),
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
    let tag = match tag.as_str() {
        "RetryUntilSuccesful" if ctx.v3 => {
            ctx.converted(e.pos, "<RetryUntilSuccesful>", "<RetryUntilSuccessful>");
            "RetryUntilSuccessful".to_string()
        }
        "SequenceStar" => {
            ctx.converted(e.pos, "<SequenceStar>", "<SequenceWithMemory>");
            "SequenceWithMemory".to_string()
        }
        _ => tag,
    };
    if tag == "Parallel" && ctx.v3 {
        for (old, new) in [
            ("success_threshold", "success_count"),
            ("failure_threshold", "failure_count"),
        ] {
            if !attrs.contains_key(new)
                && let Some(v) = attrs.remove(old)
            {
                attrs.insert(new, v);
                ctx.converted(e.pos, &format!("Parallel {old}"), new);
            }
        }
    }
    let int = |ctx: &Ctx<'_>,
               attrs: &mut BTreeMap<&str, &str>,
               key: &str,
               default: Option<i64>|
     -> Result<i64, CoreError> {
        match attrs.remove(key) {
            Some(v) => v.trim().parse::<i64>().map_err(|_| {
                ctx.err(
                    e.pos,
                    format!("{key}=\"{}\" on <{tag}> is not an integer", clip(v)),
                )
            }),
            None => {
                default.ok_or_else(|| ctx.err(e.pos, format!("<{tag}> needs the attribute {key}")))
            }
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
        "SequenceWithMemory" => NodeKind::Control(Control::SequenceStar),
        "ManualSelector" => {
            return Err(ctx.err(
                e.pos,
                "<ManualSelector> waits for a person to choose a child in a terminal; betr \
                 cannot run it: use a Switch over a blackboard entry instead"
                    .into(),
            ));
        }
        "Parallel" => {
            let s = int(ctx, &mut attrs, "success_count", Some(-1))?;
            let f = int(ctx, &mut attrs, "failure_count", Some(1))?;
            NodeKind::Control(Control::Parallel {
                success_threshold: to_i32(ctx, s, "success_count")?,
                failure_threshold: to_i32(ctx, f, "failure_count")?,
            })
        }
        "IfThenElse" => NodeKind::Control(Control::IfThenElse),
        "WhileDoElse" => NodeKind::Control(Control::WhileDoElse),
        "ParallelAll" => {
            let n = int(ctx, &mut attrs, "max_failures", Some(1))?;
            NodeKind::Control(Control::ParallelAll {
                max_failures: to_i32(ctx, n, "max_failures")?,
            })
        }
        "KeepRunningUntilFailure" => NodeKind::Decorator(Decorator::KeepRunningUntilFailure),
        "RunOnce" => {
            let then_skip = match attrs.remove("then_skip").map(str::trim) {
                None => true,
                Some(v) if let Some(b) = super::btcpp_bool(v) => b,
                Some(v) => {
                    return Err(ctx.err(
                        e.pos,
                        format!(
                            "then_skip=\"{}\" on <RunOnce> is not true or false",
                            clip(v)
                        ),
                    ));
                }
            };
            NodeKind::Decorator(Decorator::RunOnce { then_skip })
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
        model => match ctx.library.by_model_id(model) {
            None => custom_kind(e, model, &mut attrs, ctx)?,
            Some(b) => {
                let mut params = BTreeMap::new();
                let mut bindings = BTreeMap::new();
                for p in &b.params {
                    if let Some(key) = attrs
                        .get(p.name.as_str())
                        .and_then(|v| port_key(v, &p.name))
                    {
                        attrs.remove(p.name.as_str());
                        bindings.insert(p.name.clone(), key);
                        continue;
                    }
                    let value = match attrs.remove(p.name.as_str()) {
                        // A foreign node's port left out stays out (BT.CPP fills its default).
                        None if b.foreign => continue,
                        Some(v) => parse_port(v, &p.ty).map_err(|m| {
                            ctx.err(
                                e.pos,
                                format!("port {}=\"{}\" of <{model}>: {m}", p.name, clip(v)),
                            )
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
                    bindings,
                })
            }
        },
    };
    if let Some((k, v)) = attrs.iter().next() {
        return Err(ctx.err(
            e.pos,
            format!("unknown attribute {k}=\"{}\" on <{}>", clip(v), e.name),
        ));
    }
    let children = e
        .children
        .iter()
        .map(|c| to_node(c, ctx, defs))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Node {
        id: NodeId(0),
        kind,
        locked: false,
        name,
        hooks,
        layout: Some(e.attrs.iter().map(|(k, _)| k.clone()).collect()),
        children,
    })
}

/// A control or decorator the library declares only by its model ID ([`Custom`]), its
/// attributes kept in the author's order; `attrs` is left empty.
fn custom_kind(
    e: &Element,
    model: &str,
    attrs: &mut BTreeMap<&str, &str>,
    ctx: &Ctx<'_>,
) -> Result<NodeKind, CoreError> {
    let spec = ctx.library.custom_node(model).ok_or_else(|| {
        ctx.err(
            e.pos,
            format!(
                "unknown node <{model}>: not a BT.CPP node we support nor in the node \
                         library (convert --infer adds the file's own nodes)"
            ),
        )
    })?;
    let ports = e
        .attrs
        .iter()
        .filter(|(k, _)| attrs.contains_key(k.as_str()))
        .map(|(k, v)| CustomPort {
            name: k.clone(),
            value: v.clone(),
        })
        .collect();
    attrs.clear();
    Ok(NodeKind::Custom(Custom {
        model_id: model.to_string(),
        category: spec.category,
        ports,
    }))
}

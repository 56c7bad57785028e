//! Writing a tree as BT.CPP v4 XML through quick_xml's writer, which indents and escapes.

use super::{MSEC_PER_TICK, XmlOptions, value_text};
use crate::library::{NodeLibrary, ParamType};
use crate::tree::{BehaviorTree, Control, Decorator, LeafKind, Node, NodeId, NodeKind};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, BytesText, Event};
use std::collections::BTreeMap;
use std::io;

fn element_name(kind: &NodeKind, library: &NodeLibrary) -> String {
    match kind {
        NodeKind::Control(c) => match c {
            Control::Sequence => "ReactiveSequence",
            Control::Fallback => "ReactiveFallback",
            Control::SequenceWithMemory => "Sequence",
            Control::FallbackWithMemory => "Fallback",
            Control::SequenceStar => "SequenceWithMemory",
            Control::Parallel { .. } => "Parallel",
            Control::IfThenElse => "IfThenElse",
            Control::WhileDoElse => "WhileDoElse",
            Control::ParallelAll { .. } => "ParallelAll",
        }
        .to_string(),
        NodeKind::Decorator(d) => match d {
            Decorator::Inverter => "Inverter",
            Decorator::ForceSuccess => "ForceSuccess",
            Decorator::ForceFailure => "ForceFailure",
            Decorator::Repeat { .. } => "Repeat",
            Decorator::RetryUntilSuccessful { .. } => "RetryUntilSuccessful",
            Decorator::Timeout { .. } => "Timeout",
            Decorator::KeepRunningUntilFailure => "KeepRunningUntilFailure",
            Decorator::RunOnce { .. } => "RunOnce",
        }
        .to_string(),
        NodeKind::Leaf(l) => library
            .get(&l.behavior)
            .map_or_else(|| l.behavior.clone(), |b| b.model_id.clone()),
        NodeKind::Custom(c) => c.model_id.clone(),
        NodeKind::SubTree(_) => "SubTree".into(),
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
        NodeKind::Control(Control::ParallelAll { max_failures }) => {
            a.push(("max_failures".into(), max_failures.to_string()))
        }
        NodeKind::Decorator(Decorator::RunOnce { then_skip }) => {
            a.push(("then_skip".into(), then_skip.to_string()))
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
        // BT.CPP's own script leaves keep their code even without ports: it is their node.
        NodeKind::Leaf(l) if opts.ports || crate::library::builtin::is_builtin(&l.behavior) => {
            // Library order, so that the output does not depend on map order.
            if let Some(b) = library.get(&l.behavior) {
                for p in &b.params {
                    if let Some(key) = l.bindings.get(&p.name) {
                        a.push((p.name.clone(), format!("{{{key}}}")));
                    } else if let Some(v) = l.params.get(&p.name) {
                        a.push((p.name.clone(), value_text(v)));
                    }
                }
            }
        }
        // BT.CPP's own Switch and Precondition keep their ports too.
        NodeKind::Custom(c)
            if opts.ports
                || crate::library::builtin::builtin_custom()
                    .iter()
                    .any(|b| b.model_id == c.model_id) =>
        {
            a.extend(c.ports.iter().map(|p| (p.name.clone(), p.value.clone())))
        }
        _ => {}
    }
    for (hook, code) in n.hooks() {
        a.push((hook.attribute().to_string(), code.clone()));
    }
    a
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
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    // Writing into a Vec<u8> cannot fail.
    let _ = write_document(&mut w, tree, library, opts);
    let mut out = String::from_utf8_lossy(&w.into_inner()).into_owned();
    out.push('\n');
    out
}

/// Each SubTree instance of `tree` with the path BT.CPP names its blackboard by (the
/// `_fullpath` [`XmlOptions::uids`] writes: the instance's name, or `ID::UID`, after its
/// parents' paths), in pre-order.
pub fn instance_paths(tree: &BehaviorTree, opts: &XmlOptions) -> Vec<(NodeId, String)> {
    let main = tree.id().unwrap_or(&opts.tree_id);
    let tags = Tags::of(tree.root(), subtree_ids(tree.root(), main).0);
    tags.instances
        .iter()
        .map(|(path, n)| (n.id(), path.clone()))
        .collect()
}

/// Each node's full path as BT.CPP names it (`TreeNode::fullPath`, what its SQLite logger
/// stores), in pre-order: the enclosing SubTree instance's path and `/`, then the node's
/// name, followed by `::UID` when the name is its registration ID or it has none.
pub fn node_paths(tree: &BehaviorTree, library: &NodeLibrary, opts: &XmlOptions) -> Vec<String> {
    fn walk(n: &Node, prefix: &str, tags: &Tags<'_>, library: &NodeLibrary, out: &mut Vec<String>) {
        let type_id = match n.kind() {
            NodeKind::SubTree(s) => tags.written.get(&n.id()).unwrap_or(&s.id).clone(),
            kind => element_name(kind, library),
        };
        let instance = n.name().unwrap_or(&type_id);
        let mut path = format!("{prefix}{instance}");
        if instance == type_id {
            path = format!("{path}::{}", out.len() + 1);
        }
        out.push(path);
        let inner = tags
            .paths
            .get(&n.id())
            .map_or_else(|| prefix.to_string(), |p| format!("{p}/"));
        for c in n.children() {
            walk(c, &inner, tags, library, out);
        }
    }
    let main = tree.id().unwrap_or(&opts.tree_id);
    let tags = Tags::of(tree.root(), subtree_ids(tree.root(), main).0);
    let mut out = Vec::new();
    walk(tree.root(), "", &tags, library, &mut out);
    out
}

type Xml = Writer<Vec<u8>>;

fn write_document(
    w: &mut Xml,
    tree: &BehaviorTree,
    library: &NodeLibrary,
    opts: &XmlOptions,
) -> io::Result<()> {
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
    let mut root = BytesStart::new("root");
    root.push_attribute(("BTCPP_format", "4"));
    let main = tree.id().unwrap_or(&opts.tree_id);
    root.push_attribute(("main_tree_to_execute", main));
    w.write_event(Event::Start(root))?;
    if opts.uids {
        let tags = Tags::of(tree.root(), subtree_ids(tree.root(), main).0);
        for (id, path, root) in std::iter::once((main, "", tree.root())).chain(
            tags.instances.iter().map(|(path, n)| {
                let id = tags.written.get(&n.id()).map_or(main, String::as_str);
                (id, path.as_str(), n.children().first().unwrap_or(*n))
            }),
        ) {
            let mut bt = BytesStart::new("BehaviorTree");
            bt.push_attribute(("ID", id));
            bt.push_attribute(("_fullpath", path));
            w.write_event(Event::Start(bt))?;
            write_node(w, root, library, opts, &Ids::Tagged(&tags))?;
            w.write_event(Event::End(BytesEnd::new("BehaviorTree")))?;
        }
    } else {
        let (ids, trees) = subtree_ids(tree.root(), main);
        for (id, root) in std::iter::once((main.to_string(), tree.root())).chain(trees) {
            let mut bt = BytesStart::new("BehaviorTree");
            bt.push_attribute(("ID", id.as_str()));
            w.write_event(Event::Start(bt))?;
            write_node(w, root, library, opts, &Ids::Written(&ids))?;
            w.write_event(Event::End(BytesEnd::new("BehaviorTree")))?;
        }
    }
    if opts.model {
        write_model(w, library, opts)?;
    }
    w.write_event(Event::End(BytesEnd::new("root")))
}

/// The ID each SubTree node is written with, and the trees they name in order of first
/// use (the main tree's ID excluded). Instances of one ID whose trees differ (one was
/// edited) are written as separate trees, `ID_2`, `ID_3`, ...
fn subtree_ids<'a>(
    root: &'a Node,
    main: &str,
) -> (BTreeMap<NodeId, String>, Vec<(String, &'a Node)>) {
    let mut ids = BTreeMap::new();
    let mut trees: Vec<(String, &Node)> = Vec::new();
    for n in root.preorder() {
        let (NodeKind::SubTree(t), [child]) = (n.kind(), n.children()) else {
            continue;
        };
        let id = match trees
            .iter()
            .find(|(id, r)| renamed_from(id, &t.id) && r.same_structure(child))
        {
            Some((id, _)) => id.clone(),
            None => {
                let mut id = t.id.clone();
                let mut k = 1;
                while id == main || trees.iter().any(|(u, _)| *u == id) {
                    k += 1;
                    id = format!("{}_{k}", t.id);
                }
                trees.push((id.clone(), child));
                id
            }
        };
        ids.insert(n.id(), id);
    }
    (ids, trees)
}

/// How SubTree nodes are written: with the IDs of the trees written once each, or (for
/// loggers) with their UIDs and instance paths.
enum Ids<'a> {
    Written(&'a BTreeMap<NodeId, String>),
    Tagged(&'a Tags<'a>),
}

/// Every node's BT.CPP UID and every SubTree instance's path (`ID::uid`, or its `name`,
/// after its parent instance's path and `/`), instances in pre-order.
struct Tags<'a> {
    /// The ID each SubTree instance is written with (`subtree_ids`).
    written: BTreeMap<NodeId, String>,
    uids: BTreeMap<NodeId, usize>,
    paths: BTreeMap<NodeId, String>,
    instances: Vec<(String, &'a Node)>,
}

impl<'a> Tags<'a> {
    fn of(root: &'a Node, written: BTreeMap<NodeId, String>) -> Tags<'a> {
        let mut t = Tags {
            written,
            uids: BTreeMap::new(),
            paths: BTreeMap::new(),
            instances: Vec::new(),
        };
        t.walk(root, "");
        t
    }

    fn walk(&mut self, n: &'a Node, prefix: &str) {
        self.uids.insert(n.id(), self.uids.len() + 1);
        let mut prefix = prefix.to_string();
        if let NodeKind::SubTree(s) = n.kind() {
            let id = self.written.get(&n.id()).unwrap_or(&s.id);
            let own = match n.name() {
                Some(name) => name.to_string(),
                None => format!("{id}::{}", self.uids.len()),
            };
            let path = if prefix.is_empty() {
                own
            } else {
                format!("{prefix}/{own}")
            };
            self.paths.insert(n.id(), path.clone());
            self.instances.push((path.clone(), n));
            prefix = path;
        }
        for c in n.children() {
            self.walk(c, &prefix);
        }
    }
}

/// `attrs` in the order of the element the node was read from (attributes it did not
/// have after those, in their own order), so a file's author's order survives.
fn in_layout(n: &Node, mut attrs: Vec<(String, String)>) -> Vec<(String, String)> {
    if let Some(order) = &n.layout {
        attrs.sort_by_key(|(k, _)| order.iter().position(|o| o == k).unwrap_or(usize::MAX));
    }
    attrs
}

/// Whether `id` is `base` or one of its renamings `base_2`, `base_3`, ...
fn renamed_from(id: &str, base: &str) -> bool {
    id == base
        || id
            .strip_prefix(base)
            .and_then(|r| r.strip_prefix('_'))
            .is_some_and(|k| k.parse::<u32>().is_ok())
}

fn write_node(
    w: &mut Xml,
    n: &Node,
    library: &NodeLibrary,
    opts: &XmlOptions,
    ids: &Ids<'_>,
) -> io::Result<()> {
    let name = element_name(n.kind(), library);
    let mut start = BytesStart::new(name.as_str());
    let uid = match ids {
        Ids::Tagged(tags) => tags
            .uids
            .get(&n.id())
            .map(|u| ("_uid".to_string(), u.to_string())),
        Ids::Written(_) => None,
    };
    if let NodeKind::SubTree(t) = n.kind() {
        let mut a = vec![("ID".to_string(), t.id.clone())];
        match ids {
            Ids::Written(written) => {
                a[0].1 = written.get(&n.id()).unwrap_or(&t.id).clone();
                a.extend(n.name().map(|name| ("name".to_string(), name.to_string())));
            }
            Ids::Tagged(tags) => {
                a[0].1 = tags.written.get(&n.id()).unwrap_or(&t.id).clone();
                let path = tags.paths.get(&n.id()).cloned().unwrap_or_default();
                a.push(("_fullpath".to_string(), path));
            }
        }
        a.extend(uid);
        a.extend(t.ports.iter().map(|p| (p.name.clone(), p.value.clone())));
        if t.autoremap {
            a.push(("_autoremap".into(), "true".into()));
        }
        a.extend(
            n.hooks()
                .iter()
                .map(|(h, c)| (h.attribute().to_string(), c.clone())),
        );
        for (k, v) in in_layout(n, a) {
            start.push_attribute((k.as_str(), v.as_str()));
        }
        return w.write_event(Event::Empty(start));
    }
    let mut attrs = in_layout(n, attributes(n, library, opts));
    if let Some(uid) = uid {
        if n.name().is_none() {
            attrs.insert(0, ("name".to_string(), name.clone()));
        }
        attrs.insert(1, uid);
    }
    for (k, v) in attrs {
        start.push_attribute((k.as_str(), v.as_str()));
    }
    if n.children().is_empty() {
        return w.write_event(Event::Empty(start));
    }
    w.write_event(Event::Start(start))?;
    for c in n.children() {
        write_node(w, c, library, opts, ids)?;
    }
    w.write_event(Event::End(BytesEnd::new(name.as_str())))
}

fn write_model(w: &mut Xml, library: &NodeLibrary, opts: &XmlOptions) -> io::Result<()> {
    w.write_event(Event::Start(BytesStart::new("TreeNodesModel")))?;
    for b in library.behaviors() {
        let tag = if b.kind == LeafKind::Condition {
            "Condition"
        } else {
            "Action"
        };
        let mut el = BytesStart::new(tag);
        el.push_attribute(("ID", b.model_id.as_str()));
        if !opts.ports || b.params.is_empty() {
            w.write_event(Event::Empty(el))?;
            continue;
        }
        w.write_event(Event::Start(el))?;
        write_ports(w, &b.params)?;
        w.write_event(Event::End(BytesEnd::new(tag)))?;
    }
    for c in library.custom() {
        let tag = c.category.element();
        let mut el = BytesStart::new(tag);
        el.push_attribute(("ID", c.model_id.as_str()));
        if !opts.ports || c.ports.is_empty() {
            w.write_event(Event::Empty(el))?;
            continue;
        }
        w.write_event(Event::Start(el))?;
        write_ports(w, &c.ports)?;
        w.write_event(Event::End(BytesEnd::new(tag)))?;
    }
    w.write_event(Event::End(BytesEnd::new("TreeNodesModel")))
}

fn write_ports(w: &mut Xml, ports: &[crate::library::ParamSpec]) -> io::Result<()> {
    for p in ports {
        let tag = p.direction.element();
        let mut port = BytesStart::new(tag);
        port.push_attribute(("name", p.name.as_str()));
        port.push_attribute(("type", port_type(&p.ty)));
        if let Some(v) = p.ty.default_value() {
            port.push_attribute(("default", value_text(&v).as_str()));
        }
        w.write_event(Event::Start(port))?;
        w.write_event(Event::Text(BytesText::new(&p.description)))?;
        w.write_event(Event::End(BytesEnd::new(tag)))?;
    }
    Ok(())
}

//! Reading `<SubTree ID="...">`: the named `<BehaviorTree>` of the same file, inlined
//! below a SubTree node; a tree that reaches itself again is refused with the chain of
//! IDs. BT.CPP 3's `SubTreePlus`, `__autoremap` and `__shared_blackboard` are read as v4's
//! `SubTree` and `_autoremap`, each conversion a warning.

use super::read::{Ctx, Element, to_node};
use crate::error::CoreError;
use crate::text::clip;
use crate::tree::{CustomPort, Hook, Node, SubTree};

/// The file's trees by ID, and the chain of trees being read (for recursion).
pub(super) struct Defs<'e> {
    pub(super) trees: Vec<(String, &'e Element)>,
    pub(super) stack: Vec<String>,
}

/// The SubTree node `e` with the tree it names inlined as its child.
pub(super) fn subtree_node(
    e: &Element,
    ctx: &mut Ctx<'_>,
    defs: &mut Defs<'_>,
) -> Result<Node, CoreError> {
    if e.name == "SubTreePlus" {
        ctx.converted(e.pos, "<SubTreePlus>", "<SubTree>");
    }
    if !e.children.is_empty() {
        return Err(ctx.err(
            e.pos,
            "<SubTree> has child elements: its tree is named by ID".into(),
        ));
    }
    let mut t = SubTree {
        id: String::new(),
        ports: Vec::new(),
        autoremap: false,
    };
    let mut name = None;
    let mut path = None;
    let mut hooks = std::collections::BTreeMap::new();
    for (k, v) in &e.attrs {
        let flag = |ctx: &Ctx<'_>| match v.trim() {
            "true" | "1" => Ok(true),
            "false" | "0" => Ok(false),
            _ => Err(ctx.err(
                e.pos,
                format!("{k}=\"{}\" on <SubTree> is not true or false", clip(v)),
            )),
        };
        match k.as_str() {
            "ID" => t.id = v.clone(),
            "name" => name = Some(v.clone()),
            "_autoremap" => t.autoremap = flag(ctx)?,
            // BT.CPP's metadata (a log's tree): where it stands, not what it does; its
            // name, if it had one, ends its path.
            "_uid" => {}
            "_fullpath" => path = Some(v.as_str()),
            "__autoremap" | "__shared_blackboard" => {
                ctx.converted(e.pos, k, "_autoremap");
                t.autoremap = flag(ctx)?;
            }
            _ if Hook::from_attribute(k).is_some() => {
                if let Some(h) = Hook::from_attribute(k) {
                    hooks.insert(h, v.clone());
                }
            }
            _ if k.starts_with('_') => {
                return Err(ctx.err(
                    e.pos,
                    format!(
                        "attribute {k}=\"{}\" on <SubTree> is not supported",
                        clip(v)
                    ),
                ));
            }
            _ => t.ports.push(CustomPort {
                name: k.clone(),
                value: v.clone(),
            }),
        }
    }
    if t.id.is_empty() {
        return Err(ctx.err(e.pos, "<SubTree> without an ID attribute".into()));
    }
    // BT.CPP's path of an unnamed instance ends in `ID::UID`.
    if let Some(own) = path
        .and_then(|p| p.rsplit('/').next())
        .filter(|_| name.is_none())
    {
        let unnamed = own
            .strip_prefix(t.id.as_str())
            .and_then(|r| r.strip_prefix("::"))
            .is_some_and(|uid| uid.chars().all(|c| c.is_ascii_digit()));
        if !unnamed && !own.is_empty() {
            name = Some(own.to_string());
        }
    }
    if defs.stack.contains(&t.id) {
        let chain = [defs.stack.as_slice(), &[t.id.clone()]]
            .concat()
            .join(" -> ");
        return Err(ctx.err(e.pos, format!("SubTree {} is recursive: {chain}", t.id)));
    }
    let Some(def) = defs
        .trees
        .iter()
        .find(|(id, _)| *id == t.id)
        .map(|(_, d)| *d)
    else {
        let known: Vec<&str> = defs.trees.iter().map(|(id, _)| id.as_str()).collect();
        return Err(ctx.err(
            e.pos,
            format!(
                "SubTree {:?} names no <BehaviorTree> of the file ({})",
                clip(&t.id),
                known.join(", ")
            ),
        ));
    };
    let [root] = def.children.as_slice() else {
        return Err(ctx.err(
            def.pos,
            format!("<BehaviorTree ID={:?}> must have exactly one child", t.id),
        ));
    };
    defs.stack.push(t.id.clone());
    let child = to_node(root, ctx, defs);
    defs.stack.pop();
    let mut node = Node::subtree(t, child?);
    node.name = name;
    node.hooks = hooks;
    node.layout = Some(e.attrs.iter().map(|(k, _)| k.clone()).collect());
    Ok(node)
}

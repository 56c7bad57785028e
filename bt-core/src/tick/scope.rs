//! The blackboard scopes of SubTrees. The executor keeps one [`Blackboard`]; each SubTree
//! instance is a scope over it that decides where the entries its nodes name live, as
//! BT.CPP 4's subtree blackboards do: a port mapped to a parent's entry (`msg="{text}"`)
//! is that entry (`{@key}`: the root's), with `_autoremap` every other name not starting
//! with `_` is the parent's of the same name, and the rest are the instance's own,
//! stored as `<ID>#<node id>/<name>` (what a dry run prints). A port given a literal is an
//! own entry holding that text from the start, even under `_autoremap` (as in BT.CPP).

use crate::blackboard::{Blackboard, Value};
use crate::tree::{Node, SubTree};
use std::collections::BTreeMap;

/// One SubTree instance's scope; scope 0 is the root tree's.
#[derive(Debug)]
pub(super) struct Scope {
    parent: u32,
    remap: BTreeMap<String, String>,
    literals: Vec<(String, String)>,
    autoremap: bool,
    prefix: String,
}

impl Scope {
    /// The root tree's scope.
    pub(super) fn root() -> Scope {
        Scope {
            parent: 0,
            remap: BTreeMap::new(),
            literals: Vec::new(),
            autoremap: false,
            prefix: String::new(),
        }
    }

    /// The scope of SubTree node `n` (`t`) inside scope `parent`.
    pub(super) fn of(n: &Node, t: &SubTree, parent: u32) -> Scope {
        let mut s = Scope {
            parent,
            prefix: prefix(t, n),
            autoremap: t.autoremap,
            ..Scope::root()
        };
        for p in &t.ports {
            match braced(&p.value) {
                Some("=") => {
                    s.remap.insert(p.name.clone(), p.name.clone());
                }
                Some(key) => {
                    s.remap.insert(p.name.clone(), key.to_string());
                }
                None => s.literals.push((p.name.clone(), p.value.clone())),
            }
        }
        s
    }
}

/// Where the own entries of SubTree instance `n` are stored: their names after this
/// prefix on the executor's one blackboard (`None` when `n` is not a SubTree).
pub fn instance_prefix(n: &Node) -> Option<String> {
    match n.kind() {
        crate::tree::NodeKind::SubTree(t) => Some(prefix(t, n)),
        _ => None,
    }
}

fn prefix(t: &SubTree, n: &Node) -> String {
    format!("{}#{}/", t.id, n.id().0)
}

/// The key of a port text written `{key}`, `None` for a literal.
pub(super) fn braced(text: &str) -> Option<&str> {
    text.trim()
        .strip_prefix('{')
        .and_then(|r| r.strip_suffix('}'))
}

/// Where entry `key`, named by a node of scope `scope`, is stored.
pub(super) fn stored_key(scopes: &[Scope], mut scope: u32, key: &str) -> String {
    let mut key = key.to_string();
    loop {
        if let Some(root) = key.strip_prefix('@') {
            return root.to_string();
        }
        let Some(s) = scopes.get(scope as usize).filter(|_| scope != 0) else {
            return key;
        };
        // A literal port is the instance's own entry (BT.CPP sets it with autoremapping
        // off), found before any remapping.
        let literal = s.literals.iter().any(|(name, _)| *name == key);
        if let Some(outer) = s.remap.get(&key).filter(|_| !literal) {
            key = outer.clone();
        } else if literal || !s.autoremap || key.starts_with('_') {
            return format!("{}{key}", s.prefix);
        }
        scope = s.parent;
    }
}

/// Where entry `key` of scope `scope` is stored if it is the scope's own (BT.CPP's
/// `unset` touches only its own storage): `None` for a remapped or autoremapped one.
pub(super) fn own_key(scopes: &[Scope], scope: u32, key: &str) -> Option<String> {
    if key.starts_with('@') {
        return None;
    }
    let Some(s) = scopes.get(scope as usize).filter(|_| scope != 0) else {
        return Some(key.to_string());
    };
    let literal = s.literals.iter().any(|(name, _)| name == key);
    let mapped = s.remap.contains_key(key) || (s.autoremap && !key.starts_with('_'));
    (literal || !mapped).then(|| format!("{}{key}", s.prefix))
}

/// Sets every scope's literal ports, as BT.CPP does when it creates the tree.
pub(super) fn set_literals(scopes: &[Scope], bb: &mut Blackboard) {
    for s in scopes {
        for (name, text) in &s.literals {
            bb.set(&format!("{}{name}", s.prefix), Value::Str(text.clone()));
        }
    }
}

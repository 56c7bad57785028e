//! JSON: the natural serde form with a version field. Unknown fields are errors with the
//! path to the field.

use crate::error::{CoreError, Origin};
use crate::tree::{
    BehaviorTree, Control, Custom, Decorator, Hook, Leaf, Node, NodeId, NodeKind, SubTree,
};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Version of the tree JSON format.
pub const TREE_VERSION: u32 = 1;

/// A behaviour tree in the JSON tree format.
#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct TreeJson {
    version: u32,
    /// The tree's own ID (a BT.CPP file's `<BehaviorTree ID>`), if it has one.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    id: Option<String>,
    root: NodeJson,
}

/// One node of a tree; exactly one of `control`, `decorator`, `leaf`, `custom` or
/// `subtree` is given.
#[derive(Serialize, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
#[schemars(rename = "Node")]
struct NodeJson {
    id: u32,
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    locked: bool,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    name: Option<String>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    control: Option<Control>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    decorator: Option<Decorator>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    leaf: Option<Leaf>,
    /// A control or decorator of the robot's own, by its BT.CPP model ID.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    custom: Option<Custom>,
    /// A SubTree instance; its one child is the tree it names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    subtree: Option<SubTree>,
    /// Pre- and post-condition scripts by BT.CPP attribute (`"_skipIf": "x > 2"`).
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    conditions: BTreeMap<Hook, String>,
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    children: Vec<NodeJson>,
}

fn to_json(n: &Node) -> NodeJson {
    let (mut control, mut decorator, mut leaf, mut custom, mut subtree) =
        (None, None, None, None, None);
    match n.kind() {
        NodeKind::Control(c) => control = Some(*c),
        NodeKind::Decorator(d) => decorator = Some(*d),
        NodeKind::Leaf(l) => leaf = Some(l.clone()),
        NodeKind::Custom(c) => custom = Some(c.clone()),
        NodeKind::SubTree(t) => subtree = Some(t.clone()),
    }
    NodeJson {
        id: n.id().0,
        locked: n.is_locked(),
        name: n.name().map(str::to_string),
        control,
        decorator,
        leaf,
        custom,
        subtree,
        conditions: n.hooks().clone(),
        children: n.children().iter().map(to_json).collect(),
    }
}

fn from_json(j: NodeJson, path: &str) -> Result<Node, CoreError> {
    let kind = match (j.control, j.decorator, j.leaf, j.custom, j.subtree) {
        (Some(c), None, None, None, None) => NodeKind::Control(c),
        (None, Some(d), None, None, None) => NodeKind::Decorator(d),
        (None, None, Some(l), None, None) => NodeKind::Leaf(l),
        (None, None, None, Some(c), None) => NodeKind::Custom(c),
        (None, None, None, None, Some(t)) => NodeKind::SubTree(t),
        _ => {
            return Err(CoreError::Invalid {
                path: path.to_string(),
                message: format!(
                    "node {} needs exactly one of \"control\", \"decorator\", \"leaf\", \"custom\", \"subtree\"",
                    j.id
                ),
            });
        }
    };
    let children = j
        .children
        .into_iter()
        .enumerate()
        .map(|(i, c)| from_json(c, &format!("{path}.children[{i}]")))
        .collect::<Result<_, _>>()?;
    Ok(Node {
        id: NodeId(j.id),
        kind,
        locked: j.locked,
        name: j.name,
        hooks: j.conditions,
        layout: None,
        children,
    })
}

/// The tree as pretty JSON.
pub fn to_string(tree: &BehaviorTree) -> String {
    let j = TreeJson {
        version: TREE_VERSION,
        id: tree.id().map(str::to_string),
        root: to_json(tree.root()),
    };
    serde_json::to_string_pretty(&j).unwrap_or_default() + "\n"
}

/// Reads a tree from JSON (structure checked; validate against a library separately).
pub fn from_str(text: &str, origin: &Origin) -> Result<BehaviorTree, CoreError> {
    let j: TreeJson = crate::text::json_from_str(text, origin)?;
    if j.version != TREE_VERSION {
        return Err(CoreError::Parse {
            origin: origin.clone(),
            message: format!(
                "tree version {} is not supported (expected {TREE_VERSION})",
                j.version
            ),
        });
    }
    let mut tree = BehaviorTree::with_ids(from_json(j.root, "root")?)?;
    tree.set_id(j.id.as_deref());
    Ok(tree)
}

/// A tree is a serde type in the JSON tree format (`version`, `root`, node ids and locks),
/// so it can sit inside a caller's messages (the assistant's events and protocol).
impl Serialize for BehaviorTree {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        TreeJson {
            version: TREE_VERSION,
            id: self.id().map(str::to_string),
            root: to_json(self.root()),
        }
        .serialize(s)
    }
}

/// The JSON tree format's schema: `version` and the `root` node, each node with `id`, exactly
/// one of `control`, `decorator` or `leaf`, and its `children`.
impl schemars::JsonSchema for BehaviorTree {
    fn schema_name() -> std::borrow::Cow<'static, str> {
        "BehaviorTree".into()
    }

    fn json_schema(g: &mut schemars::SchemaGenerator) -> schemars::Schema {
        TreeJson::json_schema(g)
    }
}

impl<'de> Deserialize<'de> for BehaviorTree {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        use serde::de::Error;
        let j = TreeJson::deserialize(d)?;
        if j.version != TREE_VERSION {
            return Err(D::Error::custom(format!(
                "tree version {} is not supported (expected {TREE_VERSION})",
                j.version
            )));
        }
        let mut tree = from_json(j.root, "root")
            .and_then(BehaviorTree::with_ids)
            .map_err(D::Error::custom)?;
        tree.set_id(j.id.as_deref());
        Ok(tree)
    }
}

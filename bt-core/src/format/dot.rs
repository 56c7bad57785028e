//! Graphviz DOT pictures of trees, in the study's convention: `?` conditions (ellipses),
//! `!` actions (boxes), `->` Sequence, `?` Fallback; an episode's last statuses as borders.

use crate::library::NodeLibrary;
use crate::status::Status;
use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Control, Decorator, Node, NodeKind};

/// Short symbol of a control node or decorator.
pub fn symbol(kind: &NodeKind) -> String {
    match kind {
        NodeKind::Control(c) => match c {
            Control::Sequence => "->".into(),
            Control::Fallback => "?".into(),
            Control::SequenceWithMemory => "->*".into(),
            Control::FallbackWithMemory => "?*".into(),
            Control::SequenceStar => "->**".into(),
            Control::Parallel {
                success_threshold,
                failure_threshold,
            } => format!("=> {success_threshold}/{failure_threshold}"),
            Control::IfThenElse => "if then else".into(),
            Control::WhileDoElse => "while do else".into(),
            Control::ParallelAll { max_failures } => format!("=> all, fail at {max_failures}"),
        },
        NodeKind::Decorator(d) => match d {
            Decorator::Inverter => "not".into(),
            Decorator::ForceSuccess => "force success".into(),
            Decorator::ForceFailure => "force failure".into(),
            Decorator::Repeat { cycles } => format!("repeat {cycles}"),
            Decorator::RetryUntilSuccessful { attempts } => format!("retry {attempts}"),
            Decorator::Timeout { ticks } => format!("timeout {ticks}"),
            Decorator::KeepRunningUntilFailure => "until failure".into(),
            Decorator::RunOnce { then_skip: true } => "run once".into(),
            Decorator::RunOnce { then_skip: false } => "run once, keep".into(),
        },
        NodeKind::Leaf(_) => String::new(),
        NodeKind::Custom(c) => c.model_id.clone(),
        NodeKind::SubTree(t) => format!("subtree {}", t.id),
    }
}

/// Border colour for a node's last status (`None` = not ticked; skipped nodes blue-grey).
pub fn status_colour(s: Option<Status>) -> &'static str {
    match s {
        Some(Status::Success) => "#2e9d3a",
        Some(Status::Failure) => "#d02c2c",
        Some(Status::Running) => "#e0b000",
        Some(Status::Skipped) => "#7b8fb8",
        None => "#9a9a9a",
    }
}

/// Fill colour of a node kind.
pub fn fill_colour(kind: &NodeKind) -> &'static str {
    match kind {
        NodeKind::Leaf(l) if l.kind == LeafKind::Condition => "#fff6c8",
        NodeKind::Leaf(_) => "#d6e8ff",
        NodeKind::Control(_) | NodeKind::Custom(_) => "#e8e8e8",
        NodeKind::Decorator(_) => "#eadcf5",
        NodeKind::SubTree(_) => "#d9f0e3",
    }
}

/// Label of a node in pictures.
pub fn label(n: &Node, library: &NodeLibrary) -> String {
    match n.kind() {
        NodeKind::Leaf(l) => crate::format::string::leaf_to_string(l, library),
        k => symbol(k),
    }
}

fn dot_escape(s: &str) -> String {
    s.replace('\\', "\\\\")
        .replace('"', "\\\"")
        .replace('\n', "\\n")
}

/// The tree as DOT; `statuses` (pre-order) colours the borders.
pub fn to_string(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    statuses: Option<&[Option<Status>]>,
) -> String {
    let mut out =
        String::from("digraph behavior_tree {\n  node [fontname=\"Helvetica\", style=filled];\n");
    for (i, n) in tree.root().preorder().into_iter().enumerate() {
        let shape = match n.kind() {
            NodeKind::Leaf(l) if l.kind == LeafKind::Condition => "ellipse",
            NodeKind::Leaf(_) => "box",
            NodeKind::Control(_) => "square",
            NodeKind::Decorator(_) => "hexagon",
            NodeKind::SubTree(_) => "folder",
            NodeKind::Custom(c) => match c.category {
                crate::tree::CustomCategory::Control => "square",
                crate::tree::CustomCategory::Decorator => "hexagon",
            },
        };
        let border = statuses.map_or("#555555", |s| status_colour(s.get(i).copied().flatten()));
        out.push_str(&format!(
            "  n{} [label=\"{}\", shape={shape}, fillcolor=\"{}\", color=\"{border}\", penwidth=2];\n",
            n.id().0,
            dot_escape(&label(n, library)),
            fill_colour(n.kind())
        ));
        for c in n.children() {
            out.push_str(&format!("  n{} -> n{};\n", n.id().0, c.id().0));
        }
    }
    out.push_str("}\n");
    out
}

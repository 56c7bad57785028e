//! The shape rules every tree obeys, with or without a node library, and node paths for
//! messages. The library's rules are checked one layer up, in `validate`.

use super::{Control, Decorator, Node, NodeKind};
use crate::error::CoreError;

/// How messages name a node: its id and label, e.g. `#4 (grasp)`, as the protocol's
/// node arguments and every other message do.
pub fn node_label(node: &Node) -> String {
    format!("{} ({})", node.id(), node.label())
}

/// Checks the shape rules that hold for every tree, with or without a library: control
/// nodes have children, decorators exactly one, leaves none, thresholds and counts in range.
pub fn check_structure(root: &Node) -> Result<(), CoreError> {
    let mut errors = Vec::new();
    for n in root.preorder() {
        structure_errors(n, &mut errors);
    }
    errors.into_iter().next().map_or(Ok(()), Err)
}

pub(crate) fn invalid(n: &Node, message: String) -> CoreError {
    CoreError::Invalid {
        path: node_label(n),
        message,
    }
}

pub(crate) fn structure_errors(n: &Node, out: &mut Vec<CoreError>) {
    for (hook, code) in n.hooks() {
        if let Err(e) = crate::script::Script::parse(code) {
            out.push(invalid(n, format!("{hook}: {e}")));
        }
    }
    let count = n.children().len();
    match n.kind() {
        NodeKind::Control(c) => {
            if count == 0 {
                out.push(invalid(n, "control node has no children".into()));
            }
            if let Control::Parallel {
                success_threshold,
                failure_threshold,
            } = c
            {
                for (what, t) in [
                    ("success_threshold", success_threshold),
                    ("failure_threshold", failure_threshold),
                ] {
                    let needed = if *t < 0 {
                        count as i64 + *t as i64 + 1
                    } else {
                        *t as i64
                    };
                    if *t == 0 || needed < 1 || needed > count as i64 {
                        out.push(invalid(
                            n,
                            format!("{what} {t} does not fit {count} children"),
                        ));
                    }
                }
            }
            if matches!(c, Control::IfThenElse | Control::WhileDoElse) && !(2..=3).contains(&count)
            {
                out.push(invalid(
                    n,
                    format!("{c:?} has {count} children, needs 2 or 3"),
                ));
            }
            if let Control::ParallelAll { max_failures } = c {
                let needed = if *max_failures < 0 {
                    (count as i64 + *max_failures as i64 + 1).max(0)
                } else {
                    *max_failures as i64
                };
                if needed > count as i64 {
                    out.push(invalid(
                        n,
                        format!("max_failures {max_failures} does not fit {count} children"),
                    ));
                }
            }
        }
        NodeKind::Decorator(d) => {
            if count != 1 {
                out.push(invalid(
                    n,
                    format!("decorator has {count} children, needs exactly 1"),
                ));
            }
            let bad = match d {
                Decorator::Repeat { cycles: x }
                | Decorator::RetryUntilSuccessful { attempts: x } => *x == 0 || *x < -1,
                Decorator::Timeout { ticks } => *ticks == 0,
                _ => false,
            };
            if bad {
                out.push(invalid(
                    n,
                    format!("{d:?}: the count must be at least 1 (or -1 for forever)"),
                ));
            }
        }
        NodeKind::Custom(c) => {
            let fits = match c.category {
                super::CustomCategory::Control => count > 0,
                super::CustomCategory::Decorator => count == 1,
            };
            if !fits {
                out.push(invalid(
                    n,
                    format!(
                        "custom {} <{}> has {count} children",
                        c.category.element().to_lowercase(),
                        c.model_id
                    ),
                ));
            }
        }
        NodeKind::SubTree(t) => {
            if count != 1 {
                out.push(invalid(
                    n,
                    format!("subtree {} has {count} children, needs its tree", t.id),
                ));
            }
            if !crate::text::is_valid_xml_name(&t.id) {
                out.push(invalid(
                    n,
                    format!("subtree ID {:?} breaks BT.CPP's name rules", t.id),
                ));
            }
        }
        NodeKind::Leaf(_) => {
            if count != 0 {
                out.push(invalid(n, format!("leaf has {count} children")));
            }
        }
    }
}

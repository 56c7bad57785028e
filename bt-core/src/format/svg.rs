//! Standalone SVG pictures of trees: a top-down layout, node kinds by shape and colour, an
//! episode's last statuses as border colours (green Success, red Failure, yellow Running,
//! grey not ticked).

use super::dot::{fill_colour, label, status_colour};
use crate::library::NodeLibrary;
use crate::status::Status;
use crate::tree::LeafKind;
use crate::tree::{BehaviorTree, Node, NodeKind};

const CHAR_W: f64 = 7.0;
const BOX_H: f64 = 28.0;
const GAP_X: f64 = 14.0;
const GAP_Y: f64 = 60.0;

/// Escapes text for XML content and attributes (quick_xml's escape: `& < > " '`).
pub fn xml_escape(s: &str) -> String {
    quick_xml::escape::escape(s).into_owned()
}

struct Placed {
    x: f64,
    y: f64,
    w: f64,
    label: String,
    index: usize,
}

fn layout(
    n: &Node,
    lib: &NodeLibrary,
    depth: usize,
    x0: f64,
    index: &mut usize,
    out: &mut Vec<Placed>,
) -> (f64, usize) {
    let me = *index;
    *index += 1;
    let text = label(n, lib);
    let w = text.chars().count() as f64 * CHAR_W + 20.0;
    let slot = out.len();
    out.push(Placed {
        x: 0.0,
        y: depth as f64 * GAP_Y + 10.0,
        w,
        label: text,
        index: me,
    });
    let mut x = x0;
    let mut centres = Vec::new();
    for c in n.children() {
        let child_slot = out.len();
        let (width, _) = layout(c, lib, depth + 1, x, index, out);
        centres.push(out[child_slot].x);
        x += width + GAP_X;
    }
    let children_width = if n.children().is_empty() {
        0.0
    } else {
        x - x0 - GAP_X
    };
    let width = children_width.max(w);
    let centre = match (centres.first(), centres.last()) {
        (Some(a), Some(b)) => (a + b) / 2.0,
        _ => x0 + w / 2.0,
    };
    out[slot].x = centre.max(x0 + w / 2.0);
    (width, slot)
}

/// The tree as a standalone SVG document; `statuses` (pre-order) colours the borders.
pub fn to_string(
    tree: &BehaviorTree,
    library: &NodeLibrary,
    statuses: Option<&[Option<Status>]>,
) -> String {
    let mut placed = Vec::new();
    let (width, _) = layout(tree.root(), library, 0, 10.0, &mut 0, &mut placed);
    let nodes = tree.root().preorder();
    let height = nodes
        .iter()
        .zip(&placed)
        .map(|(_, p)| p.y)
        .fold(0.0, f64::max)
        + BOX_H
        + 20.0;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{:.0}\" height=\"{height:.0}\" viewBox=\"0 0 {:.0} {height:.0}\" font-family=\"Helvetica, Arial, sans-serif\" font-size=\"12\">\n",
        width + 20.0,
        width + 20.0
    );
    // Edges first, so boxes cover their ends. Pre-order index -> slot is the identity.
    fn edges(n: &Node, idx: &mut usize, placed: &[Placed], out: &mut String) {
        let me = *idx;
        for c in n.children() {
            *idx += 1;
            let child = *idx;
            out.push_str(&format!(
                "  <line x1=\"{:.1}\" y1=\"{:.1}\" x2=\"{:.1}\" y2=\"{:.1}\" stroke=\"#777\"/>\n",
                placed[me].x,
                placed[me].y + BOX_H,
                placed[child].x,
                placed[child].y
            ));
            edges(c, idx, placed, out);
        }
    }
    edges(tree.root(), &mut 0, &placed, &mut out);
    for (n, p) in nodes.iter().zip(&placed) {
        let border = statuses.map_or("#555555", |s| {
            status_colour(s.get(p.index).copied().flatten())
        });
        let fill = fill_colour(n.kind());
        let (x, y, w) = (p.x - p.w / 2.0, p.y, p.w);
        let shape = match n.kind() {
            NodeKind::Leaf(l) if l.kind == LeafKind::Condition => format!(
                "<ellipse cx=\"{:.1}\" cy=\"{:.1}\" rx=\"{:.1}\" ry=\"{:.1}\"",
                p.x,
                y + BOX_H / 2.0,
                w / 2.0,
                BOX_H / 2.0
            ),
            NodeKind::Leaf(_) => format!(
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{BOX_H}\" rx=\"3\""
            ),
            NodeKind::Control(_)
            | NodeKind::Custom(crate::tree::Custom {
                category: crate::tree::CustomCategory::Control,
                ..
            }) => {
                format!("<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{BOX_H}\"")
            }
            NodeKind::Decorator(_) | NodeKind::Custom(_) | NodeKind::SubTree(_) => format!(
                "<rect x=\"{x:.1}\" y=\"{y:.1}\" width=\"{w:.1}\" height=\"{BOX_H}\" rx=\"12\""
            ),
        };
        out.push_str(&format!(
            "  {shape} fill=\"{fill}\" stroke=\"{border}\" stroke-width=\"2\"/>\n"
        ));
        out.push_str(&format!(
            "  <text x=\"{:.1}\" y=\"{:.1}\" text-anchor=\"middle\">{}</text>\n",
            p.x,
            y + BOX_H / 2.0 + 4.0,
            xml_escape(&p.label)
        ));
    }
    out.push_str("</svg>\n");
    out
}

//! Top-down SVG pictures of a scene: objects, containers, obstacles, the robot's footprint
//! and reach circle, goal poses as dashed outlines, the held object ringed, a scale bar, and
//! labels placed so that they do not overprint each other (stacked objects share a
//! position); one moment, or a strip of key frames.

use crate::scene::{Scene, Shape};
use crate::state::SimState;
use bt_core::format::svg::xml_escape;
use bt_score::Goal;

const PX: f64 = 120.0; // pixels per metre

struct View {
    min: [f64; 2],
    max: [f64; 2],
}

impl View {
    fn of(scene: &Scene, states: &[&SimState]) -> View {
        let mut min = [f64::MAX; 2];
        let mut max = [f64::MIN; 2];
        let mut grow = |x: f64, y: f64, r: f64| {
            min = [min[0].min(x - r), min[1].min(y - r)];
            max = [max[0].max(x + r), max[1].max(y + r)];
        };
        for o in &scene.objects {
            let h = o.shape.half_extents();
            grow(o.position[0], o.position[1], h[0].hypot(h[1]));
        }
        for s in states {
            grow(s.world.base.x, s.world.base.y, scene.robot.reach);
        }
        View {
            min: [min[0] - 0.2, min[1] - 0.2],
            max: [max[0] + 0.2, max[1] + 0.2],
        }
    }
    fn size(&self) -> (f64, f64) {
        (
            (self.max[1] - self.min[1]) * PX,
            (self.max[0] - self.min[0]) * PX,
        )
    }
    /// World (x forward, y left) to screen: x up the page, y to the left, as seen from above
    /// with the robot's start facing up.
    fn pt(&self, x: f64, y: f64) -> (f64, f64) {
        ((self.max[1] - y) * PX, (self.max[0] - x) * PX)
    }
}

fn shape_svg(view: &View, shape: &Shape, x: f64, y: f64, yaw: f64, style: &str) -> String {
    let (cx, cy) = view.pt(x, y);
    let h = shape.half_extents();
    match shape {
        Shape::Sphere { .. }
        | Shape::Cylinder { .. }
        | Shape::Disc { .. }
        | Shape::OpenCylinder { .. } => {
            format!(
                "<circle cx=\"{cx:.1}\" cy=\"{cy:.1}\" r=\"{:.1}\" {style}/>",
                h[0] * PX
            )
        }
        _ => {
            // Screen rotation: world yaw turns counter-clockwise seen from above.
            let deg = -yaw.to_degrees();
            format!(
                "<rect x=\"{:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" transform=\"rotate({deg:.1} {cx:.1} {cy:.1})\" {style}/>",
                cx - h[1] * PX,
                cy - h[0] * PX,
                2.0 * h[1] * PX,
                2.0 * h[0] * PX
            )
        }
    }
}

fn frame(
    scene: &Scene,
    state: &SimState,
    goals: &[Goal],
    view: &View,
    dx: f64,
    label: &str,
) -> String {
    let mut out = format!("<g transform=\"translate({dx:.1} 0)\">\n");
    let (w, h) = view.size();
    out.push_str(&format!("<rect x=\"0\" y=\"0\" width=\"{w:.1}\" height=\"{h:.1}\" fill=\"#fbfbf7\" stroke=\"#ccc\"/>\n"));
    // Static objects first (areas, furniture, containers), movable objects on top; their
    // labels after everything, so that none is hidden.
    let mut labels: Vec<(String, f64, f64, f64)> = Vec::new();
    let mut order: Vec<usize> = (0..scene.objects.len()).collect();
    order.sort_by_key(|&i| {
        (
            scene.objects[i].movable,
            !matches!(scene.objects[i].shape, Shape::Area { .. }),
        )
    });
    for i in order {
        let spec = &scene.objects[i];
        let o = &state.world.objects[i];
        // Scenes are checked (`Scene::check`); escaped all the same, as every text here is.
        let colour = xml_escape(&spec.colour);
        let style = if spec.container {
            format!(
                "fill=\"{}\" fill-opacity=\"0.25\" stroke=\"{}\" stroke-width=\"3\"",
                colour, colour
            )
        } else if spec.obstacle {
            format!("fill=\"{}\" stroke=\"#333\" stroke-width=\"1.5\"", colour)
        } else {
            format!("fill=\"{}\" stroke=\"#222\" stroke-width=\"1\"", colour)
        };
        out.push_str(&shape_svg(
            view,
            &spec.shape,
            o.position[0],
            o.position[1],
            o.yaw,
            &style,
        ));
        out.push('\n');
        let (tx, ty) = view.pt(o.position[0], o.position[1]);
        let held = state.world.held.as_deref() == Some(spec.name.as_str());
        if held {
            out.push_str(&format!(
                "<circle cx=\"{tx:.1}\" cy=\"{ty:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#ff7f0e\" stroke-width=\"2.5\"/>\n",
                spec.shape.half_extents()[0].max(spec.shape.half_extents()[1]) * PX + 5.0
            ));
        }
        let name = if held {
            format!("{} (held)", spec.name)
        } else {
            spec.name.clone()
        };
        labels.push((name, tx, ty, spec.shape.half_extents()[0] * PX));
    }
    out.push_str(&place_labels(&labels, w, h));
    out.push_str(&scale_bar(h));
    // Goal poses as dashed outlines of the target object.
    for g in goals {
        if let Goal::AtPos {
            target,
            relative,
            offset,
            yaw,
        } = g
        {
            let (Some(t), Some(r)) = (
                scene.objects.iter().position(|o| &o.name == target),
                state.index(relative),
            ) else {
                continue;
            };
            let p = state.world.objects[r].position;
            let style =
                "fill=\"none\" stroke=\"#d62728\" stroke-width=\"1.5\" stroke-dasharray=\"4 3\"";
            out.push_str(&shape_svg(
                view,
                &scene.objects[t].shape,
                p[0] + offset[0],
                p[1] + offset[1],
                *yaw,
                style,
            ));
            out.push('\n');
        }
    }
    // The robot: reach circle, footprint, heading.
    let b = state.world.base.to_array();
    let (bx, by) = view.pt(b[0], b[1]);
    out.push_str(&format!(
        "<circle cx=\"{bx:.1}\" cy=\"{by:.1}\" r=\"{:.1}\" fill=\"none\" stroke=\"#1f77b4\" stroke-dasharray=\"2 4\"/>\n",
        scene.robot.reach * PX
    ));
    let f = scene.robot.footprint;
    let foot = Shape::Box {
        size: [f[0], f[1], f[2]],
    };
    out.push_str(&shape_svg(
        view,
        &foot,
        b[0],
        b[1],
        b[2],
        "fill=\"#1f77b4\" fill-opacity=\"0.35\" stroke=\"#1f77b4\" stroke-width=\"2\"",
    ));
    let (hx, hy) = view.pt(b[0] + 0.35 * b[2].cos(), b[1] + 0.35 * b[2].sin());
    out.push_str(&format!("<line x1=\"{bx:.1}\" y1=\"{by:.1}\" x2=\"{hx:.1}\" y2=\"{hy:.1}\" stroke=\"#1f77b4\" stroke-width=\"3\"/>\n"));
    let tcp = state.tcp_world();
    let (px, py) = view.pt(tcp[0], tcp[1]);
    out.push_str(&format!(
        "<circle cx=\"{px:.1}\" cy=\"{py:.1}\" r=\"4\" fill=\"#ff7f0e\"/>\n"
    ));
    out.push_str(&format!(
        "<text x=\"6\" y=\"16\" font-size=\"13\" fill=\"#222\">{}</text>\n",
        xml_escape(label)
    ));
    out.push_str("</g>\n");
    out
}

/// Label height and width per character at font size 10, pixels (Helvetica, roughly).
const LINE: f64 = 11.0;
const CHAR: f64 = 5.6;

/// The label rectangle (x0, y0, x1, y1) of `text` centred at x with its baseline at y.
fn label_box(text: &str, x: f64, y: f64) -> [f64; 4] {
    let half = CHAR * text.chars().count() as f64 / 2.0;
    [x - half, y - LINE + 2.0, x + half, y + 2.0]
}

fn overlaps(a: &[f64; 4], b: &[f64; 4]) -> bool {
    a[0] < b[2] && b[0] < a[2] && a[1] < b[3] && b[1] < a[3]
}

/// Each label (text, object centre x, y, object half height in pixels) at the first free
/// place among: above the object, below it, then further above in steps of a line; a
/// label that moved away from its object gets a thin leader line.
pub(crate) fn place_labels(labels: &[(String, f64, f64, f64)], w: f64, h: f64) -> String {
    let mut placed: Vec<[f64; 4]> = Vec::new();
    let mut out = String::new();
    for (text, x, y, half) in labels {
        let above = y - half - 3.0;
        let below = y + half + LINE;
        let candidates = [above, below]
            .into_iter()
            .chain((1..12).map(|k| above - k as f64 * LINE))
            .chain((1..12).map(|k| below + k as f64 * LINE));
        let mut chosen = above;
        for cy in candidates {
            let b = label_box(text, *x, cy);
            let inside = b[1] >= 0.0 && b[3] <= h && b[0] >= 0.0 && b[2] <= w;
            if inside && !placed.iter().any(|p| overlaps(p, &b)) {
                chosen = cy;
                break;
            }
        }
        placed.push(label_box(text, *x, chosen));
        if (chosen - above).abs() > 0.5 && (chosen - below).abs() > 0.5 {
            let end = if chosen < *y {
                chosen + 2.0
            } else {
                chosen - LINE + 2.0
            };
            out.push_str(&format!(
                "<line x1=\"{x:.1}\" y1=\"{y:.1}\" x2=\"{x:.1}\" y2=\"{end:.1}\" stroke=\"#999\" stroke-width=\"0.7\"/>\n"
            ));
        }
        out.push_str(&format!(
            "<text x=\"{x:.1}\" y=\"{chosen:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#333\" paint-order=\"stroke\" stroke=\"#fbfbf7\" stroke-width=\"3\">{}</text>\n",
            xml_escape(text)
        ));
    }
    out
}

/// A half-metre scale bar in the bottom-left corner.
fn scale_bar(h: f64) -> String {
    let (x0, y) = (8.0, h - 10.0);
    let x1 = x0 + 0.5 * PX;
    format!(
        "<g class=\"scale\"><line x1=\"{x0:.1}\" y1=\"{y:.1}\" x2=\"{x1:.1}\" y2=\"{y:.1}\" stroke=\"#222\" stroke-width=\"2\"/>\
         <line x1=\"{x0:.1}\" y1=\"{:.1}\" x2=\"{x0:.1}\" y2=\"{y:.1}\" stroke=\"#222\"/>\
         <line x1=\"{x1:.1}\" y1=\"{:.1}\" x2=\"{x1:.1}\" y2=\"{y:.1}\" stroke=\"#222\"/>\
         <text x=\"{:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#222\">0.5 m</text></g>\n",
        y - 4.0,
        y - 4.0,
        (x0 + x1) / 2.0,
        y - 4.0
    )
}

/// One moment of `scene` as a standalone SVG, with `goals` drawn as outlines.
pub fn scene_svg(scene: &Scene, state: &SimState, goals: &[Goal], label: &str) -> String {
    strip_svg(scene, &[(label.to_string(), state.clone())], goals)
}

/// Key frames side by side (each with its label) as one standalone SVG.
pub fn strip_svg(scene: &Scene, frames: &[(String, SimState)], goals: &[Goal]) -> String {
    let states: Vec<&SimState> = frames.iter().map(|(_, s)| s).collect();
    let view = View::of(scene, &states);
    let (w, h) = view.size();
    let total = w * frames.len().max(1) as f64 + 10.0 * frames.len().saturating_sub(1) as f64;
    let mut out = format!(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{total:.0}\" height=\"{h:.0}\" viewBox=\"0 0 {total:.0} {h:.0}\" font-family=\"Helvetica, Arial, sans-serif\">\n"
    );
    for (k, (label, state)) in frames.iter().enumerate() {
        out.push_str(&frame(
            scene,
            state,
            goals,
            &view,
            k as f64 * (w + 10.0),
            label,
        ));
    }
    out.push_str("</svg>\n");
    out
}

//! Top-down SVG pictures of a scene: objects, containers, obstacles, the robot's footprint
//! and reach circle, and goal poses as dashed outlines; one moment, or a strip of key frames.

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
    // Static objects first (areas, furniture, containers), movable objects on top.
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
        out.push_str(&format!(
            "<text x=\"{tx:.1}\" y=\"{:.1}\" font-size=\"10\" text-anchor=\"middle\" fill=\"#333\">{}</text>\n",
            ty - spec.shape.half_extents()[0] * PX - 3.0,
            xml_escape(&spec.name)
        ));
    }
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

//! The offline goal parser and resolver: the defaults when no language model is configured.
//! Both say clearly what they could not handle, in `Proposal::rejected`.

use bt_core::goals::{
    GoalTranslator, PlanFailure, Proposal, Rejected, Resolver, SceneInfo, SceneObject,
};
use bt_core::prelude::*;
use std::f64::consts::PI;

/// Half a turn as the study's goals and the angle parameter's bounds write it.
#[expect(
    clippy::approx_constant,
    reason = "the study's tasks and the library's bounds use 3.14, not pi"
)]
pub const HALF_TURN: f64 = 3.14;
/// A quarter turn, likewise.
pub const QUARTER_TURN: f64 = 1.57;

/// Default distance of "left of", "behind"... when the words give none (ALGORITHMS.md).
pub const DEFAULT_DISTANCE: f64 = 0.2;

fn round3(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 { 0.0 } else { r }
}

fn obj(name: &str) -> ParamValue {
    ParamValue::Object(name.to_string())
}

fn at_pos(a: &str, b: &str, off: [f64; 3], yaw: f64) -> Leaf {
    Leaf::condition(
        "at pos",
        [
            ("target_object", obj(a)),
            ("relative_object", obj(b)),
            ("offset", ParamValue::Vec3(off.map(round3))),
            ("angle", ParamValue::Angle(yaw)),
        ],
    )
}

/// Words that name each object: its full name, and each word of it no other object shares.
fn aliases(scene: &SceneInfo) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let name = o.name.to_lowercase();
        out.push((name.clone(), i));
        for w in name.split_whitespace() {
            let shared =
                scene.objects.iter().enumerate().any(|(j, p)| {
                    j != i && p.name.to_lowercase().split_whitespace().any(|x| x == w)
                });
            if !shared && w != name {
                out.push((w.to_string(), i));
            }
        }
    }
    // Longest first, so "green cube" wins over "green".
    out.sort_by_key(|a| std::cmp::Reverse(a.0.len()));
    out
}

fn is_word_at(text: &str, start: usize, len: usize) -> bool {
    let before = text[..start]
        .chars()
        .next_back()
        .is_none_or(|c| !c.is_alphanumeric());
    let after = text[start + len..]
        .chars()
        .next()
        .is_none_or(|c| !c.is_alphanumeric());
    before && after
}

/// Object mentions in a clause: (byte position, object index), in order.
fn mentions(clause: &str, aliases: &[(String, usize)]) -> Vec<(usize, usize, usize)> {
    let mut taken = vec![false; clause.len()];
    let mut out = Vec::new();
    for (alias, i) in aliases {
        let mut from = 0;
        while let Some(k) = clause[from..].find(alias.as_str()) {
            let start = from + k;
            let end = start + alias.len();
            if is_word_at(clause, start, alias.len()) && !taken[start..end].iter().any(|t| *t) {
                taken[start..end].iter_mut().for_each(|t| *t = true);
                out.push((start, end, *i));
            }
            from = end;
        }
    }
    out.sort();
    out
}

fn number_before(text: &str, unit_at: usize) -> Option<f64> {
    let head = text[..unit_at].trim_end();
    let digits: String = head
        .chars()
        .rev()
        .take_while(|c| c.is_ascii_digit() || *c == '.')
        .collect();
    let n: String = digits.chars().rev().collect();
    n.parse().ok()
}

/// A yaw the words ask for ("half a turn", "90 degrees", "1.57 radians").
fn rotation(clause: &str) -> Option<f64> {
    if clause.contains("half a turn")
        || clause.contains("half turn")
        || clause.contains("upside down")
        || clause.contains("the other way")
    {
        return Some(HALF_TURN);
    }
    if clause.contains("quarter turn") || clause.contains("quarter of a turn") {
        return Some(QUARTER_TURN);
    }
    for unit in [" degrees", " degree", "°"] {
        if let Some(d) = clause.find(unit).and_then(|k| number_before(clause, k)) {
            // Rounded to 2 decimals, like the study's 1.57 and 3.14.
            return Some((d * PI / 180.0 * 100.0).round() / 100.0);
        }
    }
    for unit in [" radians", " radian", " rad"] {
        if let Some(r) = clause.find(unit).and_then(|k| number_before(clause, k)) {
            return Some(r);
        }
    }
    None
}

/// A distance the words give ("15 cm", "0.1 m").
fn distance(clause: &str) -> Option<f64> {
    for (unit, scale) in [
        (" cm", 0.01),
        (" centimetres", 0.01),
        (" centimeters", 0.01),
        (" m ", 1.0),
        (" metres", 1.0),
        (" meters", 1.0),
    ] {
        if let Some(d) = format!("{clause} ")
            .find(unit)
            .and_then(|k| number_before(clause, k))
        {
            return Some(d * scale);
        }
    }
    None
}

fn has_any(text: &str, words: &[&str]) -> bool {
    words.iter().any(|w| {
        let mut from = 0;
        while let Some(k) = text[from..].find(w) {
            if is_word_at(text, from + k, w.len()) {
                return true;
            }
            from += k + w.len();
        }
        false
    })
}

/// The relation between A and B in `between` (the words between their names).
fn relation(
    between: &str,
    whole: &str,
    a: &SceneObject,
    b: &SceneObject,
    scene: &SceneInfo,
) -> Result<Leaf, String> {
    let d = distance(whole).unwrap_or(DEFAULT_DISTANCE);
    let yaw = rotation(whole).unwrap_or(0.0);
    let (r, f) = (scene.right, scene.front);
    let dir = |v: [f64; 2], s: f64| [s * v[0] * d, s * v[1] * d, 0.0];
    let rel = if has_any(between, &["left of", "to the left of", "on the left of"]) {
        Some(dir(r, -1.0))
    } else if has_any(between, &["right of", "to the right of", "on the right of"]) {
        Some(dir(r, 1.0))
    } else if has_any(
        between,
        &["behind", "in back of", "on the far side of", "beyond"],
    ) {
        Some(dir(f, -1.0))
    } else if has_any(between, &["in front of", "on the near side of"]) {
        Some(dir(f, 1.0))
    } else if has_any(between, &["beside", "next to", "by"]) {
        Some(dir(r, 1.0))
    } else {
        None
    };
    if let Some(off) = rel {
        return Ok(at_pos(&a.name, &b.name, off, yaw));
    }
    if has_any(between, &["in", "into", "inside"]) {
        if !b.container {
            return Err(format!("{:?} is not a container", b.name));
        }
        return Ok(Leaf::condition(
            "in",
            [
                ("target_object", obj(&a.name)),
                ("relative_object", obj(&b.name)),
            ],
        ));
    }
    if has_any(between, &["on", "onto", "on top of", "atop", "upon"]) {
        let up = a.half_extents[2] + b.half_extents[2];
        return Ok(at_pos(&a.name, &b.name, [0.0, 0.0, up], yaw));
    }
    if has_any(between, &["at"]) {
        return Ok(at_pos(&a.name, &b.name, [0.0; 3], yaw));
    }
    // "get the red ball to the goal area", "bring the can over to the bin".
    if has_any(between, &["to", "over to", "into the"]) && b.container {
        return Ok(Leaf::condition(
            "in",
            [
                ("target_object", obj(&a.name)),
                ("relative_object", obj(&b.name)),
            ],
        ));
    }
    Err("no relation between the two objects (in, on, left of, right of, behind, in front of, beside)".into())
}

/// Plain English over the scene's object names (ALGORITHMS.md, "Goal translator").
#[derive(Debug, Clone, Default)]
pub struct OfflineGoalParser;

fn clauses(text: &str) -> Vec<String> {
    let mut t = format!(" {} ", text.to_lowercase());
    for sep in [
        " and then ",
        " then ",
        " and ",
        ", ",
        "; ",
        ". ",
        " also ",
        " after that ",
        " finally ",
    ] {
        t = t.replace(sep, " | ");
    }
    t.split('|')
        .map(|c| {
            c.trim()
                .trim_end_matches(['.', ',', '!'])
                .trim()
                .to_string()
        })
        .filter(|c| !c.is_empty())
        .collect()
}

impl GoalTranslator for OfflineGoalParser {
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let original = text;
        let aliases = aliases(scene);
        let mut p = Proposal {
            reasoning: "offline parser".into(),
            ..Proposal::default()
        };
        // "set the table: the fork left of ...": a heading naming no movable object is not a goal.
        let text = match text.split_once(':') {
            Some((head, rest))
                if !mentions(&head.to_lowercase(), &aliases)
                    .iter()
                    .any(|m| scene.objects[m.2].movable) =>
            {
                p.reasoning = format!("offline parser; heading {:?} ignored", head.trim());
                rest
            }
            _ => text,
        };
        // A tower described from the bottom up: "yellow at the bottom, then red, then blue
        // on top"; each later object goes on the one before.
        let tower_words = ["tower", "stack", "pile", "on top of each other"];
        let mut tower: Option<usize> = None;
        let tower_mode = tower_words
            .iter()
            .any(|w| original.to_lowercase().contains(w));
        // The object a pronoun ("it", "that one") stands for: the last one related to.
        let mut last_relative: Option<usize> = None;
        for clause in clauses(text) {
            let found = mentions(&clause, &aliases);
            let reject = |reason: String| Rejected {
                line: clause.clone(),
                reason,
            };
            match found.as_slice() {
                [] => {
                    // "both turned half a turn": a rotation for the goals before it.
                    if let (Some(yaw), true) = (
                        rotation(&clause),
                        has_any(&clause, &["both", "all", "each", "all of them"]),
                    ) {
                        let n = if has_any(&clause, &["both"]) {
                            2
                        } else {
                            p.conditions.len()
                        };
                        let start = p.conditions.len().saturating_sub(n);
                        for c in &mut p.conditions[start..] {
                            if let NodeKind::Leaf(l) = c.kind()
                                && l.behavior == "at pos"
                            {
                                let mut l = l.clone();
                                l.params.insert("angle".into(), ParamValue::Angle(yaw));
                                *c = Node::leaf(l);
                            }
                        }
                    } else {
                        p.rejected
                            .push(reject("names no object of the scene".into()));
                    }
                }
                [(_, a_end, i)]
                    if has_any(&clause, &["it", "that one", "the one", "that"])
                        && last_relative.is_some_and(|r| r != *i) =>
                {
                    let (a, b) = (
                        &scene.objects[*i],
                        &scene.objects[last_relative.unwrap_or(*i)],
                    );
                    match relation(&clause[*a_end..], &clause, a, b, scene) {
                        Ok(leaf) => p.conditions.push(Node::leaf(leaf)),
                        Err(reason) => p.rejected.push(reject(reason)),
                    }
                    // In a tower "it" is the object just placed; elsewhere the reference stays.
                    if tower_mode {
                        last_relative = Some(*i);
                    }
                }
                [(_, _, i)] if tower_mode && scene.objects[*i].movable => {
                    let o = &scene.objects[*i];
                    match tower {
                        Some(below) if !has_any(&clause, &["bottom", "base"]) => {
                            let b = &scene.objects[below];
                            let up = o.half_extents[2] + b.half_extents[2];
                            p.conditions.push(Node::leaf(at_pos(
                                &o.name,
                                &b.name,
                                [0.0, 0.0, up],
                                0.0,
                            )));
                        }
                        _ => {}
                    }
                    tower = Some(*i);
                    last_relative = Some(*i);
                }
                [(_, _, i)] => {
                    let o = &scene.objects[*i];
                    let leaf = if has_any(
                        &clause,
                        &[
                            "near",
                            "go to",
                            "drive to",
                            "move to",
                            "robot at",
                            "go over to",
                        ],
                    ) {
                        Leaf::condition("robot near", [("target_object", obj(&o.name))])
                    } else if has_any(
                        &clause,
                        &[
                            "hold",
                            "holding",
                            "grasp",
                            "grasped",
                            "pick up",
                            "grab",
                            "picked up",
                        ],
                    ) {
                        Leaf::condition("grasped", [("target_object", obj(&o.name))])
                    } else {
                        p.rejected.push(reject(format!(
                            "only {:?} is named, with no relation to another object",
                            o.name
                        )));
                        continue;
                    };
                    p.conditions.push(Node::leaf(leaf));
                }
                [(_, a_end, a), (b_start, _, b), ..] => {
                    let (a, b) = (&scene.objects[*a], &scene.objects[*b]);
                    if !a.movable {
                        p.rejected
                            .push(reject(format!("{:?} cannot be moved", a.name)));
                        continue;
                    }
                    match relation(&clause[*a_end..*b_start], &clause, a, b, scene) {
                        Ok(leaf) => p.conditions.push(Node::leaf(leaf)),
                        Err(reason) => p.rejected.push(reject(reason)),
                    }
                    last_relative = Some(found[1].2);
                    if tower_mode {
                        tower = Some(found[0].2);
                    }
                    if found.len() > 2 {
                        p.rejected.push(reject(
                            "names more than two objects; only the first two were used".into(),
                        ));
                    }
                }
            }
        }
        Ok(p)
    }
}

/// Maps the study's failure messages to conditions (ALGORITHMS.md, "Resolver").
#[derive(Debug, Clone, Default)]
pub struct OfflineResolver;

fn goal_for(object: &str, goals: &[String], library: &NodeLibrary) -> Option<Node> {
    goals.iter().find_map(|g| {
        let tree = import(g, library, Format::StringForm, &Origin::Text("goal".into()))
            .ok()?
            .tree;
        let node = tree.root().clone();
        node.as_leaf()
            .filter(|l| l.object("target_object") == Some(object))
            .map(|_| node.clone())
    })
}

impl Resolver for OfflineResolver {
    fn resolve(
        &mut self,
        failure: &PlanFailure,
        _scene: &SceneInfo,
    ) -> Result<Proposal, CoreError> {
        let library = NodeLibrary::study();
        let msg = failure.message.as_str();
        let target = failure
            .action
            .object("target_object")
            .unwrap_or_default()
            .to_string();
        let mut p = Proposal {
            reasoning: format!("offline resolver for {msg:?}"),
            ..Proposal::default()
        };
        let cond = |b: &str, o: &str| Node::leaf(Leaf::condition(b, [("target_object", obj(o))]));
        if let Some(rest) = msg.strip_prefix("Object is blocked by ") {
            let blocker = rest.trim_end_matches(" on top").to_string();
            match goal_for(&blocker, &failure.goals, &library) {
                Some(goal) => p.conditions.push(goal),
                None => p.rejected.push(Rejected {
                    line: msg.into(),
                    reason: format!(
                        "no goal says where {blocker:?} should go; add one (or move it in the tree)"
                    ),
                }),
            }
        } else if msg == "Another object was already grasped" {
            match &failure.held {
                Some(h) => match goal_for(h, &failure.goals, &library) {
                    Some(goal) => p.conditions.push(goal),
                    None => p
                        .conditions
                        .push(Node::decorator(Decorator::Inverter, cond("grasped", h))),
                },
                None => p.rejected.push(Rejected {
                    line: msg.into(),
                    reason: "the robot holds nothing now".into(),
                }),
            }
        } else if msg == "Object not grasped" {
            p.conditions.push(cond("grasped", &target));
        } else if msg == "Could not move to approach position" {
            let near = if failure.action.behavior == "grasp" {
                target
            } else {
                failure
                    .action
                    .object("relative_object")
                    .unwrap_or_default()
                    .to_string()
            };
            p.conditions.push(cond("robot near", &near));
        } else {
            p.rejected.push(Rejected {
                line: msg.into(),
                reason: "no condition can fix this; change the action's parameters".into(),
            });
        }
        Ok(p)
    }
}

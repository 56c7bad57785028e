//! Prompts for goal translation and resolution (docs/algorithms.md): the role, the condition
//! templates with their meaning, the scene's objects and description, worked examples, and
//! the answer format ("Reasoning:", then "Conditions:", one per line in the string form).

use crate::model::{ChatRequest, Message};
use bt_core::format::string::leaf_to_string;
use bt_core::goals::{PlanFailure, SceneInfo};
use bt_core::library::{NodeLibrary, ParamType};
use bt_core::tree::LeafKind;

/// The study's sampling temperature.
pub const TEMPERATURE: f64 = 0.1;

fn templates(library: &NodeLibrary) -> String {
    let mut out = String::new();
    for b in library
        .behaviors()
        .iter()
        .filter(|b| b.kind == LeafKind::Condition)
    {
        let mut params = Vec::new();
        for p in &b.params {
            let what = match &p.ty {
                ParamType::Object { domain } => format!("an object ({domain:?})"),
                ParamType::Vec3 { lower, upper, .. } => format!(
                    "metres, x in [{}, {}], y in [{}, {}], z in [{}, {}]",
                    lower[0], upper[0], lower[1], upper[1], lower[2], upper[2]
                ),
                ParamType::Vec2 { lower, upper, .. } => format!(
                    "metres, x in [{}, {}], y in [{}, {}]",
                    lower[0], upper[0], lower[1], upper[1]
                ),
                ParamType::Angle { .. } => "yaw in radians".to_string(),
                other => other.name().to_string(),
            };
            params.push(format!("{} = {what}", p.name));
        }
        let shown = b.template.replace('{', "<").replace('}', ">");
        out.push_str(&format!(
            "- {shown}?  means: {}. ({})\n",
            b.description,
            params.join("; ")
        ));
    }
    out
}

fn objects(scene: &SceneInfo) -> String {
    scene
        .objects
        .iter()
        .map(|o| {
            let kind = match (o.movable, o.container) {
                (true, _) => "movable",
                (false, true) => "container",
                _ => "static",
            };
            format!("\"{}\" ({kind})", o.name)
        })
        .collect::<Vec<_>>()
        .join(", ")
}

const FORMAT: &str = "Answer in exactly this format:\nReasoning: <a few sentences>\nConditions:\n<one condition per line, in the form above, ending in ?>\n";

/// The goal-translation request for `text` in `scene`.
pub(crate) fn goal_request(text: &str, library: &NodeLibrary, scene: &SceneInfo) -> ChatRequest {
    let system = "You help people program a mobile robot arm with behaviour trees. You turn a person's goal, given in words, into goal conditions the robot must make true.";
    let user = format!(
        "Conditions you can use:\n{}\nOffsets are in metres, at most 0.2 m for objects and 1.0 m for the robot base; yaw is in radians.\n\n\
Objects in the scene: {}\nScene: {} {}\n\n\
Examples:\n{}\n\
Give the conditions in the order they should hold; leave out temporary conditions (what is held, where the robot is on the way); give one set only.\n{FORMAT}\n\
Goal: {text}",
        templates(library),
        objects(scene),
        scene.description,
        scene.relative_words,
        goal_examples(library)
    );
    ChatRequest {
        messages: vec![Message::system(system), Message::user(user)],
        temperature: TEMPERATURE,
    }
}

/// Worked examples of goal translation, those whose condition the library has (the user's
/// skills may leave some out).
fn goal_examples(library: &NodeLibrary) -> String {
    [
        ("at pos", "Goal: put the cube on the red cube -> \"cube\" at pos \"red cube\" (0.0, 0.0, 0.06) 0.0?"),
        ("in", "Goal: put the ball in the bin -> \"ball\" in \"bin\"?"),
        ("at pos", "Goal: the fork 20 cm left of the plate, turned half a turn -> \"fork\" at pos \"plate\" (-0.2, 0.0, 0.0) 3.14?  (when left is -x)"),
        ("robot near", "Goal: drive to the table -> robot near \"table\"?"),
    ]
    .iter()
    .filter(|(behaviour, _)| library.get(behaviour).is_some())
    .map(|(_, line)| format!("{line}\n"))
    .collect()
}

/// The resolution request for a failed action.
pub(crate) fn resolve_request(
    failure: &PlanFailure,
    library: &NodeLibrary,
    scene: &SceneInfo,
) -> ChatRequest {
    let system = "You help a robot planner. An action of a behaviour tree failed; you name the conditions that must hold before it, so that the planner can achieve them first.";
    let held = failure
        .held
        .as_deref()
        .map_or("nothing".to_string(), |h| format!("\"{h}\""));
    let user = format!(
        "Conditions you can use:\n{}\nA leading ~ negates a condition (~grasped \"cube\"? means the cube is not held).\n\n\
Objects in the scene: {}\nScene: {} {}\nGoals: {}\n\n\
Example:\nFailed action: grasp \"blue cube\"!  Message: Object is blocked by green cube on top\n\
Reasoning: The green cube must be moved away first; its goal is to be in the bowl.\nConditions:\n\"green cube\" in \"bowl\"?\n\n\
{FORMAT}\n\
Failed action: {}  Message: {}\nThe robot holds {held}.",
        templates(library),
        objects(scene),
        scene.description,
        scene.relative_words,
        if failure.goals.is_empty() {
            "none given".to_string()
        } else {
            failure.goals.join(" ")
        },
        leaf_to_string(&failure.action, library),
        failure.message,
    );
    ChatRequest {
        messages: vec![Message::system(system), Message::user(user)],
        temperature: TEMPERATURE,
    }
}

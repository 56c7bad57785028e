//! A language model writing a whole behaviour tree for the goals (issue 12, item 6): the
//! answer's tree, in the string form, is parsed, repaired where the repair is mechanical
//! (code fences, a missing closing parenthesis) and validated against the library, or
//! refused with the reason. The assistant puts it in GP's population beside the planned seed.

use crate::model::{ChatRequest, LanguageModel, Message};
use crate::prompts::TEMPERATURE;
use bt_core::goals::SceneInfo;
use bt_core::prelude::*;

/// A tree the model wrote, with the repairs it needed.
#[derive(Debug, Clone, PartialEq)]
pub struct WrittenTree {
    /// The tree, valid in the library.
    pub tree: BehaviorTree,
    /// What was repaired, in words (empty: nothing).
    pub repairs: Vec<String>,
}

/// Writes trees with a language model.
#[derive(Debug)]
pub struct LlmTreeWriter<M> {
    model: M,
    library: NodeLibrary,
}

fn leaf_forms(library: &NodeLibrary) -> String {
    library
        .behaviors()
        .iter()
        .map(|b| {
            let end = if b.kind == LeafKind::Condition {
                '?'
            } else {
                '!'
            };
            format!(
                "- {}{end}  ({})",
                b.template.replace('{', "<").replace('}', ">"),
                b.description
            )
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// The request for a tree achieving `goals` (string form) in `scene`.
pub fn tree_request(goals: &[String], library: &NodeLibrary, scene: &SceneInfo) -> ChatRequest {
    let system = "You write behaviour trees for a mobile robot arm, in a compact text form.";
    let objects: Vec<String> = scene
        .objects
        .iter()
        .map(|o| format!("\"{}\"", o.name))
        .collect();
    let user = format!(
        "Nodes you can use (conditions end in ?, actions in !):\n{}\n\
Control nodes: s( ... ) is a Sequence, f( ... ) a Fallback; children separated by spaces.\n\
Objects: {}\nScene: {} {}\n\n\
Example: s( f( \"ball\" in \"bin\"? s( grasp \"ball\"! place \"ball\" in \"bin\"! ) ) )\n\n\
Write one tree that makes these goals hold, in this order: {}\n\
Answer in exactly this format:\nReasoning: <a few sentences>\nTree:\n<the tree on one line>",
        leaf_forms(library),
        objects.join(", "),
        scene.description,
        scene.relative_words,
        goals.join(" ")
    );
    ChatRequest {
        messages: vec![Message::system(system), Message::user(user)],
        temperature: TEMPERATURE,
    }
}

/// The tree in an answer, repaired and validated, or why it is refused.
pub fn parse_tree_answer(answer: &str, library: &NodeLibrary) -> Result<WrittenTree, String> {
    let mut repairs = Vec::new();
    let after = answer.split_once("Tree:").map_or(answer, |(_, t)| t);
    let line = after
        .lines()
        .map(|l| l.trim().trim_matches('`').trim())
        .find(|l| l.starts_with("s(") || l.starts_with("f("))
        .ok_or_else(|| {
            format!(
                "no tree (a line starting with s( or f() in the answer: {}",
                bt_core::text::clip(answer)
            )
        })?
        .to_string();
    if after.contains("```") {
        repairs.push("removed code fences".to_string());
    }
    let open = line.matches('(').count();
    let close = line.matches(')').count();
    let mut text = line.clone();
    if open > close && open - close <= 3 {
        text.push_str(&" )".repeat(open - close));
        repairs.push(format!(
            "closed {} parenthes{}",
            open - close,
            if open - close == 1 { "is" } else { "es" }
        ));
    }
    let origin = Origin::Text("the language model's tree".into());
    let tree = import(&text, library, Format::StringForm, &origin)
        .map_err(|e| format!("refused: {e}"))?
        .tree;
    bt_core::validate::validate(&tree, library).map_err(|e| format!("refused: {e}"))?;
    Ok(WrittenTree { tree, repairs })
}

impl<M: LanguageModel> LlmTreeWriter<M> {
    /// A writer over `model` for trees of `library`.
    pub fn new(model: M, library: NodeLibrary) -> Self {
        LlmTreeWriter { model, library }
    }

    /// A tree for `goals` (string form) in `scene`.
    pub fn write(&mut self, goals: &[String], scene: &SceneInfo) -> Result<WrittenTree, CoreError> {
        let reply = self
            .model
            .complete(&tree_request(goals, &self.library, scene))
            .map_err(|e| CoreError::Method {
                method: "tree writer",
                message: e.to_string(),
            })?;
        parse_tree_answer(&reply.text, &self.library).map_err(|message| CoreError::Method {
            method: "tree writer",
            message,
        })
    }
}

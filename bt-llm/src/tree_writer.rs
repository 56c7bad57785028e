//! A language model writing a whole behaviour tree for the goals: the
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
    /// The behaviours the prompts offer, when the user restricted them.
    skills: Option<NodeLibrary>,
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
pub(crate) fn tree_request(
    goals: &[String],
    library: &NodeLibrary,
    scene: &SceneInfo,
) -> ChatRequest {
    let system = "You write behaviour trees for a mobile robot arm, in a compact text form.";
    let objects = object_names(scene);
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

/// The tree lines of an answer: each line (after "Tree:", "Tree 2:", a number or a code
/// fence) that starts with `s(` or `f(`.
fn tree_lines(answer: &str) -> Vec<String> {
    answer
        .lines()
        .map(|l| {
            let l = l.trim().trim_matches('`').trim();
            let l = match l.split_once(':') {
                Some((head, rest)) if head.to_lowercase().starts_with("tree") => rest.trim(),
                _ => l,
            };
            l.trim_start_matches(|c: char| c.is_ascii_digit() || c == '.' || c == ')')
                .trim()
                .to_string()
        })
        .filter(|l| l.starts_with("s(") || l.starts_with("f("))
        .collect()
}

/// One tree line, repaired where the repair is mechanical and validated.
fn parse_tree_line(line: &str, fenced: bool, library: &NodeLibrary) -> Result<WrittenTree, String> {
    let mut repairs = Vec::new();
    if fenced {
        repairs.push("removed code fences".to_string());
    }
    let open = line.matches('(').count();
    let close = line.matches(')').count();
    let mut text = line.to_string();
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

/// The tree in an answer, repaired and validated, or why it is refused.
pub fn parse_tree_answer(answer: &str, library: &NodeLibrary) -> Result<WrittenTree, String> {
    let after = answer.split_once("Tree:").map_or(answer, |(_, t)| t);
    let line = tree_lines(after).into_iter().next().ok_or_else(|| {
        format!(
            "no tree (a line starting with s( or f() in the answer: {}",
            bt_core::text::clip(answer)
        )
    })?;
    parse_tree_line(&line, after.contains("```"), library)
}

/// Completions an answer proposes: every tree line, parsed, repaired and validated; the
/// refused ones with the reason.
pub(crate) fn parse_completions(
    answer: &str,
    library: &NodeLibrary,
) -> (Vec<WrittenTree>, Vec<String>) {
    let fenced = answer.contains("```");
    let mut trees = Vec::new();
    let mut refused = Vec::new();
    for line in tree_lines(answer) {
        match parse_tree_line(&line, fenced, library) {
            Ok(t) => trees.push(t),
            Err(why) => refused.push(format!("{}: {why}", bt_core::text::clip(&line))),
        }
    }
    if trees.is_empty() && refused.is_empty() {
        refused.push(format!(
            "no tree (a line starting with s( or f() in the answer: {}",
            bt_core::text::clip(answer)
        ));
    }
    (trees, refused)
}

/// The request for additions to the user's `tree` (string form) toward `goals`.
pub(crate) fn completion_request(
    tree: &str,
    goals: &[String],
    library: &NodeLibrary,
    scene: &SceneInfo,
) -> ChatRequest {
    let system = "You help a person edit a behaviour tree for a mobile robot arm. You propose additions to their tree, in a compact text form, without removing anything they wrote.";
    let user = format!(
        "Nodes you can add (conditions end in ?, actions in !):\n{}\n\
Control nodes: s( ... ) is a Sequence, f( ... ) a Fallback; children separated by spaces.\n\
Objects: {}\nScene: {} {}\nGoals: {}\n\n\
The person's tree so far:\n{tree}\n\n\
Propose up to three completed trees that keep every node of theirs, in their order, and add what is missing \
for the goals.\nAnswer in exactly this format:\nReasoning: <a few sentences>\nTree 1: <a tree on one line>\nTree 2: ...",
        leaf_forms(library),
        object_names(scene).join(", "),
        scene.description,
        scene.relative_words,
        if goals.is_empty() {
            "none given".to_string()
        } else {
            goals.join(" ")
        }
    );
    ChatRequest {
        messages: vec![Message::system(system), Message::user(user)],
        temperature: TEMPERATURE,
    }
}

fn object_names(scene: &SceneInfo) -> Vec<String> {
    scene
        .objects
        .iter()
        .map(|o| format!("\"{}\"", o.name))
        .collect()
}

impl<M: LanguageModel> LlmTreeWriter<M> {
    /// A writer over `model` for trees of `library`.
    pub fn new(model: M, library: NodeLibrary) -> Self {
        LlmTreeWriter {
            model,
            library,
            skills: None,
        }
    }

    /// Prompts offer only `skills` (trees are still validated against the whole library,
    /// which the user's own nodes belong to).
    pub fn restrict_to(&mut self, skills: &NodeLibrary) {
        self.skills = Some(skills.clone());
    }

    fn offered(&self) -> &NodeLibrary {
        self.skills.as_ref().unwrap_or(&self.library)
    }

    fn ask(&mut self, request: &ChatRequest) -> Result<String, CoreError> {
        self.model
            .complete(request)
            .map(|r| r.text)
            .map_err(|e| CoreError::Method {
                method: "tree writer",
                message: e.to_string(),
            })
    }

    /// Completions of the user's `tree` (string form) toward `goals`: the valid trees of the
    /// answer, and the refused ones with the reason.
    pub fn complete(
        &mut self,
        tree: &str,
        goals: &[String],
        scene: &SceneInfo,
    ) -> Result<(Vec<WrittenTree>, Vec<String>), CoreError> {
        let request = completion_request(tree, goals, self.offered(), scene);
        let answer = self.ask(&request)?;
        Ok(parse_completions(&answer, &self.library))
    }

    /// A tree for `goals` (string form) in `scene`.
    pub fn write(&mut self, goals: &[String], scene: &SceneInfo) -> Result<WrittenTree, CoreError> {
        let request = tree_request(goals, self.offered(), scene);
        let answer = self.ask(&request)?;
        parse_tree_answer(&answer, &self.library).map_err(|message| CoreError::Method {
            method: "tree writer",
            message,
        })
    }
}

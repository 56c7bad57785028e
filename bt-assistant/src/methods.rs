//! Goal translators and resolvers tried in order: a language model first, the offline
//! parser after it, so a model that is down or answers garbage costs an error event, not
//! the session.

use bt_core::goals::{GoalTranslator, Proposal, Resolver, SceneInfo};
use bt_core::prelude::*;

/// A named goal translator.
pub(crate) type NamedTranslator = (String, Box<dyn GoalTranslator + Send>);
/// A named resolver.
pub(crate) type NamedResolver = (String, Box<dyn Resolver + Send>);

/// Why a method failed: (method, message).
pub(crate) type Failure = (String, String);

/// Tries each translator in turn; returns the first proposal with conditions that the
/// domain's library knows (and the translator's name), and the failures before it.
pub(crate) fn translate_first(
    translators: &mut [NamedTranslator],
    text: &str,
    scene: &SceneInfo,
    library: &NodeLibrary,
    domain: &str,
) -> (Option<(String, Proposal)>, Vec<Failure>) {
    let mut failures = Vec::new();
    for (name, t) in translators.iter_mut() {
        match t.translate(text, scene) {
            Ok(p) if !p.conditions.is_empty() => match fitting(p, library, domain) {
                Ok(p) => return (Some((name.clone(), p)), failures),
                Err(why) => failures.push((name.clone(), why)),
            },
            Ok(p) => failures.push((
                name.clone(),
                format!(
                    "no goal condition in the answer to {:?} ({} line(s) refused, {} not \
                     understood{})",
                    bt_core::text::clip(text),
                    p.rejected.len(),
                    p.unparsed.len(),
                    p.rejected
                        .first()
                        .or(p.unparsed.first())
                        .map(|r| format!(", first {:?}: {}", r.line, r.reason))
                        .unwrap_or_default()
                ),
            )),
            Err(e) => failures.push((name.clone(), e.to_string())),
        }
    }
    (None, failures)
}

/// `p` with each condition that does not fit the domain's library (an unknown behaviour, a
/// value out of its range) moved to `rejected` with the reason, so one bad clause does not
/// lose the goals beside it; an error naming the first reason when none fits.
fn fitting(mut p: Proposal, library: &NodeLibrary, domain: &str) -> Result<Proposal, String> {
    let mut kept = Vec::new();
    let mut first = None;
    for c in std::mem::take(&mut p.conditions) {
        match why_unfit(&c, library, domain) {
            None => kept.push(c),
            Some(why) => {
                let line = BehaviorTree::new(c.clone())
                    .map(|t| export(&t, library, Format::StringForm))
                    .unwrap_or_else(|_| format!("{:?}", c.kind()));
                first.get_or_insert_with(|| why.clone());
                p.rejected
                    .push(bt_core::goals::Rejected { line, reason: why });
            }
        }
    }
    match first {
        Some(why) if kept.is_empty() => Err(why),
        _ => {
            p.conditions = kept;
            Ok(p)
        }
    }
}

/// Why the goal condition `c` does not fit the domain's library, if it does not.
fn why_unfit(c: &Node, library: &NodeLibrary, domain: &str) -> Option<String> {
    let tree = BehaviorTree::new(Node::sequence(vec![c.clone()])).ok()?;
    bt_core::validate::validate(&tree, library).err().map(|e| {
        let behaviours: Vec<&str> = c
            .preorder()
            .iter()
            .filter_map(|n| n.as_leaf().map(|l| l.behavior.as_str()))
            .collect();
        format!("goal {behaviours:?} does not fit the node library of {domain:?}: {e}")
    })
}

/// A [`Resolver`] over several, tried in order; remembers why the earlier ones failed.
#[cfg(feature = "planner")]
pub(crate) struct ResolverChain<'a> {
    pub(crate) resolvers: &'a mut [NamedResolver],
    pub(crate) failures: Vec<Failure>,
}

#[cfg(feature = "planner")]
impl Resolver for ResolverChain<'_> {
    fn resolve(
        &mut self,
        failure: &bt_core::goals::PlanFailure,
        scene: &SceneInfo,
    ) -> Result<Proposal, CoreError> {
        let mut last = None;
        for (name, r) in self.resolvers.iter_mut() {
            match r.resolve(failure, scene) {
                Ok(p) if !p.conditions.is_empty() => return Ok(p),
                Ok(p) => {
                    self.failures.push((
                        name.clone(),
                        format!(
                            "no condition proposed for {} ({})",
                            failure.action.behavior, failure.message
                        ),
                    ));
                    last = Some(Ok(p));
                }
                Err(e) => {
                    self.failures.push((name.clone(), e.to_string()));
                    last = Some(Err(e));
                }
            }
        }
        last.unwrap_or_else(|| {
            Ok(Proposal {
                reasoning: "no resolver".into(),
                ..Proposal::default()
            })
        })
    }
}

/// A language model shared by the translator and the resolver of one session.
#[cfg(feature = "llm")]
pub(crate) struct SharedModel<M>(pub(crate) std::sync::Arc<std::sync::Mutex<M>>);

#[cfg(feature = "llm")]
impl<M: bt_llm::LanguageModel> bt_llm::LanguageModel for SharedModel<M> {
    fn complete(
        &mut self,
        request: &bt_llm::ChatRequest,
    ) -> Result<bt_llm::ChatReply, bt_llm::LlmError> {
        let mut m = self.0.lock().map_err(|_| {
            bt_llm::LlmError::Config("the language model panicked in an earlier call".into())
        })?;
        m.complete(request)
    }
}

/// What a language model does for a session beyond translating and resolving: a whole tree
/// for GP's population, completions of the user's tree, feedback read.
pub(crate) trait EditorModel: Send {
    /// A tree for `goals` (string form).
    fn write(&mut self, goals: &[String], scene: &SceneInfo) -> Result<BehaviorTree, CoreError>;
    /// Completed versions of `tree` (string form), and the refused ones with the reason.
    fn complete(
        &mut self,
        tree: &str,
        goals: &[String],
        scene: &SceneInfo,
    ) -> Result<(Vec<BehaviorTree>, Vec<String>), CoreError>;
    /// What the feedback `text` asks for.
    fn feedback(
        &mut self,
        text: &str,
        goals: &[String],
        scene: &SceneInfo,
    ) -> Result<crate::FeedbackRequest, CoreError>;
    /// Prompts offer only `skills`.
    fn restrict_to(&mut self, skills: &NodeLibrary);
}

/// The [`EditorModel`] over a language model shared with the session's other methods.
#[cfg(feature = "llm")]
pub(crate) struct LlmEditorModel<M> {
    pub(crate) model: SharedModel<M>,
    pub(crate) writer: bt_llm::LlmTreeWriter<SharedModel<M>>,
}

#[cfg(feature = "llm")]
impl<M: bt_llm::LanguageModel + Send> LlmEditorModel<M> {
    pub(crate) fn new(model: &std::sync::Arc<std::sync::Mutex<M>>, library: NodeLibrary) -> Self {
        LlmEditorModel {
            model: SharedModel(model.clone()),
            writer: bt_llm::LlmTreeWriter::new(SharedModel(model.clone()), library),
        }
    }
}

#[cfg(feature = "llm")]
impl<M: bt_llm::LanguageModel + Send> EditorModel for LlmEditorModel<M> {
    fn write(&mut self, goals: &[String], scene: &SceneInfo) -> Result<BehaviorTree, CoreError> {
        self.writer.write(goals, scene).map(|w| w.tree)
    }

    fn complete(
        &mut self,
        tree: &str,
        goals: &[String],
        scene: &SceneInfo,
    ) -> Result<(Vec<BehaviorTree>, Vec<String>), CoreError> {
        let (trees, refused) = self.writer.complete(tree, goals, scene)?;
        Ok((trees.into_iter().map(|w| w.tree).collect(), refused))
    }

    fn feedback(
        &mut self,
        text: &str,
        goals: &[String],
        scene: &SceneInfo,
    ) -> Result<crate::FeedbackRequest, CoreError> {
        use bt_llm::LanguageModel;
        let error = |message: String| CoreError::Method {
            method: "feedback",
            message,
        };
        let request = crate::feedback::feedback_request(text, goals, scene);
        let answer = self
            .model
            .complete(&request)
            .map_err(|e| error(e.to_string()))?;
        crate::feedback::read_answer(&answer.text, scene).map_err(error)
    }

    fn restrict_to(&mut self, skills: &NodeLibrary) {
        self.writer.restrict_to(skills);
    }
}

//! The goal translator and the resolver backed by a language model.

use crate::answer::parse_answer;
use crate::model::LanguageModel;
use crate::prompts::{goal_request, resolve_request};
use bt_core::goals::{GoalTranslator, PlanFailure, Proposal, Resolver, SceneInfo};
use bt_core::prelude::*;

fn llm_error(e: crate::LlmError) -> CoreError {
    CoreError::Parse {
        origin: Origin::Text("language model".into()),
        message: e.to_string(),
    }
}

/// Translates goal text with a language model.
#[derive(Debug)]
pub struct LlmGoalTranslator<M> {
    model: M,
    library: NodeLibrary,
}

impl<M: LanguageModel> LlmGoalTranslator<M> {
    /// A translator over `model` for conditions of `library`.
    pub fn new(model: M, library: NodeLibrary) -> Self {
        LlmGoalTranslator { model, library }
    }
}

impl<M: LanguageModel> GoalTranslator for LlmGoalTranslator<M> {
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let reply = self
            .model
            .complete(&goal_request(text, &self.library, scene))
            .map_err(llm_error)?;
        Ok(parse_answer(&reply.text, &self.library, scene))
    }

    fn restrict_to(&mut self, skills: &NodeLibrary) {
        self.library = skills.clone();
    }
}

/// Resolves failed actions with a language model.
#[derive(Debug)]
pub struct LlmResolver<M> {
    model: M,
    library: NodeLibrary,
}

impl<M: LanguageModel> LlmResolver<M> {
    /// A resolver over `model` for conditions of `library`.
    pub fn new(model: M, library: NodeLibrary) -> Self {
        LlmResolver { model, library }
    }
}

impl<M: LanguageModel> Resolver for LlmResolver<M> {
    fn resolve(&mut self, failure: &PlanFailure, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let reply = self
            .model
            .complete(&resolve_request(failure, &self.library, scene))
            .map_err(llm_error)?;
        Ok(parse_answer(&reply.text, &self.library, scene))
    }

    fn restrict_to(&mut self, skills: &NodeLibrary) {
        self.library = skills.clone();
    }
}

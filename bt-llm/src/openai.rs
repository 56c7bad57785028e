//! An OpenAI-compatible chat-completions client over HTTP (OpenAI with the `tls` feature;
//! Ollama, llama.cpp server and vLLM locally).

use crate::error::LlmError;
use crate::model::{ChatReply, ChatRequest, LanguageModel, Usage};
use serde::Deserialize;
use serde_json::json;
use std::time::Duration;

/// Client settings. The API key is kept out of `Debug` output and every error message.
#[derive(Clone, PartialEq)]
pub struct OpenAiConfig {
    /// Base URL up to the API version, e.g. `https://api.openai.com/v1` or
    /// `http://127.0.0.1:11434/v1`.
    pub base_url: String,
    /// Model name.
    pub model: String,
    /// Bearer token, if the server needs one.
    pub api_key: Option<String>,
    /// `OpenAI-Organization` header.
    pub organization: Option<String>,
    /// Extra headers (name, value).
    pub headers: Vec<(String, String)>,
    /// Whole-request timeout (default 60 s).
    pub timeout: Duration,
    /// Retries after HTTP 429 and 5xx (default 3).
    pub retries: u32,
    /// First backoff delay, doubled after each retry (default 1 s).
    pub backoff: Duration,
}

impl std::fmt::Debug for OpenAiConfig {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OpenAiConfig")
            .field("base_url", &self.base_url)
            .field("model", &self.model)
            .field("api_key", &self.api_key.as_ref().map(|_| "<redacted>"))
            .field("organization", &self.organization)
            .field(
                "headers",
                &self.headers.iter().map(|(k, _)| k).collect::<Vec<_>>(),
            )
            .field("timeout", &self.timeout)
            .field("retries", &self.retries)
            .finish()
    }
}

impl OpenAiConfig {
    /// Settings for a server and model, with the defaults above.
    pub fn new(base_url: &str, model: &str) -> Self {
        OpenAiConfig {
            base_url: base_url.trim_end_matches('/').to_string(),
            model: model.to_string(),
            api_key: None,
            organization: None,
            headers: Vec::new(),
            timeout: Duration::from_secs(60),
            retries: 3,
            backoff: Duration::from_secs(1),
        }
    }

    /// From `BETR_LLM_BASE_URL`, `BETR_LLM_MODEL` and `OPENAI_API_KEY` (and optionally
    /// `OPENAI_ORGANIZATION`); `None` when no base URL or model is set.
    pub fn from_env() -> Option<Self> {
        let var = |k: &str| std::env::var(k).ok().filter(|v| !v.trim().is_empty());
        let mut c = OpenAiConfig::new(&var("BETR_LLM_BASE_URL")?, &var("BETR_LLM_MODEL")?);
        c.api_key = var("OPENAI_API_KEY");
        c.organization = var("OPENAI_ORGANIZATION");
        Some(c)
    }
}

/// The HTTP client.
#[derive(Debug)]
pub struct OpenAiClient {
    config: OpenAiConfig,
    agent: ureq::Agent,
}

#[derive(Deserialize)]
struct Response {
    choices: Vec<Choice>,
    #[serde(default)]
    usage: Option<ResponseUsage>,
}

#[derive(Deserialize)]
struct Choice {
    message: ChoiceMessage,
}

#[derive(Deserialize)]
struct ChoiceMessage {
    #[serde(default)]
    content: Option<String>,
}

#[derive(Deserialize)]
struct ResponseUsage {
    #[serde(default)]
    prompt_tokens: u64,
    #[serde(default)]
    completion_tokens: u64,
}

fn excerpt(s: &str) -> String {
    let t: String = s.chars().take(200).collect();
    if s.chars().count() > 200 {
        format!("{t}...")
    } else {
        t
    }
}

impl OpenAiClient {
    /// A client; checks that the base URL and model are set.
    pub fn new(config: OpenAiConfig) -> Result<Self, LlmError> {
        if !(config.base_url.starts_with("http://") || config.base_url.starts_with("https://")) {
            return Err(LlmError::Config(format!(
                "base URL {:?} must start with http:// or https://",
                config.base_url
            )));
        }
        if config.model.trim().is_empty() {
            return Err(LlmError::Config("no model name".into()));
        }
        let agent: ureq::Agent = ureq::Agent::config_builder()
            .timeout_global(Some(config.timeout))
            .http_status_as_error(false)
            .build()
            .into();
        Ok(OpenAiClient { config, agent })
    }

    /// `text` with every secret the client sends (the API key, the organisation, extra
    /// header values) replaced by `<redacted>`, so that a server that echoes the request
    /// cannot put them into messages, logs or recordings. Secrets shorter than 4 characters
    /// are left alone: replacing them would mangle ordinary text.
    fn redact(&self, text: &str) -> String {
        let secrets = self
            .config
            .api_key
            .iter()
            .chain(&self.config.organization)
            .chain(self.config.headers.iter().map(|(_, v)| v))
            .filter(|s| s.chars().count() >= 4);
        secrets.fold(text.to_string(), |t, s| t.replace(s.as_str(), "<redacted>"))
    }

    fn url(&self) -> String {
        format!("{}/chat/completions", self.config.base_url)
    }

    fn once(&self, request: &ChatRequest) -> Result<ChatReply, (LlmError, bool)> {
        let url = self.url();
        let body = json!({ "model": self.config.model, "messages": request.messages, "temperature": request.temperature });
        let mut req = self
            .agent
            .post(&url)
            .header("Content-Type", "application/json");
        if let Some(key) = &self.config.api_key {
            req = req.header("Authorization", &format!("Bearer {key}"));
        }
        if let Some(org) = &self.config.organization {
            req = req.header("OpenAI-Organization", org);
        }
        for (k, v) in &self.config.headers {
            req = req.header(k, v);
        }
        // A transport failure (no retry): a timeout, or anything else ureq reports.
        let transport = |e: ureq::Error| match e {
            ureq::Error::Timeout(_) => (
                LlmError::Timeout {
                    url: url.clone(),
                    seconds: self.config.timeout.as_secs_f64(),
                },
                false,
            ),
            e => (
                LlmError::Transport {
                    url: url.clone(),
                    message: self.redact(&e.to_string()),
                },
                false,
            ),
        };
        let mut resp = req.send_json(&body).map_err(transport)?;
        let status = resp.status().as_u16();
        let text = resp.body_mut().read_to_string().map_err(transport)?;
        // Whatever the status: an error body, an excerpt and an answer alike.
        let text = self.redact(&text);
        if status != 200 {
            let detail = match status {
                401 | 403 => "unauthorized: check OPENAI_API_KEY".to_string(),
                _ => excerpt(&text),
            };
            let retry = status == 429 || (500..600).contains(&status);
            return Err((
                LlmError::Status {
                    url,
                    status,
                    detail,
                },
                retry,
            ));
        }
        let parsed: Response = serde_json::from_str(&text).map_err(|e| {
            (
                LlmError::Malformed {
                    url: url.clone(),
                    message: format!("{e}; body starts {:?}", excerpt(&text)),
                },
                false,
            )
        })?;
        let content = parsed
            .choices
            .into_iter()
            .next()
            .and_then(|c| c.message.content)
            .ok_or_else(|| {
                (
                    LlmError::Malformed {
                        url: url.clone(),
                        message: "no choices[0].message.content".into(),
                    },
                    false,
                )
            })?;
        let usage = parsed.usage.map_or_else(Usage::default, |u| Usage {
            prompt_tokens: u.prompt_tokens,
            completion_tokens: u.completion_tokens,
        });
        Ok(ChatReply {
            text: content,
            usage,
        })
    }
}

impl LanguageModel for OpenAiClient {
    fn complete(&mut self, request: &ChatRequest) -> Result<ChatReply, LlmError> {
        let mut delay = self.config.backoff;
        let mut attempt = 0;
        loop {
            match self.once(request) {
                Ok(r) => return Ok(r),
                Err((e, retry)) if retry && attempt < self.config.retries => {
                    let _ = e;
                    std::thread::sleep(delay);
                    delay = delay.saturating_mul(2);
                    attempt += 1;
                }
                Err((e, _)) => return Err(e),
            }
        }
    }
}

#![doc = include_str!("../../README.md")]
//! (The workspace README above is compiled and run as this crate's doc test.)

use bt_core::prelude::*;

/// The guide's examples (docs/guide.md), compiled and run as doc tests like the README's.
#[doc = include_str!("../../docs/guide.md")]
pub mod guide {}

/// The shipped reference solution of `task` (`bt-sim/tasks/solutions/TASK.bt`).
pub fn solution(task: &str) -> BehaviorTree {
    let path = format!(
        "{}/../bt-sim/tasks/solutions/{task}.bt",
        env!("CARGO_MANIFEST_DIR")
    );
    study_tree(&std::fs::read_to_string(path).expect("a shipped solution"))
}

/// A tree of the study's library from its string form: the integration tests' shorthand
/// (it panics on text that does not import).
pub fn study_tree(text: &str) -> BehaviorTree {
    import(
        text,
        &NodeLibrary::study(),
        Format::StringForm,
        &Origin::Code,
    )
    .expect("the test's string-form tree imports")
    .tree
}

/// An OpenAI-compatible chat server on 127.0.0.1 for tests: each request's prompt (the
/// messages' contents, joined) is recorded and answered by `answer`; stops when dropped.
pub struct ChatServer {
    /// The base URL to configure the client with (`http://127.0.0.1:PORT/v1`).
    pub url: String,
    prompts: std::sync::Arc<std::sync::Mutex<Vec<String>>>,
    stop: std::sync::Arc<std::sync::atomic::AtomicBool>,
    handle: Option<std::thread::JoinHandle<()>>,
}

impl ChatServer {
    /// Starts the server; `answer` maps a prompt to the model's reply.
    pub fn start(answer: impl Fn(&str) -> String + Send + 'static) -> Self {
        use std::sync::atomic::Ordering;
        let server = tiny_http::Server::http("127.0.0.1:0").expect("a port on 127.0.0.1");
        let addr = server.server_addr().to_ip().expect("an IP address");
        let url = format!("http://{addr}/v1");
        let prompts = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
        let stop = std::sync::Arc::new(std::sync::atomic::AtomicBool::new(false));
        let (seen, stopped) = (prompts.clone(), stop.clone());
        let handle = std::thread::spawn(move || {
            while !stopped.load(Ordering::SeqCst) {
                let Ok(Some(mut req)) = server.recv_timeout(std::time::Duration::from_millis(50))
                else {
                    continue;
                };
                let mut body = String::new();
                let _ = std::io::Read::read_to_string(req.as_reader(), &mut body);
                let request: serde_json::Value = serde_json::from_str(&body).unwrap_or_default();
                let prompt = request["messages"]
                    .as_array()
                    .map(|m| {
                        m.iter()
                            .filter_map(|m| m["content"].as_str())
                            .collect::<Vec<_>>()
                            .join("\n")
                    })
                    .unwrap_or_default();
                let reply = answer(&prompt);
                if let Ok(mut p) = seen.lock() {
                    p.push(prompt);
                }
                let body = serde_json::json!({"choices": [{"message": {"role": "assistant", "content": reply}}]});
                let json = tiny_http::Header::from_bytes("Content-Type", "application/json")
                    .expect("a valid header");
                let _ = req
                    .respond(tiny_http::Response::from_string(body.to_string()).with_header(json));
            }
        });
        ChatServer {
            url,
            prompts,
            stop,
            handle: Some(handle),
        }
    }

    /// The prompts received so far, in order.
    pub fn prompts(&self) -> Vec<String> {
        self.prompts.lock().map(|p| p.clone()).unwrap_or_default()
    }

    /// A client of this server that gives up after two seconds, without retries.
    pub fn client(&self) -> bt_llm::OpenAiClient {
        let mut config = bt_llm::OpenAiConfig::new(&self.url, "test-model");
        config.timeout = std::time::Duration::from_secs(2);
        config.retries = 0;
        bt_llm::OpenAiClient::new(config).expect("a valid client configuration")
    }
}

impl Drop for ChatServer {
    fn drop(&mut self) {
        self.stop.store(true, std::sync::atomic::Ordering::SeqCst);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// The session's events up to the first `finished` (of `run`, when given); fails the test
/// when none comes within two minutes.
pub fn until_finished<D: bt_assistant::Domain>(
    s: &bt_assistant::Session<D>,
    run: Option<bt_assistant::RunId>,
) -> Vec<bt_assistant::Event> {
    use bt_assistant::Event;
    let mut seen = Vec::new();
    let start = std::time::Instant::now();
    while start.elapsed() < std::time::Duration::from_secs(120) {
        let Some(e) = s.next_event(std::time::Duration::from_millis(100)) else {
            continue;
        };
        let done = matches!(&e, Event::Finished { run: r, .. } if run.is_none_or(|run| *r == run));
        seen.push(e);
        if done {
            return seen;
        }
    }
    let finished = false;
    assert!(finished, "no finished event within 120 s; saw {seen:?}");
    seen
}

/// The tree of the first `planned` event among `events`.
pub fn planned_tree(events: &[bt_assistant::Event]) -> Option<bt_core::prelude::BehaviorTree> {
    events.iter().find_map(|e| match e {
        bt_assistant::Event::Planned { tree, .. } => Some(tree.clone()),
        _ => None,
    })
}

/// The events of a session on shipped task `task` that plans the task's own sentence and
/// stops after one evaluation: the assistant's plan, as the planner alone leaves it.
pub fn plan_task_sentence(task: &str) -> Vec<bt_assistant::Event> {
    let s = bt_assistant::Session::start(
        task,
        bt_assistant::Settings {
            budget: Budget::default().evaluations(1),
            ..bt_assistant::Settings::default()
        },
    )
    .expect("a session on a shipped task starts");
    let sentence = bt_sim::Scene::task(task)
        .expect("a shipped task loads")
        .goal_text;
    s.set_goals_text(&sentence)
        .expect("a shipped task's sentence translates");
    let events = until_finished(&s, None);
    s.close();
    events
}

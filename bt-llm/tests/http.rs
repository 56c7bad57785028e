//! The chat-completions client against a real HTTP server on 127.0.0.1 that the test starts:
//! a good answer, a slow answer past the timeout, 500 then success, 429 then success, 401,
//! malformed JSON and an answer in the wrong format. Each gives the documented result.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::goals::{GoalTranslator, SceneInfo, SceneObject};
use bt_core::prelude::NodeLibrary;
use bt_llm::{
    ChatRequest, LanguageModel, LlmError, LlmGoalTranslator, Message, OpenAiClient, OpenAiConfig,
    Recorder, Replayer,
};
use std::sync::mpsc;
use std::thread;
use std::time::Duration;

/// What the server does with one request.
#[derive(Clone)]
enum Reply {
    Ok(String),
    Status(u16, String),
    Raw(String),
    Slow(Duration, String),
    /// Answers with this status, quoting the request's Authorization header in the body (a
    /// chat answer for 200).
    Echo(u16),
}

/// What the server saw of one request.
#[derive(Debug)]
struct Seen {
    authorization: Option<String>,
    organization: Option<String>,
    body: serde_json::Value,
}

fn chat_json(content: &str) -> String {
    serde_json::json!({"choices": [{"message": {"role": "assistant", "content": content}}], "usage": {"prompt_tokens": 12, "completion_tokens": 5}}).to_string()
}

/// Serves `replies` in order, one per request, then stops; each wait is bounded so a test
/// can never hang.
fn serve(replies: Vec<Reply>) -> (String, mpsc::Receiver<Seen>, thread::JoinHandle<()>) {
    let server = tiny_http::Server::http("127.0.0.1:0").unwrap();
    let port = server.server_addr().to_ip().unwrap().port();
    let (tx, rx) = mpsc::channel();
    let handle = thread::spawn(move || {
        for reply in replies {
            let Ok(Some(mut req)) = server.recv_timeout(Duration::from_secs(10)) else {
                return;
            };
            let header = |name: &'static str| {
                req.headers()
                    .iter()
                    .find(|h| h.field.equiv(name))
                    .map(|h| h.value.to_string())
            };
            let (authorization, organization) =
                (header("Authorization"), header("OpenAI-Organization"));
            let mut body = String::new();
            let _ = req.as_reader().read_to_string(&mut body);
            let _ = tx.send(Seen {
                authorization,
                organization,
                body: serde_json::from_str(&body).unwrap_or_default(),
            });
            let json = "Content-Type: application/json"
                .parse::<tiny_http::Header>()
                .unwrap();
            let response = match reply {
                Reply::Ok(content) => {
                    tiny_http::Response::from_string(chat_json(&content)).with_header(json)
                }
                Reply::Status(code, body) => {
                    tiny_http::Response::from_string(body).with_status_code(code)
                }
                Reply::Raw(body) => tiny_http::Response::from_string(body).with_header(json),
                Reply::Echo(200) => tiny_http::Response::from_string(chat_json(&format!(
                    "you sent {}",
                    authorization_echo(&req)
                )))
                .with_header(json),
                Reply::Echo(code) => tiny_http::Response::from_string(format!(
                    "{{\"error\": \"bad request with Authorization: {}\"}}",
                    authorization_echo(&req)
                ))
                .with_status_code(code),
                Reply::Slow(wait, content) => {
                    thread::sleep(wait);
                    tiny_http::Response::from_string(chat_json(&content)).with_header(json)
                }
            };
            let _ = req.respond(response);
        }
    });
    (format!("http://127.0.0.1:{port}/v1"), rx, handle)
}

fn authorization_echo(req: &tiny_http::Request) -> String {
    req.headers()
        .iter()
        .find(|h| h.field.equiv("Authorization"))
        .map_or_else(String::new, |h| h.value.to_string())
}

fn client(url: &str) -> OpenAiClient {
    let mut c = OpenAiConfig::new(url, "test-model");
    c.api_key = Some("sk-secret-test-key".into());
    c.organization = Some("org-test".into());
    c.timeout = Duration::from_millis(1500);
    c.retries = 2;
    c.backoff = Duration::from_millis(10);
    OpenAiClient::new(c).unwrap()
}

fn request() -> ChatRequest {
    ChatRequest {
        messages: vec![Message::system("be brief"), Message::user("hello")],
        temperature: 0.1,
    }
}

#[test]
fn a_good_answer_and_what_the_server_saw() {
    let (url, seen, h) = serve(vec![Reply::Ok("hi there".into())]);
    let reply = client(&url).complete(&request()).unwrap();
    assert_eq!(reply.text, "hi there");
    assert_eq!(
        (reply.usage.prompt_tokens, reply.usage.completion_tokens),
        (12, 5)
    );
    let s = seen.recv_timeout(Duration::from_secs(5)).unwrap();
    assert_eq!(
        s.authorization.as_deref(),
        Some("Bearer sk-secret-test-key")
    );
    assert_eq!(s.organization.as_deref(), Some("org-test"));
    assert_eq!(s.body["model"], "test-model");
    assert_eq!(s.body["temperature"], 0.1);
    assert_eq!(s.body["messages"][1]["content"], "hello");
    h.join().unwrap();
}

#[test]
fn a_slow_answer_times_out() {
    let (url, _seen, h) = serve(vec![Reply::Slow(Duration::from_secs(3), "late".into())]);
    let e = client(&url).complete(&request()).unwrap_err();
    assert!(matches!(e, LlmError::Timeout { .. }), "{e:?}");
    assert!(e.to_string().contains("no answer within 1.5 s"));
    h.join().unwrap();
}

#[test]
fn server_errors_and_rate_limits_are_retried() {
    let (url, seen, h) = serve(vec![
        Reply::Status(500, "boom".into()),
        Reply::Status(429, "slow down".into()),
        Reply::Ok("third time".into()),
    ]);
    assert_eq!(
        client(&url).complete(&request()).unwrap().text,
        "third time"
    );
    assert_eq!(seen.try_iter().count(), 3);
    h.join().unwrap();
    // Retries run out: the last status is reported, with the start of the body.
    let (url, _seen, h) = serve(vec![Reply::Status(503, "down".into()); 3]);
    let e = client(&url).complete(&request()).unwrap_err();
    assert_eq!(
        e,
        LlmError::Status {
            url: format!("{url}/chat/completions"),
            status: 503,
            detail: "down".into()
        }
    );
    h.join().unwrap();
}

#[test]
fn unauthorized_is_not_retried_and_never_shows_the_key() {
    let (url, seen, h) = serve(vec![Reply::Status(
        401,
        "invalid key sk-secret-test-key".into(),
    )]);
    let c = client(&url);
    let mut c2 = c;
    let e = c2.complete(&request()).unwrap_err();
    assert!(matches!(e, LlmError::Status { status: 401, .. }), "{e:?}");
    let text = format!("{e} {e:?} {c2:?}");
    assert!(!text.contains("sk-secret"), "{text}");
    assert!(text.contains("check OPENAI_API_KEY"));
    assert_eq!(seen.try_iter().count(), 1);
    h.join().unwrap();
}

#[test]
fn malformed_json_is_an_error_with_the_body() {
    let (url, _seen, h) = serve(vec![
        Reply::Raw("{\"choices\": [oops".into()),
        Reply::Raw("{\"choices\": []}".into()),
    ]);
    let mut c = client(&url);
    let e = c.complete(&request()).unwrap_err();
    assert!(
        matches!(&e, LlmError::Malformed { message, .. } if message.contains("oops")),
        "{e:?}"
    );
    let e = c.complete(&request()).unwrap_err();
    assert!(
        e.to_string().contains("no choices[0].message.content"),
        "{e}"
    );
    h.join().unwrap();
}

fn scene() -> SceneInfo {
    let obj = |name: &str, movable, container| SceneObject {
        name: name.into(),
        movable,
        container,
        position: [0.0; 3],
        half_extents: [0.03; 3],
    };
    SceneInfo {
        objects: vec![obj("red cube", true, false), obj("bowl", false, true)],
        right: [0.0, 1.0],
        front: [1.0, 0.0],
        ..SceneInfo::default()
    }
}

#[test]
fn an_answer_in_the_wrong_format_is_rejected_line_by_line_and_recorded() {
    let answer = "Sure! Here you go:\n1. \"red cube\" in \"bowl\"\n- put the cube somewhere nice\n* \"blue cube\" in \"bowl\"?";
    let (url, _seen, h) = serve(vec![Reply::Ok(answer.into())]);
    let dir = std::env::temp_dir().join(format!("betr-llm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("exchanges.jsonl");
    let _ = std::fs::remove_file(&path);
    let mut t = LlmGoalTranslator::new(Recorder::new(client(&url), &path), NodeLibrary::study());
    let p = t
        .translate("put the red cube in the bowl", &scene())
        .unwrap();
    assert_eq!(
        p.conditions.len(),
        1,
        "the numbered line without '?' is still a condition"
    );
    let reasons: Vec<(&str, &str)> = p
        .rejected
        .iter()
        .map(|r| (r.line.as_str(), r.reason.as_str()))
        .collect();
    assert_eq!(reasons.len(), 3, "{reasons:?}");
    assert!(
        reasons[0].1.contains("of the node library matches"),
        "{reasons:?}"
    );
    assert!(
        reasons[1]
            .1
            .contains("no condition of the node library matches"),
        "{reasons:?}"
    );
    assert!(
        reasons[2]
            .1
            .contains("\"blue cube\" is not an object of the scene"),
        "{reasons:?}"
    );
    h.join().unwrap();
    // The recording answers the same request again, without a server.
    let mut t = LlmGoalTranslator::new(Replayer::from_path(&path).unwrap(), NodeLibrary::study());
    assert_eq!(
        t.translate("put the red cube in the bowl", &scene())
            .unwrap(),
        p
    );
    let e = t.translate("something else", &scene()).unwrap_err();
    assert!(
        e.to_string().contains("has no answer for the request"),
        "{e}"
    );
}

#[test]
fn configuration_errors_and_the_environment() {
    assert!(
        OpenAiClient::new(OpenAiConfig::new("ftp://x", "m"))
            .is_err_and(|e| e.to_string().contains("must start with http"))
    );
    assert!(OpenAiClient::new(OpenAiConfig::new("http://x", " ")).is_err());
    let mut c = OpenAiConfig::new("http://127.0.0.1:9/v1/", "m");
    c.api_key = Some("sk-do-not-print".into());
    assert!(!format!("{c:?}").contains("sk-do-not-print"));
    assert_eq!(c.base_url, "http://127.0.0.1:9/v1");
}

/// A server that echoes the request (a 400 quoting the Authorization
/// header, a 500 excerpt, an answer) never gets the key into an error, a reply or a
/// recording.
#[test]
fn an_echoing_server_never_shows_the_key() {
    let (url, _seen, h) = serve(vec![
        Reply::Echo(400),
        Reply::Echo(500),
        Reply::Echo(500),
        Reply::Echo(500),
        Reply::Echo(200),
    ]);
    let mut c = client(&url);
    let e = c.complete(&request()).unwrap_err();
    assert!(matches!(e, LlmError::Status { status: 400, .. }), "{e:?}");
    let text = format!("{e} {e:?}");
    assert!(!text.contains("sk-secret"), "{text}");
    assert!(text.contains("<redacted>"), "{text}");
    // Three 500s exhaust the retries; the last one's excerpt is redacted too.
    let e = c.complete(&request()).unwrap_err();
    assert!(!format!("{e} {e:?}").contains("sk-secret"), "{e}");
    let file = std::env::temp_dir().join(format!("betr_echo_{}.jsonl", std::process::id()));
    let mut recorder = Recorder::new(c, &file);
    let reply = recorder.complete(&request()).unwrap();
    assert!(!reply.text.contains("sk-secret"), "{}", reply.text);
    let recorded = std::fs::read_to_string(&file).unwrap();
    assert!(!recorded.contains("sk-secret"), "{recorded}");
    let _ = std::fs::remove_file(&file);
    h.join().unwrap();
}

//! The editor server's trust boundary, probed as a hostile page and a careless client
//! would: foreign `Origin` and `Host`, file paths as tasks, secrets in malformed scene
//! files, more sessions than the cap, a 10 MB frame, a `cancel` behind a 60 KB goal
//! text; and every module of the page served. Each probe runs against a real server on
//! 127.0.0.1 with a tungstenite client.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_assistant::protocol::StudyOptions;
use bt_examples::editor::run;
use bt_examples::editor_guard::{Limits, Shared};
use futures_util::{SinkExt, StreamExt};
use serde_json::{Value, json};
use std::io::{Read, Write};
use std::time::{Duration, Instant};
use tokio_tungstenite::tungstenite::client::IntoClientRequest;
use tokio_tungstenite::tungstenite::{Error as WsError, Message};

type Socket =
    tokio_tungstenite::WebSocketStream<tokio_tungstenite::MaybeTlsStream<tokio::net::TcpStream>>;

/// A server on a free port of 127.0.0.1; its port.
async fn server(shared: Shared) -> u16 {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let port = listener.local_addr().unwrap().port();
    tokio::spawn(run(listener, shared));
    port
}

/// Opens `/ws` with these headers (`Host` replaces the client's own).
async fn open(port: u16, headers: &[(&str, &str)]) -> Result<Socket, WsError> {
    let mut request = format!("ws://127.0.0.1:{port}/ws")
        .into_client_request()
        .unwrap();
    for (name, value) in headers {
        request.headers_mut().insert(
            axum::http::HeaderName::from_bytes(name.as_bytes()).unwrap(),
            value.parse().unwrap(),
        );
    }
    tokio_tungstenite::connect_async(request)
        .await
        .map(|(socket, _)| socket)
}

/// The status and body of a refused handshake.
fn refused(result: Result<Socket, WsError>) -> (u16, String) {
    match result {
        Err(WsError::Http(response)) => (
            response.status().as_u16(),
            String::from_utf8_lossy(response.body().as_deref().unwrap_or_default()).into_owned(),
        ),
        Err(other) => panic!("refused with {other}, not an HTTP status"),
        Ok(_) => panic!("accepted"),
    }
}

/// Sends a request and reads frames until its reply; the frames before it are returned too.
async fn call(socket: &mut Socket, id: u64, request: Value) -> (Value, Vec<Value>) {
    let mut request = request;
    request["id"] = id.into();
    socket
        .send(Message::Text(request.to_string().into()))
        .await
        .unwrap();
    until_reply(socket, id).await
}

async fn until_reply(socket: &mut Socket, id: u64) -> (Value, Vec<Value>) {
    let mut before = Vec::new();
    loop {
        let frame = tokio::time::timeout(Duration::from_secs(60), socket.next())
            .await
            .expect("a reply within 60 s")
            .expect("the socket stays open")
            .unwrap();
        let Message::Text(text) = frame else { continue };
        let v: Value = serde_json::from_str(&text).unwrap();
        if v["reply"] == json!(id) {
            return (v, before);
        }
        before.push(v);
    }
}

/// A raw HTTP/1.1 GET with this `Host`: the response, lower-cased.
async fn get(port: u16, path: &str, host: &str) -> String {
    let request = format!("GET {path} HTTP/1.1\r\nHost: {host}\r\nConnection: close\r\n\r\n");
    tokio::task::spawn_blocking(move || {
        let mut s = std::net::TcpStream::connect(("127.0.0.1", port)).unwrap();
        s.write_all(request.as_bytes()).unwrap();
        let mut out = String::new();
        s.read_to_string(&mut out).unwrap();
        out.to_ascii_lowercase()
    })
    .await
    .unwrap()
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn only_the_editors_own_origin_and_host_are_answered() {
    let allowed = "https://front.example:9443".to_string();
    let port = server(Shared::new(
        Limits::default(),
        vec![allowed.clone()],
        StudyOptions::default(),
    ))
    .await;
    let own = format!("http://127.0.0.1:{port}");
    let own_name = format!("http://localhost:{port}");
    let accepted: [&[(&str, &str)]; 4] = [
        &[("origin", &own)],
        &[("origin", &own_name)],
        &[("origin", &allowed)],
        // No Origin: a program, not a page.
        &[],
    ];
    for headers in accepted {
        let mut socket = open(port, headers)
            .await
            .unwrap_or_else(|e| panic!("{headers:?}: {e}"));
        let (hello, _) = call(&mut socket, 1, json!({"cmd": "hello"})).await;
        assert_eq!(hello["ok"], true, "{headers:?}");
    }
    let rebinding = format!("rebind.evil.example:{port}");
    let foreign: [(&[(&str, &str)], &str); 5] = [
        (&[("origin", "http://evil.example")], "http://evil.example"),
        (&[("origin", "null")], "\"null\""),
        // The right host on another port is another site.
        (&[("origin", "http://127.0.0.1:1")], "127.0.0.1:1"),
        (&[("host", &rebinding)], "DNS rebinding"),
        (
            &[
                ("host", &rebinding),
                ("origin", "http://rebind.evil.example"),
            ],
            "DNS rebinding",
        ),
    ];
    for (headers, named) in foreign {
        let (status, body) = refused(open(port, headers).await);
        assert_eq!(status, 403, "{headers:?}: {body}");
        assert!(body.contains(named), "{headers:?}: {body}");
    }
    // The page and /status check the Host too, and carry the security headers.
    let page = get(port, "/", &format!("127.0.0.1:{port}")).await;
    assert!(page.starts_with("http/1.1 200"), "{page}");
    for header in [
        "content-security-policy: default-src 'none'; script-src 'self'",
        "frame-ancestors 'none'",
        "x-content-type-options: nosniff",
        "referrer-policy: no-referrer",
    ] {
        assert!(page.contains(header), "{header} missing: {page}");
    }
    assert!(
        get(port, "/status", &rebinding)
            .await
            .starts_with("http/1.1 403")
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_task_is_a_name_never_a_path_and_malformed_files_keep_their_secrets() {
    let dir = tempfile::tempdir().unwrap();
    let files = [
        ("creds_string.json", r#""sk-FAKE-JSON-SECRET-5678""#),
        (
            "creds_field.json",
            r#"{"name": "sk-FAKE-JSON-SECRET-5678", "objects": 5}"#,
        ),
        ("creds.toml", "api_token = \"sk-FAKE-SECRET-1234\"\n"),
        ("creds_broken.toml", "name = \"sk-FAKE-SECRET-1234\nx = 1\n"),
        (
            "creds_enum.json",
            r#"{"objects": [{"shape": "sk-FAKE-JSON-SECRET-5678"}]}"#,
        ),
    ];
    for (name, text) in files {
        std::fs::write(dir.path().join(name), text).unwrap();
    }
    std::fs::write(dir.path().join("secret.txt"), "sk-FAKE-TXT").unwrap();
    let study = StudyOptions {
        scene_dirs: vec![dir.path().to_path_buf()],
        language_model: false,
    };
    let port = server(Shared::new(Limits::default(), Vec::new(), study)).await;
    let mut socket = open(port, &[]).await.unwrap();
    let (hello, _) = call(&mut socket, 1, json!({"cmd": "hello"})).await;
    let tasks = hello["tasks"].as_array().unwrap();
    assert!(tasks.contains(&json!("creds")), "{tasks:?}");
    assert!(
        !tasks.contains(&json!("secret")),
        "only .json and .toml: {tasks:?}"
    );
    // A path, existing or not, inside the directory or outside: one message.
    let existing = dir.path().join("creds.toml").display().to_string();
    let paths = [
        existing.as_str(),
        "/etc/passwd",
        "/no/such/file.json",
        "../creds",
        "creds.toml",
    ];
    let mut messages = Vec::new();
    for (k, path) in paths.iter().enumerate() {
        let (r, _) = call(
            &mut socket,
            10 + k as u64,
            json!({"cmd": "start", "task": path}),
        )
        .await;
        assert_eq!(r["ok"], false, "{path}");
        let m = r["error"]["message"]
            .as_str()
            .unwrap()
            .replace(path, "PATH");
        assert!(m.contains("unknown task \"PATH\""), "{m}");
        messages.push(m);
    }
    assert!(messages.windows(2).all(|w| w[0] == w[1]), "{messages:#?}");
    // Malformed files by name: the error names the file and the field, never the value.
    let mut seen = Vec::new();
    for (k, name) in [
        "creds_string",
        "creds_field",
        "creds",
        "creds_broken",
        "creds_enum",
    ]
    .iter()
    .enumerate()
    {
        let (r, before) = call(
            &mut socket,
            20 + k as u64,
            json!({"cmd": "start", "task": name}),
        )
        .await;
        assert_eq!(r["ok"], false, "{name}: {r}");
        let m = r["error"]["message"].as_str().unwrap();
        assert!(m.contains(&format!("scene file {name}")), "{m}");
        assert!(
            !m.contains(&dir.path().display().to_string()),
            "the server's paths: {m}"
        );
        seen.push(r.to_string());
        seen.extend(before.iter().map(Value::to_string));
    }
    let (close, after) = call(&mut socket, 30, json!({"cmd": "close"})).await;
    seen.push(close.to_string());
    seen.extend(after.iter().map(Value::to_string));
    for line in &seen {
        assert!(!line.contains("sk-FAKE"), "a secret in {line}");
    }
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn the_session_cap_refuses_with_a_reason_and_frees_its_slot_on_close() {
    let shared = Shared::new(
        Limits {
            sessions: 2,
            per_origin: 2,
        },
        Vec::new(),
        StudyOptions::default(),
    );
    let port = server(shared.clone()).await;
    let first = open(port, &[]).await.unwrap();
    let mut second = open(port, &[]).await.unwrap();
    let mut third = open(port, &[]).await.unwrap();
    let refusal = third.next().await.unwrap().unwrap();
    let refusal: Value = serde_json::from_str(refusal.to_text().unwrap()).unwrap();
    assert_eq!(refusal["error"]["kind"], "busy", "{refusal}");
    let Some(Ok(Message::Close(Some(frame)))) = third.next().await else {
        panic!("a close frame");
    };
    assert_eq!(u16::from(frame.code), 1013);
    assert!(frame.reason.contains("--max-sessions"), "{}", frame.reason);
    // The two admitted work; closing one frees its place for a new socket.
    assert_eq!(
        call(&mut second, 1, json!({"cmd": "hello"})).await.0["ok"],
        true
    );
    drop(first);
    let start = Instant::now();
    while shared.sessions() != 1 {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "the slot was not freed"
        );
        tokio::time::sleep(Duration::from_millis(50)).await;
    }
    let mut fourth = open(port, &[]).await.unwrap();
    assert_eq!(
        call(&mut fourth, 1, json!({"cmd": "hello"})).await.0["ok"],
        true
    );

    // One origin may hold fewer than the server.
    let shared = Shared::new(
        Limits {
            sessions: 4,
            per_origin: 1,
        },
        Vec::new(),
        StudyOptions::default(),
    );
    let port = server(shared).await;
    let own = format!("http://127.0.0.1:{port}");
    let _page = open(port, &[("origin", &own)]).await.unwrap();
    let _program = open(port, &[]).await.unwrap();
    let mut again = open(port, &[("origin", &own)]).await.unwrap();
    let refusal = again.next().await.unwrap().unwrap();
    assert!(
        refusal
            .to_text()
            .unwrap()
            .contains("--max-sessions-per-origin"),
        "{refusal}"
    );
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn a_frame_over_the_limit_closes_with_1009_and_a_reason() {
    let port = server(Shared::default()).await;
    let mut socket = open(port, &[]).await.unwrap();
    let big = "x".repeat(10 << 20);
    // The server may close while the frame is still being written.
    let _ = socket.send(Message::Text(big.into())).await;
    let frame = loop {
        match tokio::time::timeout(Duration::from_secs(30), socket.next()).await {
            Ok(Some(Ok(Message::Close(frame)))) => break frame,
            Ok(Some(Ok(_))) => {}
            other => panic!("no close frame: {other:?}"),
        }
    };
    let frame = frame.expect("a close code");
    assert_eq!(u16::from(frame.code), 1009);
    assert!(frame.reason.contains("too big"), "{}", frame.reason);
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn cancel_is_answered_while_a_60_kb_goal_text_is_translated() {
    let port = server(Shared::default()).await;
    let mut socket = open(port, &[]).await.unwrap();
    let (r, _) = call(
        &mut socket,
        1,
        json!({"cmd": "start", "task": "cubes_and_bowl"}),
    )
    .await;
    assert_eq!(r["ok"], true, "{r}");
    let text = "s( ".repeat(20_000);
    let goals = json!({"id": 2, "cmd": "goals_text", "text": text});
    let sent = Instant::now();
    socket
        .send(Message::Text(goals.to_string().into()))
        .await
        .unwrap();
    let cancel = json!({"id": 3, "cmd": "cancel"});
    socket
        .send(Message::Text(cancel.to_string().into()))
        .await
        .unwrap();
    let cancel_sent = Instant::now();
    let mut replies = Vec::new();
    while replies.len() < 2 {
        let Some(Ok(Message::Text(t))) = socket.next().await else {
            panic!("the socket closed")
        };
        let v: Value = serde_json::from_str(&t).unwrap();
        if let Some(id) = v["reply"].as_u64() {
            let elapsed = if id == 3 { cancel_sent } else { sent }.elapsed();
            replies.push((id, elapsed, v));
        }
    }
    let cancel = replies.iter().find(|(id, ..)| *id == 3).unwrap();
    let goals = replies.iter().find(|(id, ..)| *id == 2).unwrap();
    assert_eq!(cancel.2["ok"], true);
    assert!(
        cancel.1 < Duration::from_millis(100),
        "cancel took {:?}",
        cancel.1
    );
    assert!(goals.1 < Duration::from_secs(1), "60 KB took {:?}", goals.1);
    // Nothing understood, and the message quotes at most 80 characters of the text.
    let m = goals.2["error"]["message"].as_str().unwrap();
    assert!(
        m.contains("no goals understood") && m.len() < 2_000,
        "{} bytes",
        m.len()
    );
}

/// Every module of the page is served, and every module a script imports is one of them:
/// a module the server forgot would break the page with nothing but a browser to tell.
#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
async fn every_module_the_page_imports_is_served_as_javascript() {
    let port = server(Shared::default()).await;
    let host = format!("127.0.0.1:{port}");
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("editor");
    let mut modules = Vec::new();
    for entry in std::fs::read_dir(&dir).unwrap() {
        let name = entry.unwrap().file_name().into_string().unwrap();
        // Tests and the lint's config are for Node.js, not the page.
        if name.ends_with(".js") && !name.ends_with(".test.js") && name != "eslint.config.js" {
            modules.push(name);
        }
    }
    assert!(modules.len() >= 10, "{modules:?}");
    for name in &modules {
        let served = get(port, &format!("/{name}"), &host).await;
        assert!(
            served.starts_with("http/1.1 200"),
            "/{name}: {}",
            served.lines().next().unwrap_or("")
        );
        assert!(served.contains("content-type: text/javascript"), "/{name}");
        let source = std::fs::read_to_string(dir.join(name)).unwrap();
        for part in source.split("from \"./").skip(1) {
            let imported = part.split('"').next().unwrap();
            assert!(
                modules.iter().any(|m| m == imported),
                "{name} imports {imported}, not a module of the page"
            );
        }
    }
    let page = get(port, "/", &host).await;
    assert!(
        page.contains(r#"<script type="module" src="/editor.js">"#),
        "the page loads its entry module"
    );
}

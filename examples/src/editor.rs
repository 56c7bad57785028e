//! The reference web editor's server (issue 17): the page (HTML, CSS, JavaScript embedded
//! in the binary, no build step, nothing fetched at run time) and the assistant protocol
//! over WebSocket at `/ws`. Each WebSocket is one session on a thread of its own (the
//! protocol's `Dispatcher`); closing the tab closes the socket, which ends the session and
//! its thread. `/status` reports how many sessions are open.

use axum::Router;
use axum::extract::State;
use axum::extract::ws::{Message, WebSocket, WebSocketUpgrade};
use axum::http::header;
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use bt_assistant::protocol::{Dispatcher, ErrorKind, MAX_LINE, refusal};
use std::sync::Arc;
use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::mpsc;
use std::time::Duration;

const PAGE: &str = include_str!("../editor/index.html");
const SCRIPT: &str = include_str!("../editor/editor.js");
const STYLE: &str = include_str!("../editor/editor.css");

/// What the server shares between connections.
#[derive(Debug, Clone, Default)]
pub struct Shared {
    /// Sessions open now (one per WebSocket).
    pub sessions: Arc<AtomicUsize>,
}

/// The editor's routes: `/`, `/editor.js`, `/editor.css`, `/ws`, `/status`.
pub fn router(shared: Shared) -> Router {
    let asset = |body: &'static str, kind: &'static str| {
        move || async move { ([(header::CONTENT_TYPE, kind)], body).into_response() }
    };
    Router::new()
        .route("/", get(asset(PAGE, "text/html; charset=utf-8")))
        .route(
            "/editor.js",
            get(asset(SCRIPT, "text/javascript; charset=utf-8")),
        )
        .route("/editor.css", get(asset(STYLE, "text/css; charset=utf-8")))
        .route("/status", get(status))
        .route("/ws", get(upgrade))
        .with_state(shared)
}

async fn status(State(shared): State<Shared>) -> Response {
    let n = shared.sessions.load(Ordering::SeqCst);
    (
        [(header::CONTENT_TYPE, "application/json")],
        serde_json::json!({ "sessions": n }).to_string(),
    )
        .into_response()
}

async fn upgrade(ws: WebSocketUpgrade, State(shared): State<Shared>) -> Response {
    // A frame a little over the protocol's line limit still arrives, to be refused by name.
    ws.max_message_size(2 * MAX_LINE)
        .on_upgrade(move |socket| connection(socket, shared))
}

/// One tab: requests go to the session's thread, replies and events come back as frames.
async fn connection(mut socket: WebSocket, shared: Shared) {
    shared.sessions.fetch_add(1, Ordering::SeqCst);
    let (requests, inbox) = mpsc::channel::<String>();
    let (outbox, mut outgoing) = tokio::sync::mpsc::unbounded_channel::<String>();
    let worker = std::thread::Builder::new()
        .name("bt-editor session".into())
        .spawn(move || session(&inbox, &outbox));
    if let Ok(worker) = worker {
        loop {
            tokio::select! {
                line = outgoing.recv() => match line {
                    Some(line) => {
                        if socket.send(Message::Text(line.into())).await.is_err() {
                            break;
                        }
                    }
                    // The session ended (`close`).
                    None => break,
                },
                frame = socket.recv() => match frame {
                    Some(Ok(Message::Text(t))) => {
                        if requests.send(t.to_string()).is_err() {
                            break;
                        }
                    }
                    Some(Ok(Message::Binary(_))) => {
                        let refused = refusal(ErrorKind::Parse, "frames are text (JSON), not binary".into());
                        if socket.send(Message::Text(refused.into())).await.is_err() {
                            break;
                        }
                    }
                    Some(Ok(_)) => {}
                    Some(Err(_)) | None => break,
                },
            }
        }
        drop(requests);
        let _ = tokio::task::spawn_blocking(move || worker.join()).await;
    }
    let _ = socket.send(Message::Close(None)).await;
    shared.sessions.fetch_sub(1, Ordering::SeqCst);
}

/// The session's thread: one `Dispatcher` until the socket closes or the client sends
/// `close`; events are forwarded between replies.
fn session(inbox: &mpsc::Receiver<String>, outbox: &tokio::sync::mpsc::UnboundedSender<String>) {
    let mut dispatcher = Dispatcher::study();
    loop {
        for e in dispatcher.events() {
            if outbox.send(e).is_err() {
                return;
            }
        }
        let line = match inbox.recv_timeout(Duration::from_millis(20)) {
            Ok(line) => line,
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => return,
        };
        let reply = if line.len() > MAX_LINE {
            refusal(
                ErrorKind::LineTooLong,
                format!(
                    "a frame of {} bytes is over the limit of {MAX_LINE}; it was skipped",
                    line.len()
                ),
            )
        } else {
            dispatcher.handle(&line)
        };
        if outbox.send(reply).is_err() || dispatcher.is_closed() {
            for e in dispatcher.events() {
                let _ = outbox.send(e);
            }
            return;
        }
    }
}

/// Serves the editor on `listener` until the process ends.
pub async fn run(listener: tokio::net::TcpListener, shared: Shared) -> std::io::Result<()> {
    axum::serve(listener, router(shared)).await
}

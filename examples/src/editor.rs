//! The reference web editor's server: the page (HTML, CSS, JavaScript embedded in the
//! binary, no build step, nothing fetched at run time) and the assistant protocol over
//! WebSocket at `/ws`. Each WebSocket is one session on a thread of its own (the protocol's
//! `Dispatcher`); closing the tab closes the socket, which ends the session and its thread.
//! `/status` reports how many sessions are open.
//!
//! What it trusts (README.md, "What the server trusts"): requests whose `Host` is the bound
//! address or `localhost` (no DNS rebinding), WebSockets from its own page's origin, from
//! the origins its operator allowed, or with no `Origin` (a program, not a browser page);
//! at most [`Limits::sessions`] sessions, [`Limits::per_origin`] from one origin. Files
//! and the language model are opened only as
//! [`StudyOptions`](bt_assistant::protocol::StudyOptions) say.

use crate::editor_guard::{Guard, Refusal, security_headers};
use axum::Router;
use axum::extract::ws::{CloseFrame, Message, WebSocket, WebSocketUpgrade};
use axum::extract::{Request, State};
use axum::http::{HeaderMap, header};
use axum::middleware::{self, Next};
use axum::response::{IntoResponse, Response};
use axum::routing::get;
use bt_assistant::protocol::{self, Dispatcher, ErrorKind, MAX_LINE, refusal};
use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::mpsc;

pub use crate::editor_guard::{Limits, Shared};

/// The page's files, embedded: its path, body and media type. The scripts are ES modules
/// importing each other by these paths.
const ASSETS: &[(&str, &str, &str)] = &[
    ("/", include_str!("../editor/index.html"), HTML),
    ("/editor.css", include_str!("../editor/editor.css"), CSS),
    ("/editor.js", include_str!("../editor/editor.js"), JS),
    ("/state.js", include_str!("../editor/state.js"), JS),
    ("/protocol.js", include_str!("../editor/protocol.js"), JS),
    ("/tree.js", include_str!("../editor/tree.js"), JS),
    ("/session.js", include_str!("../editor/session.js"), JS),
    ("/outcome.js", include_str!("../editor/outcome.js"), JS),
    (
        "/suggestions.js",
        include_str!("../editor/suggestions.js"),
        JS,
    ),
    ("/diff.js", include_str!("../editor/diff.js"), JS),
    ("/store.js", include_str!("../editor/store.js"), JS),
    ("/record.js", include_str!("../editor/record.js"), JS),
    ("/log.js", include_str!("../editor/log.js"), JS),
    ("/layout.js", include_str!("../editor/layout.js"), JS),
    ("/canvas.js", include_str!("../editor/canvas.js"), JS),
    ("/clipboard.js", include_str!("../editor/clipboard.js"), JS),
];
const HTML: &str = "text/html; charset=utf-8";
const CSS: &str = "text/css; charset=utf-8";
const JS: &str = "text/javascript; charset=utf-8";

/// WebSocket close code 1009: a message too big to process (RFC 6455, 7.4.1).
const TOO_BIG: u16 = 1009;
/// WebSocket close code 1013: try again later (the session limit).
const TRY_LATER: u16 = 1013;

/// The editor's routes on a server bound to `addr`: the page's files (`index.html`,
/// `editor.css`, the modules), `/ws` and `/status`, each behind the `Host` check and with the
/// security headers.
pub fn router(shared: Shared, addr: SocketAddr) -> Router {
    let guard = Arc::new(Guard::new(addr, &shared.allowed_origins));
    let mut router = Router::new();
    for &(path, body, kind) in ASSETS {
        router = router.route(
            path,
            get(move || async move { ([(header::CONTENT_TYPE, kind)], body).into_response() }),
        );
    }
    router
        .route("/status", get(status))
        .route("/ws", get(upgrade))
        .layer(middleware::from_fn_with_state(guard.clone(), host_check))
        .with_state((shared, guard))
}

type AppState = (Shared, Arc<Guard>);

/// Refuses a request whose `Host` is not this server's, and adds the security headers.
async fn host_check(State(guard): State<Arc<Guard>>, request: Request, next: Next) -> Response {
    let host = request
        .headers()
        .get(header::HOST)
        .and_then(|h| h.to_str().ok());
    let mut response = match guard.host(host) {
        Ok(()) => next.run(request).await,
        Err(refusal) => refusal.into_response(),
    };
    security_headers(response.headers_mut(), guard.addr());
    response
}

async fn status(State((shared, _)): State<AppState>) -> Response {
    let n = shared.sessions();
    (
        [(header::CONTENT_TYPE, "application/json")],
        serde_json::json!({ "sessions": n }).to_string(),
    )
        .into_response()
}

async fn upgrade(
    ws: WebSocketUpgrade,
    headers: HeaderMap,
    State((shared, guard)): State<AppState>,
) -> Response {
    let origin = match guard.origin(headers.get(header::ORIGIN).map(|o| o.to_str())) {
        Ok(origin) => origin,
        Err(refusal) => return refusal.into_response(),
    };
    // A frame a little over the protocol's line limit still arrives, to be refused by name;
    // a larger one closes the socket with 1009.
    let ws = ws
        .max_message_size(2 * MAX_LINE)
        .max_frame_size(2 * MAX_LINE);
    match shared.admit(&origin) {
        Ok(slot) => ws.on_upgrade(move |socket| connection(socket, shared, slot)),
        // The page sees a close frame's reason, not a refused handshake's body.
        Err(Refusal { reason, .. }) => ws.on_upgrade(move |mut socket| async move {
            let line = refusal(ErrorKind::Busy, reason.clone());
            let _ = socket.send(Message::Text(line.into())).await;
            let _ = socket.send(close(TRY_LATER, &reason)).await;
        }),
    }
}

fn close(code: u16, reason: &str) -> Message {
    // A close reason holds at most 123 bytes.
    let mut cut = reason.len().min(123);
    while !reason.is_char_boundary(cut) {
        cut -= 1;
    }
    Message::Close(Some(CloseFrame {
        code,
        reason: reason[..cut].to_string().into(),
    }))
}

/// Whether a read error is a frame over the size limit.
fn too_big(e: axum::Error) -> bool {
    e.into_inner()
        .downcast::<tungstenite::Error>()
        .is_ok_and(|e| matches!(*e, tungstenite::Error::Capacity(_)))
}

/// One tab: requests go to the session's thread, replies and events come back as frames;
/// `cancel` is answered here at once, whatever the session is busy with.
async fn connection(mut socket: WebSocket, shared: Shared, slot: crate::editor_guard::Slot) {
    let (requests, inbox) = mpsc::channel::<protocol::Incoming>();
    let (outbox, mut outgoing) = tokio::sync::mpsc::unbounded_channel::<String>();
    let dispatcher = Dispatcher::study_with(shared.study.clone());
    let canceller = dispatcher.canceller();
    let worker = std::thread::Builder::new()
        .name("bt-editor session".into())
        .spawn(move || {
            let mut dispatcher = dispatcher;
            let mut send = |line: String| outbox.send(line).is_ok();
            protocol::pump(&mut dispatcher, &inbox, &mut send);
        });
    let mut end = Message::Close(None);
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
                        let (request, reply) = protocol::Incoming::answer_early(t.to_string(), &canceller);
                        if let Some(reply) = reply
                            && socket.send(Message::Text(reply.into())).await.is_err()
                        {
                            break;
                        }
                        if requests.send(request).is_err() {
                            break;
                        }
                    }
                    Some(Ok(Message::Binary(_))) => {
                        let refused = refusal(ErrorKind::Parse, "frames are text (JSON), not binary".into());
                        if requests.send(protocol::Incoming::Refused(refused)).is_err() {
                            break;
                        }
                    }
                    Some(Ok(_)) => {}
                    Some(Err(e)) => {
                        if too_big(e) {
                            let reason = format!("a frame over {} bytes is too big; the session is closed", 2 * MAX_LINE);
                            end = close(TOO_BIG, &reason);
                        }
                        break;
                    }
                    None => break,
                },
            }
        }
        drop(requests);
        let _ = tokio::task::spawn_blocking(move || worker.join()).await;
    }
    let _ = socket.send(end).await;
    drop(slot);
}

/// Serves the editor on `listener` until the process ends.
pub async fn run(listener: tokio::net::TcpListener, shared: Shared) -> std::io::Result<()> {
    let addr = listener.local_addr()?;
    axum::serve(listener, router(shared, addr)).await
}

/// The refusal of a request, with its status and the reason as a plain-text body.
impl IntoResponse for Refusal {
    fn into_response(self) -> Response {
        (
            self.status,
            [(header::CONTENT_TYPE, "text/plain; charset=utf-8")],
            format!("{}\n", self.reason),
        )
            .into_response()
    }
}

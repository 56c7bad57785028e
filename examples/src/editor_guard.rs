//! The editor server's trust boundary: which `Host` and `Origin` it answers, how many
//! sessions it holds, and the headers every response carries. Kept apart from the routes
//! so that each rule reads on its own and is tested by itself.
//!
//! Why each rule: a browser sends any page's WebSocket to 127.0.0.1 with that page's
//! `Origin` (cross-site WebSocket hijacking), and a name that resolves to 127.0.0.1 after
//! the page loaded sends its `Host` (DNS rebinding). A program that is not a browser sends
//! no `Origin`; a browser always does, `null` from sandboxed frames and files.

use axum::http::{HeaderMap, HeaderValue, StatusCode, header};
use bt_assistant::protocol::StudyOptions;
use std::collections::HashMap;
use std::net::SocketAddr;
use std::sync::{Arc, Mutex};

/// How many sessions the server holds at once.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Sessions open at once, from every origin together (8).
    pub sessions: usize,
    /// Sessions open at once from one origin (an allowed front end, or the editor's own
    /// page, or clients without an `Origin`) (8).
    pub per_origin: usize,
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            sessions: 8,
            per_origin: 8,
        }
    }
}

/// What the server shares between connections.
#[derive(Debug, Clone, Default)]
pub struct Shared {
    /// Open sessions (one per WebSocket) by origin (`""`: no `Origin`).
    by_origin: Arc<Mutex<HashMap<String, usize>>>,
    /// The caps.
    pub limits: Limits,
    /// Origins besides the editor's own whose pages may open sessions, normalised
    /// (`http://host:port`).
    pub allowed_origins: Vec<String>,
    /// What a session may open: scene files, the language model.
    pub study: StudyOptions,
}

/// A refused request: its status and why.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Refusal {
    /// The HTTP status.
    pub status: StatusCode,
    /// Why, naming the value and the flag that would allow it.
    pub reason: String,
}

fn refuse(status: StatusCode, reason: String) -> Refusal {
    Refusal { status, reason }
}

/// A session's place under the caps, given back when dropped.
#[derive(Debug)]
pub struct Slot {
    shared: Shared,
    origin: String,
}

impl Drop for Slot {
    fn drop(&mut self) {
        let mut by = self
            .shared
            .by_origin
            .lock()
            .unwrap_or_else(|p| p.into_inner());
        if let Some(n) = by.get_mut(&self.origin) {
            *n = n.saturating_sub(1);
            if *n == 0 {
                by.remove(&self.origin);
            }
        }
    }
}

impl Shared {
    /// A server's shared state with these limits, origins and options.
    pub fn new(limits: Limits, allowed_origins: Vec<String>, study: StudyOptions) -> Self {
        Shared {
            limits,
            allowed_origins,
            study,
            ..Shared::default()
        }
    }

    /// Sessions open now.
    pub fn sessions(&self) -> usize {
        let by = self.by_origin.lock().unwrap_or_else(|p| p.into_inner());
        by.values().sum()
    }

    /// A place for one more session from `origin`, or why not.
    pub fn admit(&self, origin: &str) -> Result<Slot, Refusal> {
        let mut by = self.by_origin.lock().unwrap_or_else(|p| p.into_inner());
        let total: usize = by.values().sum();
        let here = by.get(origin).copied().unwrap_or(0);
        let busy = StatusCode::SERVICE_UNAVAILABLE;
        if total >= self.limits.sessions {
            return Err(refuse(
                busy,
                format!(
                    "the server holds {total} sessions, its limit (--max-sessions); close a tab"
                ),
            ));
        }
        if here >= self.limits.per_origin {
            let from = if origin.is_empty() {
                "clients without an Origin"
            } else {
                origin
            };
            return Err(refuse(
                busy,
                format!(
                    "{from} holds {here} sessions, the limit per origin (--max-sessions-per-origin)"
                ),
            ));
        }
        *by.entry(origin.to_string()).or_insert(0) += 1;
        Ok(Slot {
            shared: self.clone(),
            origin: origin.to_string(),
        })
    }
}

/// `scheme://host[:port]` in lower case without a trailing slash; refuses a path, a query,
/// user info and schemes other than http and https.
pub fn normalise_origin(origin: &str) -> Result<String, String> {
    let o = origin.trim().trim_end_matches('/').to_ascii_lowercase();
    let Some((scheme, rest)) = o.split_once("://") else {
        return Err(format!(
            "{origin:?} is not an origin (scheme://host[:port])"
        ));
    };
    if !matches!(scheme, "http" | "https") {
        return Err(format!("{origin:?}: the scheme is http or https"));
    }
    if rest.is_empty() || rest.contains(['/', '?', '#', '@']) {
        return Err(format!(
            "{origin:?} is not an origin: scheme://host[:port], no path"
        ));
    }
    Ok(o)
}

/// The `Host` and `Origin` rules of a server bound to one address.
#[derive(Debug, Clone)]
pub struct Guard {
    addr: SocketAddr,
    /// `host:port` forms a request may name.
    hosts: Vec<String>,
    /// Origins whose pages may open sessions.
    origins: Vec<String>,
}

impl Guard {
    /// The rules for a server bound to `addr`, also answering the pages of `allowed`
    /// (normalised origins).
    pub fn new(addr: SocketAddr, allowed: &[String]) -> Self {
        let port = addr.port();
        let ip = match addr {
            SocketAddr::V4(a) => a.ip().to_string(),
            SocketAddr::V6(a) => format!("[{}]", a.ip()),
        };
        let names = ["localhost".to_string(), ip];
        let mut hosts: Vec<String> = names.iter().map(|n| format!("{n}:{port}")).collect();
        let mut origins: Vec<String> = hosts.iter().map(|h| format!("http://{h}")).collect();
        origins.extend(allowed.iter().cloned());
        // Port 80 may be left out of a `Host`.
        if port == 80 {
            hosts.extend(names);
        }
        Guard {
            addr,
            hosts,
            origins,
        }
    }

    /// The address the server is bound to.
    pub fn addr(&self) -> SocketAddr {
        self.addr
    }

    /// Whether a request naming `host` is for this server.
    pub fn host(&self, host: Option<&str>) -> Result<(), Refusal> {
        let forbidden = StatusCode::FORBIDDEN;
        let Some(host) = host else {
            return Err(refuse(
                forbidden,
                "the request has no Host header; this server answers only requests for itself"
                    .into(),
            ));
        };
        if self.hosts.iter().any(|h| h.eq_ignore_ascii_case(host)) {
            return Ok(());
        }
        Err(refuse(
            forbidden,
            format!(
                "Host {:?} is not this server ({}): a name that resolves here is not enough \
                 (DNS rebinding)",
                bt_core::text::clip(host),
                self.hosts.join(", ")
            ),
        ))
    }

    /// The origin a WebSocket comes from, normalised (`""` when it sends none), or why it
    /// is refused. `header` is the `Origin` header: absent, or its text (`Err` when not
    /// visible ASCII).
    pub fn origin<E>(&self, header: Option<Result<&str, E>>) -> Result<String, Refusal> {
        let forbidden = StatusCode::FORBIDDEN;
        let origin = match header {
            None => return Ok(String::new()),
            Some(Ok(o)) => o,
            Some(Err(_)) => {
                return Err(refuse(forbidden, "the Origin header is not text".into()));
            }
        };
        let allowed = normalise_origin(origin)
            .ok()
            .filter(|o| self.origins.contains(o));
        allowed.ok_or_else(|| {
            refuse(
                forbidden,
                format!(
                    "Origin {:?} may not open sessions: only this editor's own page ({}) and \
                     the origins its operator allowed (--allow-origin URL)",
                    bt_core::text::clip(origin),
                    self.origins[0]
                ),
            )
        })
    }
}

/// The headers every response carries: the page runs only its own script and style,
/// connects only to this server, and is never framed.
pub fn security_headers(headers: &mut HeaderMap, addr: SocketAddr) {
    let port = addr.port();
    let csp = format!(
        "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' data:; \
         connect-src 'self' ws://127.0.0.1:{port} ws://localhost:{port} ws://{addr}; \
         base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    );
    let set = |h: &mut HeaderMap, name, value: &str| {
        if let Ok(v) = HeaderValue::from_str(value) {
            h.insert(name, v);
        }
    };
    set(headers, header::CONTENT_SECURITY_POLICY, &csp);
    set(headers, header::X_CONTENT_TYPE_OPTIONS, "nosniff");
    set(headers, header::REFERRER_POLICY, "no-referrer");
    set(headers, header::X_FRAME_OPTIONS, "DENY");
    set(headers, header::CACHE_CONTROL, "no-store");
}

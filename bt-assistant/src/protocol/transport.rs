//! What every transport shares: a [`Dispatcher`] on a thread of its own fed by a channel
//! ([`pump`]), and [`Canceller`], which answers `cancel` on the transport's own thread so
//! that a long command (a 60 KB goal text, a simulation) never holds up a stop.

use super::dispatch::{Dispatcher, reply_ok};
use super::reply::split_line;
use super::{ErrorKind, MAX_LINE, refusal};
use crate::domain::Domain;
use crate::session::{CancelHandle, lock};
use std::sync::mpsc::{Receiver, RecvTimeoutError};
use std::sync::{Arc, Mutex};
use std::time::Duration;

/// What a transport hands to [`pump`], in the order it arrived.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Incoming {
    /// A request line: the dispatcher answers it.
    Line(String),
    /// A request the transport has answered already ([`Canceller::answer`]): the
    /// dispatcher still handles it in order, so that a run an earlier request starts is
    /// stopped too, but its reply is dropped.
    Answered(String),
    /// A line the transport refused itself (too long, not UTF-8, binary): this reply goes
    /// out in its place among the others.
    Refused(String),
}

impl Incoming {
    /// `line` as it goes to the pump: [`Incoming::Answered`] when `canceller` answered it
    /// (the reply is returned beside it), else [`Incoming::Line`].
    pub fn answer_early(line: String, canceller: &Canceller) -> (Incoming, Option<String>) {
        match canceller.answer(&line) {
            Some(reply) => (Incoming::Answered(line), Some(reply)),
            None => (Incoming::Line(line), None),
        }
    }
}

/// Answers `cancel` requests outside the dispatcher, for the session open now. Cloned
/// from [`Dispatcher::canceller`]; it follows the dispatcher's `start` and `close`.
#[derive(Debug, Clone, Default)]
pub struct Canceller {
    pub(crate) current: Arc<Mutex<Option<CancelHandle>>>,
}

impl Canceller {
    pub(crate) fn set(&self, handle: Option<CancelHandle>) {
        *lock(&self.current) = handle;
    }

    /// When `line` is a well-formed `cancel` and a session is open: stops its run now and
    /// returns the reply. Anything else (another command, a malformed cancel, no session)
    /// is `None`, for the dispatcher to answer.
    pub fn answer(&self, line: &str) -> Option<String> {
        if line.len() > MAX_LINE || !line.contains("cancel") {
            return None;
        }
        let Ok((id, request)) = split_line(line) else {
            return None;
        };
        let well_formed =
            request.len() == 1 && request.get("cmd").is_some_and(|c| c.get() == r#""cancel""#);
        if !well_formed {
            return None;
        }
        let current = lock(&self.current);
        current.as_ref()?.cancel();
        Some(reply_ok(&id))
    }
}

/// Runs `dispatcher` on the calling thread until `close`, the end of `inbox` (which
/// closes the session), or `outbox` refusing a line (the peer is gone): each request's
/// reply and the session's events, as they arrive, go to `outbox`. A line over
/// [`MAX_LINE`] is refused by name and skipped.
pub fn pump<D: Domain>(
    dispatcher: &mut Dispatcher<D>,
    inbox: &Receiver<Incoming>,
    outbox: &mut dyn FnMut(String) -> bool,
) {
    fn events<D: Domain>(d: &mut Dispatcher<D>, out: &mut dyn FnMut(String) -> bool) -> bool {
        d.events().into_iter().all(out)
    }
    loop {
        if !events(dispatcher, outbox) {
            return;
        }
        let request = match inbox.recv_timeout(Duration::from_millis(20)) {
            Ok(r) => r,
            Err(RecvTimeoutError::Timeout) => continue,
            Err(RecvTimeoutError::Disconnected) => {
                // The peer is gone: the session ends and its last events go out.
                let _ = dispatcher.handle(r#"{"cmd": "close"}"#);
                let _ = events(dispatcher, outbox);
                return;
            }
        };
        let reply = match request {
            Incoming::Line(line) if line.len() > MAX_LINE => Some(refusal(
                ErrorKind::LineTooLong,
                format!(
                    "a request of {} bytes is over the limit of {MAX_LINE}; it was skipped",
                    line.len()
                ),
            )),
            Incoming::Line(line) => {
                let reply = dispatcher.handle(&line);
                // A replaced session's last events (its run's `finished`) come first.
                if !dispatcher.ended_events().into_iter().all(&mut *outbox) {
                    return;
                }
                Some(reply)
            }
            Incoming::Answered(line) => {
                let _ = dispatcher.handle(&line);
                None
            }
            Incoming::Refused(reply) => Some(reply),
        };
        if let Some(reply) = reply
            && !outbox(reply)
        {
            return;
        }
        if dispatcher.is_closed() {
            let _ = events(dispatcher, outbox);
            return;
        }
    }
}

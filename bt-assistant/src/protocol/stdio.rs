//! The stdio transport: JSON lines in, JSON lines out (replies and events), until `close`
//! or the end of the input.

use super::dispatch::Dispatcher;
use super::transport::{Incoming, pump};
use super::{ErrorKind, MAX_LINE};
use crate::domain::Domain;
use std::io::{BufRead, Write};
use std::sync::mpsc;

/// One line of input, as read.
enum Line {
    Text(String),
    /// Over [`MAX_LINE`] bytes (the count read), skipped to its end.
    TooLong(usize),
    NotUtf8,
}

/// Reads one line of at most `limit` bytes; `None` at the end of the input.
fn read_line(input: &mut impl BufRead, limit: usize) -> std::io::Result<Option<Line>> {
    let mut buf = Vec::new();
    let mut total = 0usize;
    loop {
        let chunk = input.fill_buf()?;
        if chunk.is_empty() {
            if total == 0 {
                return Ok(None);
            }
            break;
        }
        let (take, end) = match chunk.iter().position(|&b| b == b'\n') {
            Some(i) => (i + 1, true),
            None => (chunk.len(), false),
        };
        if total + take <= limit + 1 {
            buf.extend_from_slice(&chunk[..take]);
        }
        total += take;
        input.consume(take);
        if end {
            break;
        }
    }
    if total > limit + 1 {
        return Ok(Some(Line::TooLong(total)));
    }
    while buf.last().is_some_and(|b| *b == b'\n' || *b == b'\r') {
        buf.pop();
    }
    Ok(Some(
        String::from_utf8(buf).map_or(Line::NotUtf8, Line::Text),
    ))
}

/// Serves `dispatcher` over `input` and `output` (JSON lines) until `close` or the end of
/// the input; events are written as they arrive, between replies. Input is read on a
/// thread of its own, which answers `cancel` at once ([`Canceller`](super::Canceller)) while the dispatcher,
/// on a thread of its own too, works through the other requests in order.
pub fn serve<D: Domain>(
    mut dispatcher: Dispatcher<D>,
    input: impl BufRead + Send + 'static,
    mut output: impl Write,
) -> std::io::Result<()> {
    enum Out {
        Line(String),
        Done,
    }
    let (requests, inbox) = mpsc::sync_channel::<Incoming>(16);
    let (outbox, outgoing) = mpsc::channel::<Out>();
    let canceller = dispatcher.canceller();
    let early = outbox.clone();
    std::thread::Builder::new()
        .name("bt-assistant stdin".into())
        .spawn(move || {
            let mut input = input;
            // A read error ends the input as its end does: the session closes.
            while let Ok(Some(line)) = read_line(&mut input, MAX_LINE) {
                let request = match line {
                    Line::Text(t) if t.trim().is_empty() => continue,
                    Line::Text(line) => {
                        let (request, reply) = Incoming::answer_early(line, &canceller);
                        if let Some(reply) = reply
                            && early.send(Out::Line(reply)).is_err()
                        {
                            return;
                        }
                        request
                    }
                    Line::TooLong(n) => Incoming::Refused(super::refusal(
                        ErrorKind::LineTooLong,
                        format!(
                            "a line of {n} bytes is over the limit of {MAX_LINE}; it was skipped"
                        ),
                    )),
                    Line::NotUtf8 => Incoming::Refused(super::refusal(
                        ErrorKind::Parse,
                        "the line is not UTF-8".into(),
                    )),
                };
                if requests.send(request).is_err() {
                    return;
                }
            }
        })?;
    std::thread::scope(|scope| {
        let worker = scope.spawn(move || {
            // `Done` ends the writer even if the pump unwinds (the reader keeps a sender).
            struct Finish(mpsc::Sender<Out>);
            impl Drop for Finish {
                fn drop(&mut self) {
                    let _ = self.0.send(Out::Done);
                }
            }
            let finish = Finish(outbox);
            let mut send = |line: String| finish.0.send(Out::Line(line)).is_ok();
            pump(&mut dispatcher, &inbox, &mut send);
        });
        let mut result = Ok(());
        for out in outgoing.iter() {
            let Out::Line(line) = out else { break };
            let written = output
                .write_all(line.as_bytes())
                .and_then(|()| output.write_all(b"\n"))
                .and_then(|()| output.flush());
            if let Err(e) = written {
                result = Err(e);
                break;
            }
        }
        // A failed write drops `outgoing`: the pump sees its outbox refuse and ends.
        drop(outgoing);
        let _ = worker.join();
        result
    })
}

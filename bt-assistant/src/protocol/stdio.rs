//! The stdio transport: JSON lines in, JSON lines out (replies and events), until `close`
//! or the end of the input.

use super::dispatch::Dispatcher;
use super::{ErrorKind, MAX_LINE};
use crate::domain::Domain;
use std::io::{BufRead, Write};
use std::sync::mpsc;
use std::time::Duration;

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
/// thread of its own, so events flow while the client is silent.
pub fn serve<D: Domain>(
    mut dispatcher: Dispatcher<D>,
    input: impl BufRead + Send + 'static,
    mut output: impl Write,
) -> std::io::Result<()> {
    let (tx, rx) = mpsc::sync_channel::<std::io::Result<Option<Line>>>(16);
    std::thread::Builder::new()
        .name("bt-assistant stdin".into())
        .spawn(move || {
            let mut input = input;
            loop {
                let line = read_line(&mut input, MAX_LINE);
                let last = !matches!(line, Ok(Some(_)));
                if tx.send(line).is_err() || last {
                    return;
                }
            }
        })?;
    let write = |out: &mut dyn Write, line: &str| -> std::io::Result<()> {
        out.write_all(line.as_bytes())?;
        out.write_all(b"\n")?;
        out.flush()
    };
    loop {
        for e in dispatcher.events() {
            write(&mut output, &e)?;
        }
        let line = match rx.recv_timeout(Duration::from_millis(20)) {
            Ok(line) => line?,
            Err(mpsc::RecvTimeoutError::Timeout) => continue,
            Err(mpsc::RecvTimeoutError::Disconnected) => None,
        };
        let Some(line) = line else {
            // The end of the input ends the session.
            let _ = dispatcher.handle(r#"{"cmd": "close"}"#);
            for e in dispatcher.events() {
                write(&mut output, &e)?;
            }
            return Ok(());
        };
        let reply = match line {
            Line::Text(t) if t.trim().is_empty() => continue,
            Line::Text(t) => dispatcher.handle(&t),
            Line::TooLong(n) => super::refusal(
                ErrorKind::LineTooLong,
                format!("a line of {n} bytes is over the limit of {MAX_LINE}; it was skipped"),
            ),
            Line::NotUtf8 => super::refusal(ErrorKind::Parse, "the line is not UTF-8".into()),
        };
        write(&mut output, &reply)?;
        if dispatcher.is_closed() {
            for e in dispatcher.events() {
                write(&mut output, &e)?;
            }
            return Ok(());
        }
    }
}

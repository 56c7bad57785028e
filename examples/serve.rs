//! The assistant protocol (PROTOCOL.md, version 1) on standard input and output: one JSON
//! request per line in, one reply per request and the session's events out, until `close`
//! or the end of the input. Any language can drive a session this way; see
//! `bt-assistant/README.md` for the schema and `tests/protocol_client.py` for a client.
//!
//! `cargo run --release --example serve`

use bt_assistant::protocol::{Dispatcher, serve};

/// Serves the assistant protocol on stdin and stdout.
#[derive(Debug, clap::Parser)]
#[command(name = "serve")]
struct Args {}

fn main() -> anyhow::Result<()> {
    let _ = bt_examples::cli::parse::<Args>(&[]);
    let input = std::io::BufReader::new(std::io::stdin());
    serve(Dispatcher::study(), input, std::io::stdout().lock())?;
    Ok(())
}

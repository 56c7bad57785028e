//! The assistant protocol (bt-assistant/README.md, version 1) on standard input and output: one
//! JSON request per line in, one reply per request and the session's events out, until
//! `close` or the end of the input. Any language can drive a session this way; see
//! `bt-assistant/README.md` for the schema and `tests/protocol_client.py` for a client.
//!
//! `cargo run --release --example serve [-- --scenes DIR] [-- --llm]`

use bt_assistant::protocol::{Dispatcher, serve};
use bt_examples::cli::ServerArgs;

/// Serves the assistant protocol on stdin and stdout.
#[derive(Debug, clap::Parser)]
#[command(name = "serve")]
struct Args {
    #[command(flatten)]
    server: ServerArgs,
}

fn main() -> anyhow::Result<()> {
    let (a, _) = bt_examples::cli::parse::<Args>(&[]);
    let dispatcher = Dispatcher::study_with(a.server.study_options()?);
    let input = std::io::BufReader::new(std::io::stdin());
    serve(dispatcher, input, std::io::stdout().lock())?;
    Ok(())
}

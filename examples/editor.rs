//! The reference web editor: build a tree with the assistant in the browser. Serves a
//! single page on 127.0.0.1 and the assistant protocol over WebSocket at `/ws`; each tab is
//! a session of its own.
//!
//! `cargo run --release --example editor [-- --port 8080]`, then open the printed URL.

#![allow(clippy::print_stdout, reason = "a command-line example prints its URL")]

use anyhow::Context;

/// Serves the web editor on 127.0.0.1.
#[derive(Debug, clap::Parser)]
#[command(name = "editor")]
struct Args {
    /// The port to listen on (0: any free one).
    #[arg(long, default_value_t = 8080)]
    port: u16,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let (a, _) = bt_examples::cli::parse::<Args>(&[]);
    let listener = tokio::net::TcpListener::bind(("127.0.0.1", a.port))
        .await
        .with_context(|| format!("cannot listen on 127.0.0.1:{}", a.port))?;
    let addr = listener.local_addr()?;
    println!("betr editor on http://{addr}/ (Ctrl-C ends it)");
    bt_examples::editor::run(listener, bt_examples::editor::Shared::default()).await?;
    Ok(())
}

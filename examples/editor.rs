//! The reference web editor: build a tree with the assistant in the browser. Serves a
//! single page on 127.0.0.1 and the assistant protocol over WebSocket at `/ws`; each tab is
//! a session of its own.
//!
//! `cargo run --release --example editor [-- --port 8080]`, then open the printed URL.
//! Only the page's own origin may open sessions (`--allow-origin URL` adds a front end of
//! yours), at most `--max-sessions` at once; files are opened only from `--scenes DIR`, by
//! name, and the language model is attached only with `--llm`.

#![allow(clippy::print_stdout, reason = "a command-line example prints its URL")]

use anyhow::Context;
use bt_examples::cli::ServerArgs;
use bt_examples::editor_guard::{Limits, Shared, normalise_origin};

/// Serves the web editor on 127.0.0.1.
#[derive(Debug, clap::Parser)]
#[command(name = "editor")]
struct Args {
    /// The port to listen on (0: any free one).
    #[arg(long, default_value_t = 8080)]
    port: u16,
    /// An origin (scheme://host[:port]) besides the editor's own whose pages may open
    /// sessions: a front end of your own (repeatable).
    #[arg(long = "allow-origin", value_name = "URL", value_parser = normalise_origin)]
    allow_origin: Vec<String>,
    /// Sessions open at once; the next tab is refused with the reason.
    #[arg(long, default_value_t = Limits::default().sessions,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    max_sessions: usize,
    /// Sessions open at once from one origin.
    #[arg(long, default_value_t = Limits::default().per_origin,
          value_parser = clap::builder::RangedU64ValueParser::<usize>::new().range(1..=1024))]
    max_sessions_per_origin: usize,
    #[command(flatten)]
    server: ServerArgs,
}

#[tokio::main]
async fn main() -> anyhow::Result<()> {
    let (a, _) = bt_examples::cli::parse::<Args>(&[]);
    let limits = Limits {
        sessions: a.max_sessions,
        per_origin: a.max_sessions_per_origin,
    };
    let shared = Shared::new(limits, a.allow_origin, a.server.study_options()?);
    let listener = tokio::net::TcpListener::bind(("127.0.0.1", a.port))
        .await
        .with_context(|| format!("cannot listen on 127.0.0.1:{}", a.port))?;
    let addr = listener.local_addr()?;
    let model = if shared.study.language_model {
        "the language model of BETR_LLM_*"
    } else {
        "offline methods only (--llm attaches a language model)"
    };
    println!("betr editor on http://{addr}/ ({model}; Ctrl-C ends it)");
    bt_examples::editor::run(listener, shared).await?;
    Ok(())
}

//! Nothing lost in the web editor (Chromium, as in `browser.rs`): the tree, its undo
//! history and the goals survive a reload (kept in localStorage, the session started again
//! and the goals sent again); a dropped connection is opened again on its own and the
//! session resumed; the tree downloads as XML, JSON and the string form, each read back by
//! bt-core, the XML also while the server is away; the same file imported twice is read
//! twice. A server stopped (every socket with it) and started again on its port: the page
//! reconnects on its own and resumes the session with its tree and goals.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use crate::browser::{
    CONNECTED, browser, click, no_console_errors, sessions, start_session, text, type_goals, until,
};
use bt_core::prelude::*;
use bt_examples::editor::{Shared, run};
use fantoccini::{Client, Locator};
use std::path::Path;
use std::time::{Duration, Instant};

/// Waits for the download named `name` in `dir` and returns its text.
pub(crate) async fn downloaded(dir: &Path, name: &str) -> String {
    let path = dir.join(name);
    let start = Instant::now();
    loop {
        if let Ok(text) = std::fs::read_to_string(&path)
            && !text.is_empty()
        {
            let _ = std::fs::remove_file(&path);
            return text;
        }
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "{name} not downloaded into {}",
            dir.display()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Clicks Send and waits until the status is a run's (`run 3: ...`) and not what it showed
/// before the click. (Waiting for the word "sent" raced: a fast run's first improvement
/// replaces it within one poll.)
async fn send_starts_a_run(c: &Client, what: &str) {
    let status = "return document.getElementById('run-status').textContent";
    let before = c.execute(status, vec![]).await.unwrap();
    let before = before.as_str().unwrap_or_default();
    click(c, "#send").await;
    let script = format!(
        "const t = document.getElementById('run-status').textContent; return /^run \\d+/.test(t) && (t !== {before:?} || t.includes('sent'));"
    );
    until(c, 30, what, &script).await;
}

async fn tree_text(c: &Client) -> String {
    text(c, "#tree-text").await
}

async fn import_file(c: &Client, path: &Path) {
    let input = c.find(Locator::Css("#xml-file")).await.unwrap();
    input.send_keys(&path.display().to_string()).await.unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn the_editor_loses_nothing_on_reload_disconnect_and_export() {
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("profile");
    let downloads = profile.join("downloads");
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    let shared = Shared::default();
    tokio::spawn(run(listener, shared.clone()));
    let (_driver, c) = browser(&profile).await;
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "trashpicking").await;
    // A tree built by hand: a condition from the palette, twice (two undo steps).
    c.execute("document.querySelector('#tree .node').click()", vec![])
        .await
        .unwrap();
    click(&c, "#palette [data-add='in']").await;
    click(&c, "#palette [data-add='in']").await;
    until(
        &c,
        10,
        "two conditions",
        "return document.getElementById('tree-text').textContent.split('?').length === 3",
    )
    .await;
    let built = tree_text(&c).await;
    // Two readings of "it": the one taken is shown with the other.
    let goals = "put the banana in the blue bin and the can next to it";
    type_goals(&c, goals).await;
    until(
        &c,
        30,
        "the goals understood",
        "return document.querySelectorAll('#goals-understood li').length === 2",
    )
    .await;
    until(
        &c,
        10,
        "the ambiguity shown",
        "const a = document.querySelector('#goals-unparsed li.ambiguous'); \
         return a !== null && a.textContent.includes('read as \"it\" as \"blue bin\"') \
         && a.textContent.includes('\"banana\"');",
    )
    .await;

    // Reload: the same task, tree, goals (sent again) and undo history.
    c.refresh().await.unwrap();
    until(&c, 30, "the page after a reload", CONNECTED).await;
    sessions(&shared, 1).await;
    assert_eq!(tree_text(&c).await, built, "the tree restored");
    let task = c
        .execute("return document.getElementById('task').value", vec![])
        .await
        .unwrap();
    assert_eq!(task, "trashpicking");
    let typed = c
        .execute("return document.getElementById('goals-text').value", vec![])
        .await
        .unwrap();
    assert_eq!(typed, goals);
    until(
        &c,
        30,
        "the goals sent again",
        "return document.querySelectorAll('#goals-understood li').length === 2",
    )
    .await;
    assert!(
        text(&c, "#messages")
            .await
            .contains("restored: trashpicking")
    );
    click(&c, "#undo").await;
    until(
        &c,
        10,
        "undo after the reload",
        "return document.getElementById('tree-text').textContent.split('?').length === 2",
    )
    .await;
    click(&c, "#redo").await;
    until(
        &c,
        10,
        "redo",
        &format!(
            "return document.getElementById('tree-text').textContent === {}",
            serde_json::json!(built)
        ),
    )
    .await;

    // Downloads: each format read back by bt-core as the tree on screen.
    let library = NodeLibrary::study();
    let on_screen = import(&built, &library, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let cases = [
        ("xml", Format::Xml),
        ("json", Format::Json),
        ("bt", Format::StringForm),
    ];
    for (format, read_as) in cases {
        click(&c, &format!("#download-{format}")).await;
        let file = downloaded(&downloads, &format!("trashpicking_tree.{format}")).await;
        let back = import(&file, &library, read_as, &Origin::Text(format.into()))
            .unwrap()
            .tree;
        assert_eq!(back.renumbered(), on_screen.renumbered(), "{format}");
    }

    // A dropped connection: XML still downloads meanwhile, then the page reconnects on its
    // own and resumes the session with the same tree.
    c.execute("betr.state.ws.close()", vec![]).await.unwrap();
    until(
        &c,
        5,
        "the page sees the drop",
        "return document.getElementById('connection').textContent.startsWith('disconnected')",
    )
    .await;
    click(&c, "#download-xml").await;
    let offline = downloaded(&downloads, "trashpicking_tree.xml").await;
    assert!(offline.contains("<root"), "{offline}");
    until(&c, 30, "reconnected", CONNECTED).await;
    sessions(&shared, 1).await;
    assert_eq!(tree_text(&c).await, built);
    assert!(
        text(&c, "#messages")
            .await
            .contains("reconnected: trashpicking")
    );
    send_starts_a_run(&c, "Send after the reconnection").await;

    // The same file imported twice is read twice.
    let file = dir.path().join("tree.xml");
    std::fs::write(
        &file,
        bt_core::format::export(&on_screen, &library, Format::Xml),
    )
    .unwrap();
    for n in 1..=2 {
        import_file(&c, &file).await;
        until(&c, 10, "the import", &format!("return document.getElementById('messages').textContent.split('import: tree.xml read').length === {}", n + 1)).await;
    }
    no_console_errors(&c, "reloads, a dropped connection and downloads").await;
    c.close().await.unwrap();
}

/// The editor's server on `port` (0: one the system picks) in a runtime of its own, so that
/// stopping it ends every connection and session at once, as a killed server would; with
/// the port it listens on.
fn server_on(port: u16) -> (tokio::runtime::Runtime, u16) {
    let rt = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(1)
        .enable_all()
        .build()
        .unwrap();
    let listener = rt.block_on(async {
        // The old server's socket may take a moment to go.
        let start = Instant::now();
        loop {
            match tokio::net::TcpListener::bind(("127.0.0.1", port)).await {
                Ok(l) => return l,
                Err(_) if start.elapsed() < Duration::from_secs(10) => {
                    tokio::time::sleep(Duration::from_millis(100)).await;
                }
                Err(e) => panic!("port {port}: {e}"),
            }
        }
    });
    let port = listener.local_addr().unwrap().port();
    rt.spawn(run(listener, Shared::default()));
    (rt, port)
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn the_editor_survives_a_server_restart() {
    let dir = tempfile::tempdir().unwrap();
    // The first server's port is the system's pick (a port picked and freed beforehand
    // could be taken by a parallel test); only the restart asks for a given one.
    let (server, port) = tokio::task::spawn_blocking(|| server_on(0)).await.unwrap();
    let (_driver, c) = browser(&dir.path().join("profile")).await;
    c.goto(&format!("http://127.0.0.1:{port}/")).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "cubes_and_bowl").await;
    c.execute("document.querySelector('#tree .node').click()", vec![])
        .await
        .unwrap();
    click(&c, "#palette [data-add='grasp']").await;
    type_goals(&c, "put the green cube in the bowl").await;
    until(
        &c,
        30,
        "the goal understood",
        "return document.querySelectorAll('#goals-understood li').length === 1",
    )
    .await;
    let built = tree_text(&c).await;

    // The server goes away (every socket with it) and comes back on the same port.
    server.shutdown_background();
    until(
        &c,
        10,
        "the page sees the server gone",
        "return document.getElementById('connection').textContent.startsWith('disconnected')",
    )
    .await;
    let (again, _) = tokio::task::spawn_blocking(move || server_on(port))
        .await
        .unwrap();
    until(&c, 40, "reconnected to the new server", CONNECTED).await;
    until(&c, 20, "the session resumed", "return document.getElementById('messages').textContent.includes('reconnected: cubes_and_bowl')").await;
    assert_eq!(tree_text(&c).await, built, "the tree as it was");
    until(
        &c,
        30,
        "the goals sent again",
        "return document.querySelectorAll('#goals-understood li').length === 1",
    )
    .await;
    send_starts_a_run(&c, "Send on the new server").await;
    no_console_errors(&c, "a server restart").await;
    c.close().await.unwrap();
    again.shutdown_background();
}

//! The web editor replays logs in a real browser (Chromium, as in `browser.rs`): a .btlog
//! BT.CPP 4.8.2 wrote (SubTrees used twice, bt-monitor/tests/data) opened through the Replay
//! log input, a betr episode's log of the cubes task, a broken file dropped on the page.
//! Each log's tree is loaded, its frames fill the slider and color the nodes, and the broken
//! one is refused naming what is wrong, the tree left as it was.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use crate::browser::{CONNECTED, browser, no_console_errors, start_session, until};
use bt_core::prelude::*;
use bt_examples::editor::{Shared, run};
use bt_monitor::btlog::Recorder;
use fantoccini::{Client, Locator};

const BTCPP_NESTED: &[u8] = include_bytes!("../../bt-monitor/tests/data/btcpp_nested.btlog");

/// The cubes task's solution run as `simulate --btlog` runs it: the log's bytes and ticks.
fn cubes_log() -> (Vec<u8>, u64) {
    let sim = bt_sim::TaskSimulator::load("cubes_and_bowl").unwrap();
    let text = include_str!("../../bt-sim/tasks/solutions/cubes_and_bowl.bt");
    let tree = import(text, sim.library(), Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut episode = sim.start(&tree).unwrap();
    let mut log = Recorder::new(&tree, sim.library(), episode.executor_mut(), 1_000_000);
    while episode.end().is_none() {
        episode.tick().unwrap();
        let time = (episode.ticks() - 1) * 200_000;
        log.record(episode.executor_mut(), time);
    }
    (log.finish().to_bytes(), episode.ticks())
}

async fn open(c: &Client, path: &std::path::Path) {
    let input = c.find(Locator::Css("#log-file")).await.unwrap();
    input.send_keys(&path.display().to_string()).await.unwrap();
}

/// Shows the slider's last frame, as a person dragging it to the end.
async fn last_frame(c: &Client) {
    c.execute(
        "const s = document.getElementById('slider'); s.value = s.max; \
         s.dispatchEvent(new Event('input'));",
        vec![],
    )
    .await
    .unwrap();
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn the_editor_replays_btcpp_and_betr_logs_in_chromium() {
    let dir = tempfile::tempdir().unwrap();
    let nested = dir.path().join("btcpp_nested.btlog");
    std::fs::write(&nested, BTCPP_NESTED).unwrap();
    let (bytes, ticks) = cubes_log();
    let cubes = dir.path().join("cubes.btlog");
    std::fs::write(&cubes, bytes).unwrap();

    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    tokio::spawn(run(listener, Shared::default()));
    let (_driver, c) = browser(&dir.path().join("profile")).await;
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "cubes_and_bowl").await;

    // BT.CPP's own log: 12 nodes, one frame per transition BT.CPP stamped apart.
    open(&c, &nested).await;
    until(
        &c,
        20,
        "BT.CPP's log loads",
        "return document.getElementById('messages').innerText.includes('btcpp_nested.btlog: ') \
         && document.querySelectorAll('#tree .node').length === 12",
    )
    .await;
    until(
        &c,
        5,
        "its first frame colors the root running",
        "return document.querySelector('#tree .node').classList.contains('status-running')",
    )
    .await;
    // The page's frames are bt-monitor's (node ids are pre-order positions, UID - 1).
    let theirs = bt_monitor::btlog::BtLog::from_bytes(BTCPP_NESTED).unwrap();
    let expected: Vec<Vec<(u16, String)>> = theirs
        .frames()
        .iter()
        .map(|f| {
            f.statuses
                .iter()
                .map(|(uid, s)| (uid - 1, s.to_string()))
                .collect()
        })
        .collect();
    let shown = c
        .execute(
            "return betr.state.frames.map((f) => f.statuses.map((s) => [s.node, s.status]))",
            vec![],
        )
        .await
        .unwrap();
    assert_eq!(shown, serde_json::to_value(&expected).unwrap());
    last_frame(&c).await;
    until(
        &c,
        5,
        "its last frame: the root failed (the last SubTree forces failure)",
        "const t = document.getElementById('frame-status').textContent; \
         const s = document.getElementById('slider'); \
         return t.includes(`frame ${Number(s.max) + 1} of ${Number(s.max) + 1}`) \
           && t.includes('root failure')",
    )
    .await;

    // betr's log of an episode: one frame a tick, the root succeeding at the last.
    open(&c, &cubes).await;
    let frames = format!(
        "return document.getElementById('messages').innerText.includes('in {ticks} frames')"
    );
    until(&c, 20, "the episode's log loads", &frames).await;
    last_frame(&c).await;
    let end = format!(
        "return document.getElementById('frame-status').textContent.includes('frame {ticks} of \
         {ticks}') && document.getElementById('frame-status').textContent.includes('root success')"
    );
    until(&c, 5, "the episode's last tick", &end).await;
    let nodes = "return document.querySelectorAll('#tree .node').length";
    let before = c.execute(nodes, vec![]).await.unwrap();

    // A broken file dropped on the page: refused by name, the tree kept.
    c.execute(
        "const dt = new DataTransfer(); \
         dt.items.add(new File([new Uint8Array([66, 84, 67, 80, 80])], 'broken.btlog')); \
         document.getElementById('tree').dispatchEvent(new DragEvent('drop', \
           {dataTransfer: dt, bubbles: true, cancelable: true}));",
        vec![],
    )
    .await
    .unwrap();
    until(
        &c,
        5,
        "the broken log refused",
        "return document.getElementById('messages').innerText \
         .includes('broken.btlog: not a BT.CPP FileLogger2 log')",
    )
    .await;
    assert_eq!(c.execute(nodes, vec![]).await.unwrap(), before);
    // BETR_LOG_SCREENSHOT=FILE keeps a picture of the episode's log at its last tick.
    if let Ok(path) = std::env::var("BETR_LOG_SCREENSHOT") {
        last_frame(&c).await;
        std::fs::write(path, c.screenshot().await.unwrap()).unwrap();
    }
    no_console_errors(&c, "after the replays").await;
    c.close().await.unwrap();
}

//! The editor a person can trust, in Chromium (as in `browser.rs`): suggestions grouped by
//! run with the session's best marked and at most a few per run; a suggestion previewed
//! against the tree on screen (what it adds, removes and changes, its score terms beside
//! the screen tree's) before it loads; Simulate's outcome (how the episode ended, the score
//! term by term, which goals hold, a failure's message at its tick beside its node); the
//! study record downloaded and read back as a session log. `BETR_SCREENSHOT_DIR=DIR` keeps
//! the screenshots (the README's pictures).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use crate::browser::{
    CONNECTED, browser, click, no_console_errors, start_session, text, type_goals, until,
};
use crate::browser_store::downloaded;
use bt_assistant::{LogEntry, LogLine};
use bt_examples::editor::{Shared, run};
use fantoccini::{Client, Locator};
use serde_json::{Value, json};

pub(crate) async fn screenshot(c: &Client, name: &str) {
    let shot = c.screenshot().await.unwrap();
    assert!(shot.starts_with(b"\x89PNG"));
    if let Ok(dir) = std::env::var("BETR_SCREENSHOT_DIR") {
        std::fs::write(std::path::Path::new(&dir).join(name), &shot).unwrap();
    }
}

pub(crate) async fn js(c: &Client, script: &str) -> Value {
    c.execute(script, vec![]).await.unwrap()
}

/// Types `goals` and waits for a suggestion reaching every goal.
pub(crate) async fn goals_until_solved(c: &Client, goals: &str) {
    type_goals(c, goals).await;
    until(
        c,
        120,
        "a suggestion reaching every goal",
        "return document.querySelectorAll('#suggestions tr.reaches').length > 0",
    )
    .await;
}

/// Load best, and wait for the tree on screen.
pub(crate) async fn load_best(c: &Client) {
    click(c, "#load-best").await;
    until(
        c,
        20,
        "the best tree",
        "return document.querySelectorAll('#tree .node').length > 5",
    )
    .await;
}

const TREE_TEXT: &str = "return document.getElementById('tree-text').textContent";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn suggestions_and_outcomes_are_shown_before_they_are_trusted() {
    let dir = tempfile::tempdir().unwrap();
    let profile = dir.path().join("profile");
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    tokio::spawn(run(listener, Shared::default()));
    let (_driver, c) = browser(&profile).await;
    c.set_window_size(1280, 800).await.unwrap();
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "cubes_and_bowl").await;
    let sentence = bt_sim::Scene::task("cubes_and_bowl").unwrap().goal_text;
    goals_until_solved(&c, &sentence).await;
    until(&c, 60, "run 1 finished, in its header", "return [...document.querySelectorAll('#suggestions tr.run-header')].some(h => h.textContent.startsWith('run 1: new goals (finished'))").await;

    // Grouped by run, at most three rows each, one best: the newest row of the newest run.
    let groups = js(&c, "return [...document.querySelectorAll('#suggestions tbody.run')].map(b => b.querySelectorAll('tr:not(.run-header)').length)").await;
    assert!(
        groups
            .as_array()
            .unwrap()
            .iter()
            .all(|n| (1..=3).contains(&n.as_u64().unwrap())),
        "{groups}"
    );
    let best = js(&c, "const b = document.querySelectorAll('#suggestions tr.best'); \
        return b.length === 1 && b[0] === document.querySelector('#suggestions tbody.run tr:not(.run-header)')").await;
    assert_eq!(best, json!(true));

    // Simulate the best: the end, the goals that hold, the score's terms.
    load_best(&c).await;
    let best_text = js(&c, TREE_TEXT).await;
    click(&c, "#simulate").await;
    until(&c, 60, "the outcome", "return document.getElementById('outcome').textContent.includes('Ended: the root succeeded')").await;
    let outcome = text(&c, "#outcome").await;
    assert!(outcome.contains("Goals 3/3, all reached"), "{outcome}");
    assert_eq!(
        js(
            &c,
            "return document.querySelectorAll('#outcome li.holds').length"
        )
        .await,
        json!(3)
    );
    assert!(outcome.contains("total"), "{outcome}");
    // Part way through, the running node is the current one on the tree.
    c.execute("const s = document.getElementById('slider'); s.value = Math.floor(s.max / 2); s.dispatchEvent(new Event('input'));", vec![]).await.unwrap();
    until(
        &c,
        10,
        "the running node marked",
        "return document.querySelectorAll('#tree .node.current').length === 1",
    )
    .await;
    screenshot(&c, "editor_outcome.png").await;

    // An edit clears the old episode; the best suggestion then shows what it adds back.
    c.execute(
        "document.querySelectorAll('#tree > div > .children > div > .node')[0].click()",
        vec![],
    )
    .await
    .unwrap();
    click(&c, "#delete").await;
    until(&c, 10, "the episode cleared", "return document.getElementById('outcome').textContent === '' && document.getElementById('slider').max === '0'").await;
    click(&c, "#suggestions tr.best").await;
    until(&c, 10, "the diff", "return document.querySelectorAll('#suggestion-preview .diff-summary li.diff-added').length > 0 \
        && document.querySelectorAll('#suggestion-preview .preview-node .node.diff-added').length > 0").await;
    until(&c, 60, "the terms side by side", "const h = [...document.querySelectorAll('#preview-terms table.terms th')].map(t => t.textContent); \
        return h.includes('on screen') && h.includes('suggestion');").await;
    // The canvas shows the suggestion with the diff's marks; the outline keeps the user's tree.
    let canvas = js(&c, "return [document.getElementById('canvas').classList.contains('previewing'), \
        document.querySelectorAll('#canvas .cnode.diff-added').length > 0, !document.getElementById('canvas-banner').hidden]").await;
    assert_eq!(canvas, json!([true, true, true]));
    let screen_before = js(&c, TREE_TEXT).await;
    assert_ne!(screen_before, best_text, "the preview loads nothing");
    screenshot(&c, "editor_suggestion_diff.png").await;
    click(&c, "#banner-load").await;
    until(
        &c,
        10,
        "the suggestion loaded",
        &format!(
            "return document.getElementById('tree-text').textContent === {best_text} \
        && document.getElementById('suggestion-preview').hidden && !document.getElementById('canvas').classList.contains('previewing')"
        ),
    )
    .await;

    // A tree that fails: the failure's message at its tick, beside its node.
    let file = dir.path().join("blocked.bt");
    std::fs::write(
        &file,
        "s( move to \"blue cube\" (-0.4, 0.0) 0.0! grasp \"blue cube\"! )",
    )
    .unwrap();
    let input = c.find(Locator::Css("#xml-file")).await.unwrap();
    input.send_keys(&file.display().to_string()).await.unwrap();
    until(
        &c,
        10,
        "the imported tree",
        "return document.getElementById('tree-text').textContent.includes('grasp \"blue cube\"')",
    )
    .await;
    click(&c, "#simulate").await;
    until(
        &c,
        60,
        "the failed outcome",
        "return document.getElementById('outcome').textContent.includes('Ended: the root failed')",
    )
    .await;
    until(
        &c,
        10,
        "the failure at its tick",
        "return document.getElementById('frame-status').textContent.includes('failed: grasp')",
    )
    .await;
    let beside = text(&c, "#tree .node .err").await;
    assert!(beside.contains("blocked"), "{beside}");

    // The study record: every action with its time and tree, every event, as a session log.
    click(&c, "#download-record").await;
    let record = downloaded(
        &profile.join("downloads"),
        "cubes_and_bowl_study_record.jsonl",
    )
    .await;
    let lines: Vec<LogLine> = record
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let calls: Vec<(&str, &Value)> = lines
        .iter()
        .filter_map(|l| match &l.entry {
            LogEntry::Call { name, args } => Some((name.as_str(), args)),
            LogEntry::Event(_) => None,
        })
        .collect();
    let names: Vec<&str> = calls.iter().map(|(n, _)| *n).collect();
    for want in [
        "editor.start",
        "editor.goals",
        "editor.load best",
        "editor.simulate",
        "editor.delete",
        "editor.import blocked.bt",
    ] {
        assert!(names.contains(&want), "{want} not in {names:?}");
    }
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("editor.load suggestion of run ")),
        "{names:?}"
    );
    for (name, args) in &calls[1..] {
        assert!(
            args["tree"]["root"].is_object(),
            "{name}: the tree after it"
        );
    }
    assert!(lines.windows(2).all(|w| w[0].t <= w[1].t), "times in order");
    let events = bt_assistant::read_events(record.as_bytes(), "the study record").unwrap();
    assert!(
        events
            .iter()
            .any(|e| matches!(e, bt_assistant::Event::Improved { .. }))
    );
    assert!(
        events
            .iter()
            .any(|e| matches!(e, bt_assistant::Event::Finished { .. }))
    );
    no_console_errors(&c, "suggestions, outcomes and the record").await;
    c.close().await.unwrap();
}

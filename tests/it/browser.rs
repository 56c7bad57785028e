//! The reference web editor in a real browser: Debian's Chromium, headless,
//! driven through WebDriver (chromedriver) with fantoccini. A person's session: pick the
//! task, type its sentence, wait for a suggestion that reaches every goal, load it, lock a
//! node, Send again, simulate and step through the ticks, export XML (parsed by bt-core),
//! enter a bad parameter (the server's message beside the node, undo restores), reload, and
//! goals of the user's own (trashpicking with the bins swapped) turning a suggestion green,
//! a second tab as a session of its own. Chromium's console stays clean throughout: the page
//! runs under its Content-Security-Policy with nothing refused.
//!
//! Needs /usr/bin/chromium and /usr/bin/chromedriver: `bash .ci/browser_check` installs them
//! and runs this test. `BETR_SCREENSHOT=FILE` also writes the screenshot there.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::prelude::*;
use bt_examples::editor::{Shared, run};
use fantoccini::{Client, ClientBuilder, Locator};
use serde_json::{Value, json};
use std::time::{Duration, Instant};

pub(crate) struct Driver(std::process::Child);

impl Drop for Driver {
    fn drop(&mut self) {
        let _ = self.0.kill();
        let _ = self.0.wait();
    }
}

/// Starts chromedriver on a port it picks itself (`--port=0`) and reads that port from the
/// line it prints. Picking a free port here and handing it over raced: two tests in parallel
/// could be handed the same just-released port, and one then spoke to the other's process
/// (a CI run failed so, with "connection reset" on creating the session).
fn start_chromedriver() -> (Driver, u16) {
    use std::io::BufRead as _;
    let mut child = std::process::Command::new("/usr/bin/chromedriver")
        .arg("--port=0")
        .stdout(std::process::Stdio::piped())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("chromedriver (bash .ci/browser_check installs it)");
    let stdout = child.stdout.take().expect("piped stdout");
    let driver = Driver(child);
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut lines = std::io::BufReader::new(stdout).lines();
        for line in lines.by_ref().map_while(Result::ok) {
            if let Some(rest) = line.split("started successfully on port ").nth(1) {
                let _ = tx.send(rest.trim_end_matches('.').trim().parse::<u16>());
                break;
            }
        }
        // Keeps draining, so a chatty chromedriver never blocks on a full pipe.
        lines.for_each(drop);
    });
    let port = rx
        .recv_timeout(Duration::from_secs(20))
        .expect("chromedriver did not say its port within 20 s")
        .expect("chromedriver printed a port that is not a number");
    (driver, port)
}

pub(crate) async fn browser(profile: &std::path::Path) -> (Driver, Client) {
    let (driver, port) = start_chromedriver();
    let mut caps = serde_json::Map::new();
    caps.insert("goog:loggingPrefs".into(), json!({"browser": "ALL"}));
    caps.insert(
        "goog:chromeOptions".into(),
        json!({
            "binary": "/usr/bin/chromium",
            "args": ["--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage",
                     "--disable-quic", "--no-first-run", "--disable-background-networking",
                     "--disable-component-update", "--disable-sync", "--window-size=1500,1000",
                     format!("--user-data-dir={}", profile.display())],
            // Downloads land in the profile's folder, without asking.
            "prefs": {"download.default_directory": profile.join("downloads").display().to_string(),
                      "download.prompt_for_download": false},
        }),
    );
    let connector = hyper_util::client::legacy::connect::HttpConnector::new();
    let client = ClientBuilder::new(connector)
        .capabilities(caps)
        .connect(&format!("http://127.0.0.1:{port}"))
        .await
        .unwrap();
    (driver, client)
}

/// chromedriver's console log (`POST /session/{id}/se/log`, a vendor command W3C
/// WebDriver lacks): the page's console messages since the last call, CSP violations
/// among them.
#[derive(Debug)]
struct BrowserLog;

impl fantoccini::wd::WebDriverCompatibleCommand for BrowserLog {
    fn endpoint(
        &self,
        base: &url::Url,
        session: Option<&str>,
    ) -> Result<url::Url, url::ParseError> {
        base.join(&format!("session/{}/se/log", session.unwrap_or_default()))
    }
    fn method_and_body(&self, _: &url::Url) -> (http::Method, Option<String>) {
        (
            http::Method::POST,
            Some(json!({"type": "browser"}).to_string()),
        )
    }
}

/// Fails on any console error or warning of the page (a CSP violation, a failed load,
/// an exception) since the last check.
pub(crate) async fn no_console_errors(c: &Client, when: &str) {
    let log = c.issue_cmd(BrowserLog).await.unwrap();
    let bad: Vec<&Value> = log
        .as_array()
        .unwrap()
        .iter()
        .filter(|e| matches!(e["level"].as_str(), Some("SEVERE" | "WARNING")))
        .collect();
    assert!(bad.is_empty(), "{when}: console errors {bad:#?}");
}

/// Waits (up to `secs`) until `script` returns true in the page.
pub(crate) async fn until(c: &Client, secs: u64, what: &str, script: &str) {
    let start = Instant::now();
    loop {
        let v = c.execute(script, vec![]).await.unwrap();
        if v == Value::Bool(true) {
            return;
        }
        if start.elapsed() > Duration::from_secs(secs) {
            let messages = c
                .execute(
                    "return document.getElementById('messages').innerText",
                    vec![],
                )
                .await
                .unwrap();
            panic!("{what}: not within {secs} s; the page's messages: {messages}");
        }
        tokio::time::sleep(Duration::from_millis(200)).await;
    }
}

// The page redraws the tree on every event, so an element found a moment ago can be
// replaced before it is clicked or read (WebDriver's stale element reference): find it
// again, a bounded number of times.
pub(crate) async fn click(c: &Client, css: &str) {
    on_element(c, css, "click", |e| async move { e.click().await }).await
}

pub(crate) async fn text(c: &Client, css: &str) -> String {
    on_element(c, css, "read", |e| async move { e.text().await }).await
}

/// `act` on the element `css` names, found again when the page's redraw replaced it.
async fn on_element<T, F, Act>(c: &Client, css: &str, what: &str, act: Act) -> T
where
    Act: Fn(fantoccini::elements::Element) -> F,
    F: std::future::Future<Output = Result<T, fantoccini::error::CmdError>>,
{
    for _ in 0..20 {
        match act(c.find(Locator::Css(css)).await.unwrap()).await {
            Err(e) if e.is_stale_element_reference() => {
                tokio::time::sleep(Duration::from_millis(50)).await;
            }
            done => return done.unwrap(),
        }
    }
    panic!("{css}: replaced on each of 20 tries to {what}");
}

pub(crate) async fn sessions(shared: &Shared, want: usize) {
    let start = Instant::now();
    while shared.sessions() != want {
        assert!(
            start.elapsed() < Duration::from_secs(20),
            "sessions open: {}, want {want}",
            shared.sessions()
        );
        tokio::time::sleep(Duration::from_millis(100)).await;
    }
}

/// Starts a session on `task` from the page, as a person does, and waits for its palette.
pub(crate) async fn start_session(c: &Client, task: &str) {
    click(c, &format!("#task option[value={task}]")).await;
    click(c, "#start").await;
    until(
        c,
        20,
        &format!("the {task} palette"),
        "return document.querySelectorAll('#palette li').length > 5",
    )
    .await;
}

/// Types `goals` into the goals box as a person does and presses Set goals.
pub(crate) async fn type_goals(c: &Client, goals: &str) {
    c.find(Locator::Css("#goals-text"))
        .await
        .unwrap()
        .send_keys(goals)
        .await
        .unwrap();
    click(c, "#set-goals").await;
}

pub(crate) const CONNECTED: &str = "return document.getElementById('connection').textContent === 'connected' \
    && document.querySelectorAll('#task option').length > 0";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn a_person_builds_a_tree_with_the_assistant_in_chromium() {
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    let shared = Shared::default();
    tokio::spawn(run(listener, shared.clone()));
    let profile = std::env::temp_dir().join(format!("betr-chromium-{}", std::process::id()));
    let (_driver, c) = browser(&profile).await;
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    sessions(&shared, 1).await;
    // The page runs under its Content-Security-Policy with nothing refused.
    no_console_errors(&c, "the page loaded").await;

    // Task and goals, as a person types them.
    start_session(&c, "cubes_and_bowl").await;
    let sentence = bt_sim::Scene::task("cubes_and_bowl").unwrap().goal_text;
    type_goals(&c, &sentence).await;
    until(
        &c,
        30,
        "three goals understood",
        "return document.querySelectorAll('#goals-understood li').length === 3",
    )
    .await;
    until(
        &c,
        30,
        "the goal preview",
        "return document.querySelector('#preview svg') !== null",
    )
    .await;
    until(
        &c,
        120,
        "a suggestion reaching every goal",
        "return document.querySelectorAll('#suggestions tr.reaches').length > 0",
    )
    .await;

    // Load best, lock the first subtree, Send again: the run keeps the lock.
    click(&c, "#load-best").await;
    until(
        &c,
        20,
        "the best tree in the editor",
        "return document.querySelectorAll('#tree .node').length > 5",
    )
    .await;
    click(&c, "#tree .children > div:first-child > .node").await;
    click(&c, "#lock").await;
    until(
        &c,
        10,
        "a locked node",
        "return document.querySelectorAll('#tree .node.locked').length === 1",
    )
    .await;
    let locked_label = text(&c, "#tree .node.locked").await;
    click(&c, "#send").await;
    // Run 1 planned the goals; Send's run is run 2 (30 s, the page's budget per run).
    until(
        &c,
        90,
        "Send's run finished",
        "return document.getElementById('run-status').textContent.startsWith('run 2 finished')",
    )
    .await;
    click(&c, "#load-best").await;
    until(
        &c,
        20,
        "the lock kept in the best tree",
        "return document.querySelectorAll('#tree .node.locked').length === 1",
    )
    .await;
    assert_eq!(text(&c, "#tree .node.locked").await, locked_label);

    // Simulate, step the slider: node statuses and the scene at that tick.
    click(&c, "#simulate").await;
    until(
        &c,
        60,
        "the replay",
        "return Number(document.getElementById('slider').max) > 5",
    )
    .await;
    let step = "const s = document.getElementById('slider'); s.value = Math.floor(s.max / 3); \
                s.dispatchEvent(new Event('input')); return s.value;";
    c.execute(step, vec![]).await.unwrap();
    until(&c, 20, "the picture at that tick", "return document.querySelector('#scene svg') !== null && document.getElementById('tick').textContent !== 'tick -'").await;
    until(
        &c,
        10,
        "node statuses on the tree",
        "return document.querySelectorAll('#tree .node.status-running').length > 0",
    )
    .await;
    let tick = text(&c, "#tick").await;
    assert!(tick.starts_with("tick ") && tick != "tick 0", "{tick}");

    // The README's picture: the tree with its statuses at that tick, beside the scene.
    let shot = c.screenshot().await.unwrap();
    assert!(shot.starts_with(b"\x89PNG"));
    if let Ok(path) = std::env::var("BETR_SCREENSHOT") {
        std::fs::write(path, &shot).unwrap();
    }

    // Export XML: bt-core's own reader takes it.
    click(&c, "#export-xml").await;
    until(
        &c,
        20,
        "the XML",
        "return document.getElementById('xml-out').value.includes('<root')",
    )
    .await;
    let xml = c
        .execute("return document.getElementById('xml-out').value", vec![])
        .await
        .unwrap();
    let imported = import(
        xml.as_str().unwrap(),
        &NodeLibrary::study(),
        Format::Xml,
        &Origin::Text("the editor's export".into()),
    )
    .unwrap();
    assert!(imported.tree.size() > 5);

    // A parameter out of range: the server's message beside the node; undo restores it.
    let before = text(&c, "#tree-text").await;
    let select_at_pos = "[...document.querySelectorAll('#tree .node')].find(n => n.textContent.includes(' at pos ')).click()";
    c.execute(select_at_pos, vec![]).await.unwrap();
    let set_offset = "const i = document.querySelector(\"#params input[data-param='offset.0']\"); \
                      i.value = '5'; i.dispatchEvent(new Event('change'));";
    c.execute(set_offset, vec![]).await.unwrap();
    until(
        &c,
        10,
        "the message beside the node",
        "return document.querySelector('#tree .node .err') !== null",
    )
    .await;
    let beside = text(&c, "#tree .node .err").await;
    assert!(beside.contains("outside"), "{beside}");
    click(&c, "#undo").await;
    until(
        &c,
        10,
        "undo",
        "return document.querySelector('#tree .node .err') === null",
    )
    .await;
    assert_eq!(text(&c, "#tree-text").await, before, "nothing lost");

    // Move: Up swaps the top-level subtrees; dragging the last onto the first moves it in.
    let tops = "return [...document.querySelectorAll('#tree > div > .children > div > .node')].map(n => n.textContent)";
    let order = c.execute(tops, vec![]).await.unwrap();
    c.execute(
        "document.querySelectorAll('#tree > div > .children > div > .node')[1].click()",
        vec![],
    )
    .await
    .unwrap();
    click(&c, "#up").await;
    let swapped = c.execute(tops, vec![]).await.unwrap();
    assert_eq!(
        (&swapped[0], &swapped[1]),
        (&order[1], &order[0]),
        "{swapped}"
    );
    let drag = "const rows = document.querySelectorAll('#tree > div > .children > div > .node'); \
                const dt = new DataTransfer(); \
                rows[rows.length - 1].dispatchEvent(new DragEvent('dragstart', {dataTransfer: dt, bubbles: true})); \
                rows[0].dispatchEvent(new DragEvent('drop', {dataTransfer: dt, bubbles: true}));";
    c.execute(drag, vec![]).await.unwrap();
    let moved = c.execute(tops, vec![]).await.unwrap();
    assert_eq!(
        moved.as_array().unwrap().len() + 1,
        order.as_array().unwrap().len(),
        "{moved}"
    );
    click(&c, "#undo").await;
    click(&c, "#undo").await;
    until(
        &c,
        10,
        "undo of both moves",
        &format!(
            "return document.getElementById('tree-text').textContent === {}",
            json!(before)
        ),
    )
    .await;

    // Import XML: delete a subtree, then read the exported file back in.
    let file = profile.with_extension("xml");
    std::fs::write(&file, xml.as_str().unwrap()).unwrap();
    c.execute(
        "document.querySelectorAll('#tree > div > .children > div > .node')[0].click()",
        vec![],
    )
    .await
    .unwrap();
    click(&c, "#delete").await;
    until(
        &c,
        10,
        "the deletion",
        &format!(
            "return document.getElementById('tree-text').textContent !== {}",
            json!(before)
        ),
    )
    .await;
    c.find(Locator::Css("#xml-file"))
        .await
        .unwrap()
        .send_keys(&file.display().to_string())
        .await
        .unwrap();
    until(
        &c,
        10,
        "the imported tree",
        &format!(
            "return document.getElementById('tree-text').textContent === {}",
            json!(before)
        ),
    )
    .await;
    let _ = std::fs::remove_file(file);

    // The editor features from the page. Play steps through the replay.
    click(&c, "#simulate").await;
    until(
        &c,
        60,
        "the replay again",
        "return Number(document.getElementById('slider').max) > 5",
    )
    .await;
    c.execute("const s = document.getElementById('slider'); s.value = 0; s.dispatchEvent(new Event('input'));", vec![]).await.unwrap();
    click(&c, "#play").await;
    until(
        &c,
        20,
        "Play moving the slider",
        "return Number(document.getElementById('slider').value) > 3",
    )
    .await;
    click(&c, "#play").await;
    // Plan in place: a condition from the palette, expanded by the planner into actions.
    c.execute("document.querySelector('#tree .node').click()", vec![])
        .await
        .unwrap();
    click(&c, "#palette [data-add='in']").await;
    let placed =
        "return document.getElementById('tree-text').textContent.split('in \"bowl\"!').length - 1";
    until(
        &c,
        10,
        "the new condition",
        "return document.getElementById('tree-text').textContent.endsWith('in \"bowl\"? )')",
    )
    .await;
    let before_expand = c.execute(placed, vec![]).await.unwrap().as_u64().unwrap();
    click(&c, "#expand").await;
    until(
        &c,
        20,
        "the expanded condition",
        &format!("{placed} > {before_expand}"),
    )
    .await;
    // Complete: proposals, or the answer that nothing is missing.
    click(&c, "#complete").await;
    until(&c, 20, "completions", "return document.querySelectorAll('#completions li').length > 0 || document.getElementById('messages').textContent.includes('nothing is missing')").await;
    // Feedback: the goals reordered, said back.
    c.find(Locator::Css("#feedback-text"))
        .await
        .unwrap()
        .send_keys("No, move the green cube first")
        .await
        .unwrap();
    click(&c, "#feedback").await;
    until(
        &c,
        20,
        "the feedback said back",
        "return document.getElementById('feedback-out').textContent.includes('goal order')",
    )
    .await;
    // The structure switch: off starts a BO run on the tree's parameters.
    click(&c, "#structure").await;
    until(&c, 20, "structure changes off", "const t = document.getElementById('run-status').textContent; \
        return t.includes('structure changes off') || t.includes('(bo)') || t.includes('finished');").await;
    click(&c, "#cancel").await;
    // The bad parameter above is a message on the page, not a console error.
    no_console_errors(&c, "a whole session").await;
    let model = text(&c, "#model").await;
    assert!(
        model.contains("off"),
        "no language model without --llm: {model}"
    );

    // Reload: a new session, the old one closed; the page works again.
    c.refresh().await.unwrap();
    until(&c, 20, "the page after a reload", CONNECTED).await;
    sessions(&shared, 1).await;
    // Goals of the user's own (the bins swapped from the task's): the suggestions that
    // reach them turn green, their goals column counts the user's goals.
    start_session(&c, "trashpicking").await;
    type_goals(&c, "throw the banana into the green bin, the can in the yellow one and the paper into the blue bin").await;
    until(
        &c,
        120,
        "a green suggestion for the swapped bins",
        "const r = document.querySelector('#suggestions tr.reaches'); \
         return r !== null && r.children[3].textContent === '3/3';",
    )
    .await;
    click(&c, "#cancel").await;
    // A second tab is a session of its own; closing it ends that session.
    let first = c.window().await.unwrap();
    let tab = c.new_window(true).await.unwrap();
    c.switch_to_window(tab.handle).await.unwrap();
    c.goto(&url).await.unwrap();
    until(&c, 20, "the second tab", CONNECTED).await;
    sessions(&shared, 2).await;
    c.close_window().await.unwrap();
    c.switch_to_window(first).await.unwrap();
    sessions(&shared, 1).await;
    c.close().await.unwrap();
    sessions(&shared, 0).await;
    let _ = std::fs::remove_dir_all(profile);
}

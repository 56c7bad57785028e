//! The page follows the session, in Chromium at 900 px: panels that do not overlap, the
//! palette in view, the scene's own words and goals placeholder; an edit clears the XML and
//! completion offers of the old tree; a refused feedback clears the previous answer;
//! feedback's new goal order shows in the goals list and the nodes it locks show on the
//! tree; the structure switch starts its run; a task change with work on screen asks first
//! (Keep keeps the session), without work it starts at once. Screenshot:
//! `BETR_SCREENSHOT_DIR=DIR` keeps `editor_900.png`.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use crate::browser::{
    CONNECTED, browser, click, no_console_errors, sessions, start_session, text, until,
};
use crate::browser_trust::{goals_until_solved, js, load_best, screenshot};
use bt_examples::editor::{Shared, run};
use fantoccini::{Client, Locator};
use serde_json::json;

async fn say(c: &Client, feedback: &str) {
    let input = c.find(Locator::Css("#feedback-text")).await.unwrap();
    input.clear().await.unwrap();
    input.send_keys(feedback).await.unwrap();
    click(c, "#feedback").await;
}

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn the_page_follows_the_session_at_900_px() {
    let dir = tempfile::tempdir().unwrap();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    let shared = Shared::default();
    tokio::spawn(run(listener, shared.clone()));
    let (_driver, c) = browser(&dir.path().join("profile")).await;
    c.set_window_size(900, 800).await.unwrap();
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "cubes_and_bowl").await;

    // The layout at 900 px: no panel over another, no sideways scroll, the palette in view.
    let layout = js(&c, "const r = (id) => document.getElementById(id).getBoundingClientRect(); \
        const [l, m, a] = [r('left'), r('middle'), r('right')]; \
        const apart = (p, q) => p.right <= q.left || q.right <= p.left || p.bottom <= q.top || q.bottom <= p.top; \
        return { apart: apart(l, m) && apart(m, a) && apart(l, a), \
                 sideways: document.documentElement.scrollWidth > window.innerWidth, \
                 palette: r('palette').top < window.innerHeight && r('palette').bottom > 0, \
                 messages: r('message-bar').bottom <= window.innerHeight };").await;
    assert_eq!(
        layout,
        json!({"apart": true, "sideways": false, "palette": true, "messages": true})
    );
    // The task's own words: its scene described, a placeholder naming its objects.
    assert!(
        text(&c, "#scene-description")
            .await
            .contains("green cube is on the blue cube")
    );
    let placeholder = js(
        &c,
        "return document.getElementById('goals-text').placeholder",
    )
    .await;
    assert!(
        placeholder.as_str().unwrap().contains("cube"),
        "{placeholder}"
    );
    assert_eq!(
        js(&c, "return document.getElementById('structure').checked").await,
        json!(true)
    );

    let sentence = bt_sim::Scene::task("cubes_and_bowl").unwrap().goal_text;
    goals_until_solved(&c, &sentence).await;
    load_best(&c).await;

    // XML and completion offers belong to the tree they were made for.
    click(&c, "#export-xml").await;
    until(
        &c,
        20,
        "the XML",
        "return !document.getElementById('xml-out').hidden",
    )
    .await;
    c.execute(
        "document.querySelectorAll('#tree > div > .children > div > .node')[0].click()",
        vec![],
    )
    .await
    .unwrap();
    click(&c, "#delete").await;
    click(&c, "#complete").await;
    until(
        &c,
        20,
        "completion offers",
        "return document.querySelectorAll('#completions li').length > 0",
    )
    .await;
    assert_eq!(
        js(&c, "return document.getElementById('xml-out').hidden").await,
        json!(true)
    );
    click(&c, "#undo").await;
    until(
        &c,
        10,
        "the offers gone with the tree",
        "return document.querySelectorAll('#completions li').length === 0",
    )
    .await;

    // Feedback: the new goal order in the goals list; a refusal clears the old answer.
    say(&c, "No, move the green cube first").await;
    until(
        &c,
        20,
        "the goal order said back",
        "return document.getElementById('feedback-out').textContent.includes('goal order')",
    )
    .await;
    until(
        &c,
        30,
        "the goals list in the new order",
        "const g = document.querySelector('#goals-understood li'); \
        return g !== null && g.textContent.includes('green cube');",
    )
    .await;
    say(&c, "sing a song").await;
    until(
        &c,
        20,
        "the refusal",
        "const o = document.querySelectorAll('#feedback-out li'); \
        return o.length === 1 && o[0].classList.contains('error');",
    )
    .await;
    assert!(
        text(&c, "#messages li:first-child")
            .await
            .starts_with("feedback: ")
    );
    // Feedback that locks nodes: the tree it locked, on screen, the nodes marked.
    say(&c, "don't touch the red cube").await;
    until(
        &c,
        30,
        "the locked nodes on the tree",
        "return document.querySelectorAll('#tree .node.locked.named').length > 0",
    )
    .await;

    // The structure switch starts a run of its own, named in the suggestions.
    click(&c, "#structure").await;
    until(&c, 20, "the switch's run", "return [...document.querySelectorAll('#suggestions tr.run-header')].some(h => h.textContent.includes('structure changes off'))").await;
    click(&c, "#cancel").await;
    screenshot(&c, "editor_900.png").await;

    // A new task with work on screen: asked first; Keep keeps the session and its tree.
    let tree = js(
        &c,
        "return document.getElementById('tree-text').textContent",
    )
    .await;
    click(&c, "#task option[value=trashpicking]").await;
    until(
        &c,
        10,
        "the question",
        "return !document.getElementById('task-change').hidden",
    )
    .await;
    click(&c, "#task-change-keep").await;
    assert_eq!(
        js(&c, "return document.getElementById('task').value").await,
        json!("cubes_and_bowl")
    );
    assert_eq!(
        js(
            &c,
            "return document.getElementById('tree-text').textContent"
        )
        .await,
        tree
    );
    click(&c, "#task option[value=trashpicking]").await;
    click(&c, "#task-change-start").await;
    until(
        &c,
        20,
        "the new session",
        "return document.getElementById('scene-description').textContent.includes('bin')",
    )
    .await;
    assert_eq!(
        js(&c, "return document.getElementById('structure').checked").await,
        json!(true),
        "a new session's switch"
    );
    assert_eq!(js(&c, "return document.querySelectorAll('#suggestions tbody.run').length + document.querySelectorAll('#goals-understood li').length").await, json!(0));
    // An empty tree: the next task starts at once.
    click(&c, "#task option[value=tableware]").await;
    until(&c, 20, "tableware started", "return document.getElementById('messages').textContent.includes('start: a session on tableware')").await;
    assert_eq!(
        js(&c, "return document.getElementById('task-change').hidden").await,
        json!(true)
    );
    sessions(&shared, 1).await;
    no_console_errors(&c, "a session followed at 900 px").await;
    c.close().await.unwrap();
}

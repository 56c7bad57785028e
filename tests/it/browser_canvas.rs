//! The tree canvas in Chromium: the tidy layout (no two boxes overlap, one box per node of
//! the outline), collapse and expand, search, zoom, fit and pan, a node dragged to a place
//! the drop indicator shows, a palette entry dropped as a child, multi-select with copy,
//! cut and paste as the string form (read back by bt-core), every node and palette entry
//! reached from the keyboard. Then 500 nodes: the draw time and the frame rate of a pan,
//! measured (printed, not asserted: `--nocapture` shows them). `BETR_SCREENSHOT_DIR=DIR`
//! keeps `editor_canvas.png`.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
#![allow(
    clippy::print_stdout,
    reason = "the 500-node figures are printed for --nocapture"
)]

use crate::browser::{CONNECTED, browser, click, no_console_errors, start_session, until};
use crate::browser_trust::{js, screenshot};
use bt_core::prelude::*;
use bt_examples::editor::{Shared, run};
use fantoccini::{Client, Locator};
use serde_json::{Value, json};

/// Page helpers for synthetic pointer and drag events at a node's box.
const HELPERS: &str = "const cv = document.getElementById('canvas'); \
    const box = (id) => cv.querySelector(`[data-id=\"${id}\"] rect`).getBoundingClientRect(); \
    const ptr = (el, type, x, y, extra = {}) => el.dispatchEvent(new PointerEvent(type, \
        { clientX: x, clientY: y, bubbles: true, pointerId: 1, isPrimary: true, ...extra })); \
    const tree = () => betr.state.tree; \
    const all = (n, out = []) => { out.push(n); for (const c of n.children || []) all(c, out); return out; }; \
    const parent = (id) => all(tree().root).find((n) => (n.children || []).some((c) => c.id === id));";

async fn page(c: &Client, body: &str) -> Value {
    js(c, &format!("{HELPERS} {body}")).await
}

async fn import_text(c: &Client, dir: &std::path::Path, name: &str, text: &str) {
    let file = dir.join(name);
    std::fs::write(&file, text).unwrap();
    let input = c.find(Locator::Css("#xml-file")).await.unwrap();
    input.send_keys(&file.display().to_string()).await.unwrap();
    until(
        c,
        20,
        "the import",
        &format!(
            "return document.getElementById('messages').textContent.includes('import: {name} read')"
        ),
    )
    .await;
}

async fn keys(c: &Client, keys: &str) {
    c.find(Locator::Css("#canvas"))
        .await
        .unwrap()
        .send_keys(keys)
        .await
        .unwrap();
}

/// 180 animation frames, each moving the pointer 2 px with the background held: the frame
/// times and the work of each move.
const PAN: &str = "const done = arguments[arguments.length - 1]; \
    const v = cv.getBoundingClientRect(); const x0 = betr.canvas.view.x; let k = 0; const stamps = []; const work = []; \
    ptr(cv, 'pointerdown', v.left + 3, v.bottom - 3); \
    const step = (now) => { stamps.push(now); const s = performance.now(); ptr(cv, 'pointermove', v.left + 3 + 2 * k, v.bottom - 3); \
        work.push(performance.now() - s); if (++k < 180) return requestAnimationFrame(step); \
        ptr(cv, 'pointerup', v.left + 3 + 2 * k, v.bottom - 3); \
        const gaps = stamps.slice(1).map((t, i) => t - stamps[i]).sort((a, b) => a - b); work.sort((a, b) => a - b); \
        done({ frames: k, seconds: (stamps[stamps.length - 1] - stamps[0]) / 1000, median_gap_ms: gaps[gaps.length >> 1], \
               worst_gap_ms: gaps[gaps.length - 1], median_work_ms: work[work.length >> 1], moved: betr.canvas.view.x - x0, \
               zoom: betr.canvas.view.k }); }; \
    requestAnimationFrame(step);";

const DOWN: &str = "\u{E015}";
const RIGHT: &str = "\u{E014}";
const ENTER: &str = "\u{E007}";
const DELETE: &str = "\u{E017}";
const HOME: &str = "\u{E011}";

#[tokio::test(flavor = "multi_thread", worker_threads = 2)]
#[ignore = "needs Chromium and chromedriver: bash .ci/browser_check"]
async fn the_canvas_draws_edits_and_pans_500_nodes() {
    let dir = tempfile::tempdir().unwrap();
    let listener = tokio::net::TcpListener::bind("127.0.0.1:0").await.unwrap();
    let url = format!("http://{}/", listener.local_addr().unwrap());
    tokio::spawn(run(listener, Shared::default()));
    let (_driver, c) = browser(&dir.path().join("profile")).await;
    c.set_window_size(1280, 800).await.unwrap();
    c.goto(&url).await.unwrap();
    until(&c, 20, "the page connects", CONNECTED).await;
    start_session(&c, "cubes_and_bowl").await;
    let solution = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../bt-sim/tasks/solutions/cubes_and_bowl.bt"
    ))
    .unwrap();
    import_text(&c, dir.path(), "solution.bt", &solution).await;

    // One box per node, none overlapping another.
    let drawn = page(&c, "const r = [...cv.querySelectorAll('.cnode rect')].map((e) => e.getBoundingClientRect()); \
        const apart = r.every((a, i) => r.every((b, j) => i === j || a.right <= b.left + 0.5 || b.right <= a.left + 0.5 \
            || a.bottom <= b.top + 0.5 || b.bottom <= a.top + 0.5)); \
        return { boxes: r.length, outline: document.querySelectorAll('#tree .node').length, apart };").await;
    assert_eq!(drawn["boxes"], drawn["outline"], "{drawn}");
    assert_eq!(drawn["apart"], json!(true));
    let total = drawn["boxes"].as_u64().unwrap();
    screenshot(&c, "editor_canvas.png").await;

    // Collapse the first subtree (its dot), then from the keyboard (to it, +) expand it.
    page(&c, "const id = tree().root.children[0].id; ptr(cv.querySelector(`[data-toggle=\"${id}\"] circle`), 'pointerdown', 0, 0);").await;
    let shown = page(&c, "return cv.querySelectorAll('.cnode').length")
        .await
        .as_u64()
        .unwrap();
    assert!(
        shown < total
            && page(&c, "return cv.querySelector('.hidden-count').textContent")
                .await
                .as_str()
                .unwrap()
                .ends_with(" hidden"),
        "{shown} of {total}"
    );
    keys(&c, &format!("{HOME}{DOWN}+")).await;
    assert_eq!(
        page(&c, "return cv.querySelectorAll('.cnode').length").await,
        json!(total),
        "+ opens it"
    );

    // Search: the hits marked; Enter goes from one to the next.
    let search = c.find(Locator::Css("#canvas-search")).await.unwrap();
    search.send_keys("bowl").await.unwrap();
    let hits = page(&c, "return [cv.querySelectorAll('.cnode.match').length, \
        [...document.querySelectorAll('#tree .node')].filter((n) => n.textContent.includes('bowl')).length]").await;
    assert_eq!(hits[0], hits[1], "{hits}");
    search.send_keys(ENTER).await.unwrap();
    assert!(text_of(&c, "#search-count").await.starts_with("1 of "));
    search.clear().await.unwrap();
    search.send_keys(" ").await.unwrap();

    // Zoom, fit, pan.
    click(&c, "#zoom-fit").await;
    let fits = page(&c, "const w = document.getElementById('canvas-world').getBoundingClientRect(); const v = cv.getBoundingClientRect(); \
        return w.left >= v.left - 1 && w.right <= v.right + 1 && w.top >= v.top - 1 && w.bottom <= v.bottom + 1;").await;
    assert_eq!(fits, json!(true));
    let before = page(&c, "return betr.canvas.view.k")
        .await
        .as_f64()
        .unwrap();
    click(&c, "#zoom-in").await;
    let after = page(&c, "return betr.canvas.view.k")
        .await
        .as_f64()
        .unwrap();
    assert!(
        (after / before - 1.25).abs() < 1e-9 || after == 4.0,
        "{before} -> {after}"
    );
    let panned = page(&c, "const v = cv.getBoundingClientRect(); const x0 = betr.canvas.view.x; \
        ptr(cv, 'pointerdown', v.left + 3, v.bottom - 3); ptr(cv, 'pointermove', v.left + 103, v.bottom - 3); ptr(cv, 'pointerup', v.left + 103, v.bottom - 3); \
        return betr.canvas.view.x - x0;").await;
    assert_eq!(panned.as_f64(), Some(100.0));
    click(&c, "#zoom-fit").await;

    // Drag a node before another: the indicator says where, the drop puts it there.
    let moved = page(&c, "const top = tree().root.children; const [a, b] = [top[2].id, top[0].id]; \
        const p = box(a); const q = box(b); \
        ptr(cv.querySelector(`[data-id=\"${a}\"] rect`), 'pointerdown', p.left + 5, p.top + 5); \
        ptr(cv, 'pointermove', q.left + 3, q.top + q.height / 2); \
        const zone = cv.querySelector('#drop-indicator').dataset.zone; \
        ptr(cv, 'pointerup', q.left + 3, q.top + q.height / 2); \
        return { zone, first: tree().root.children[0].id === a, count: tree().root.children.length };").await;
    assert_eq!(moved, json!({"zone": "before", "first": true, "count": 3}));
    click(&c, "#undo").await;

    // A palette entry dropped as the last child of a control node.
    let dropped = page(&c, "const target = tree().root.children[0]; const n = target.children.length; const r = box(target.id); \
        const dt = new DataTransfer(); document.querySelector(\"#palette [data-add='in']\").dispatchEvent(new DragEvent('dragstart', { dataTransfer: dt, bubbles: true })); \
        const at = { clientX: r.left + r.width / 2, clientY: r.top + r.height / 2, dataTransfer: dt, bubbles: true }; \
        cv.dispatchEvent(new DragEvent('dragover', at)); const zone = cv.querySelector('#drop-indicator').dataset.zone; \
        cv.dispatchEvent(new DragEvent('drop', at)); const t = all(tree().root).find((x) => x.id === target.id); \
        return { zone, added: t.children.length - n, leaf: t.children[t.children.length - 1].leaf.behavior };").await;
    assert_eq!(dropped, json!({"zone": "child", "added": 1, "leaf": "in"}));
    click(&c, "#undo").await;
    // ... and on the right end of a leaf: after it, as its next sibling.
    let after = page(&c, "const leaf = all(tree().root).find((x) => x.leaf); const p = parent(leaf.id); const k = p.children.indexOf(leaf); \
        const r = box(leaf.id); const dt = new DataTransfer(); \
        document.querySelector(\"#palette [data-add='grasp']\").dispatchEvent(new DragEvent('dragstart', { dataTransfer: dt, bubbles: true })); \
        const at = { clientX: r.right - 2, clientY: r.top + r.height / 2, dataTransfer: dt, bubbles: true }; \
        cv.dispatchEvent(new DragEvent('dragover', at)); const zone = cv.querySelector('#drop-indicator').dataset.zone; \
        cv.dispatchEvent(new DragEvent('drop', at)); const q = parent(leaf.id); \
        return { zone, next: q.children[k + 1].leaf.behavior, at: q.children.indexOf(all(tree().root).find((x) => x.id === leaf.id)) === k };").await;
    assert_eq!(after, json!({"zone": "after", "next": "grasp", "at": true}));
    click(&c, "#undo").await;

    // Two subtrees chosen with Ctrl + click: copied as the string form, cut, pasted back.
    page(&c, "for (const n of tree().root.children.slice(0, 2)) { const r = box(n.id); const el = cv.querySelector(`[data-id=\"${n.id}\"] rect`); \
        ptr(el, 'pointerdown', r.left + 4, r.top + 4, { ctrlKey: true }); ptr(cv, 'pointerup', r.left + 4, r.top + 4, { ctrlKey: true }); }").await;
    assert_eq!(
        page(&c, "return cv.querySelectorAll('.cnode.selected').length").await,
        json!(2)
    );
    click(&c, "#copy").await;
    until(
        &c,
        10,
        "the copy",
        "return document.getElementById('clipboard').value.split('\\n').length === 2",
    )
    .await;
    let copied = page(&c, "return document.getElementById('clipboard').value").await;
    for line in copied.as_str().unwrap().lines() {
        import(
            line,
            &NodeLibrary::study(),
            Format::StringForm,
            &Origin::Text("the copy".into()),
        )
        .unwrap();
    }
    click(&c, "#cut").await;
    until(
        &c,
        10,
        "the cut",
        "return betr.state.tree.root.children.length === 1",
    )
    .await;
    page(&c, "const r = box(tree().root.id); ptr(cv.querySelector(`[data-id=\"${tree().root.id}\"] rect`), 'pointerdown', r.left + 4, r.top + 4); ptr(cv, 'pointerup', r.left + 4, r.top + 4);").await;
    click(&c, "#paste").await;
    until(
        &c,
        10,
        "the paste",
        "return betr.state.tree.root.children.length === 3",
    )
    .await;
    let text = page(
        &c,
        "return document.getElementById('tree-text').textContent",
    )
    .await;
    for line in copied.as_str().unwrap().lines() {
        assert!(text.as_str().unwrap().contains(line), "{line} pasted");
    }

    // The keyboard alone: to the root's second child, choose it, delete it.
    keys(&c, &format!("{HOME}{DOWN}{RIGHT}{ENTER}{DELETE}")).await;
    until(
        &c,
        10,
        "deleted from the keyboard",
        "return betr.state.tree.root.children.length === 2",
    )
    .await;
    // A palette entry from the keyboard: focused, Enter adds it to the chosen node.
    js(
        &c,
        "document.querySelector(\"#palette [data-add='grasp']\").focus()",
    )
    .await;
    c.active_element()
        .await
        .unwrap()
        .send_keys(ENTER)
        .await
        .unwrap();
    until(
        &c,
        10,
        "added from the keyboard",
        "return document.getElementById('tree-text').textContent.includes('grasp \"')",
    )
    .await;

    // 500 nodes: the whole draw, then a pan, frame by frame.
    let subtree =
        "f( \"red cube\" in \"bowl\"? s( grasp \"red cube\"! place \"red cube\" in \"bowl\"! ) ) ";
    let big = format!("s( {})", subtree.repeat(100));
    import_text(&c, dir.path(), "big.bt", &big).await;
    let count = page(&c, "return cv.querySelectorAll('.cnode').length").await;
    assert_eq!(count, json!(501));
    let draw = page(&c, "const t = []; for (let i = 0; i < 15; i++) { const s = performance.now(); betr.canvas.render(); t.push(performance.now() - s); } \
        t.sort((a, b) => a - b); return t[7];").await;
    // The browser's own frame rate with nothing to do, for comparison.
    let idle = c.execute_async("const done = arguments[arguments.length - 1]; const stamps = []; \
        const step = (now) => { stamps.push(now); if (stamps.length < 60) return requestAnimationFrame(step); \
            done((stamps.length - 1) / ((stamps[stamps.length - 1] - stamps[0]) / 1000)); }; requestAnimationFrame(step);", vec![]).await.unwrap();
    // ... and moving one small box a frame: what any visible change costs in this browser.
    let one_box = c.execute_async("const done = arguments[arguments.length - 1]; const stamps = []; \
        const d = document.createElement('div'); d.style.cssText = 'position:fixed;left:0;top:0;width:10px;height:10px;background:red'; \
        document.body.appendChild(d); \
        const step = (now) => { stamps.push(now); d.style.transform = `translateX(${stamps.length}px)`; \
            if (stamps.length < 60) return requestAnimationFrame(step); d.remove(); \
            done((stamps.length - 1) / ((stamps[stamps.length - 1] - stamps[0]) / 1000)); }; requestAnimationFrame(step);", vec![]).await.unwrap();
    // A pan of 180 frames, 2 px each: at the first view (labels readable, new parts of the
    // tree coming into view) and at Fit (the whole tree, boxes only).
    let mut pans = Vec::new();
    for fit in [false, true] {
        if fit {
            click(&c, "#zoom-fit").await;
        }
        let pan = c
            .execute_async(&format!("{HELPERS} {PAN}"), vec![])
            .await
            .unwrap();
        let fps = (pan["frames"].as_f64().unwrap() - 1.0) / pan["seconds"].as_f64().unwrap();
        println!(
            "500 nodes, zoom {:.2}: draw {draw} ms (median of 15); pan {fps:.1} frames/s (median frame {} ms, worst {} ms) over {} frames; the idle page {idle:.1} frames/s, one small box moved a frame {one_box:.1} frames/s",
            pan["zoom"], pan["median_gap_ms"], pan["worst_gap_ms"], pan["frames"]
        );
        pans.push(pan);
    }
    for pan in pans {
        assert!(pan["moved"].as_f64().unwrap() > 300.0, "{pan}");
    }
    no_console_errors(&c, "the canvas").await;
    c.close().await.unwrap();
}

async fn text_of(c: &Client, css: &str) -> String {
    crate::browser::text(c, css).await
}

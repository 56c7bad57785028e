// The tree as a graph (the outline is the second view): a tidy top-down layout (layout.js)
// drawn in SVG, status colours, zoom (wheel, buttons), pan (drag the background), fit,
// collapse and expand (the dot under a node, or - and +), search by name, nodes moved by
// dragging them and palette entries dropped where the indicator shows (before, after, as
// child), multi-select (Ctrl or Shift + click), and every node reachable from the keyboard.

import { $, state } from "./state.js";
import { tidy, NODE_HEIGHT } from "./layout.js";
import { label, nodes, find, parentOf, moveTo, insertNew, renderTree } from "./tree.js";
import { removeSelected, copySelected, cutSelected, paste } from "./clipboard.js";

const SVG = "http://www.w3.org/2000/svg";
const CHAR = 7.3; // px per character of the 12 px monospace labels
const MAX_CHARS = 34; // longer labels are cut, the whole one in the tooltip
const PAD = 20; // around the drawing, pixels
const FAR = 0.35; // below this zoom, labels are not drawn
const READABLE = 0.6; // the least zoom a new tree is first shown at
// The drawing is one <svg> on a compositor layer of its own: a zoom draws it again at the
// new scale (inside the svg), a pan only moves the layer (a CSS translation), so panning
// paints nothing. screen = (world + offset) * k + (x, y).
const view = { x: 0, y: 0, k: 1 };
const offset = { x: PAD, y: PAD };
let layout = { placed: new Map(), bounds: { left: 0, right: 0, bottom: 0 } };
const collapsed = new Set();
let focus = null; // the node the keyboard is on
let matches = [];
let drag = null; // { kind: "pan" | "node", ... } while a pointer is down
let drawn = null; // the tree object last drawn

const svg = (tag, attrs = {}) => {
  const e = document.createElementNS(SVG, tag);
  for (const [k, v] of Object.entries(attrs)) e.setAttribute(k, v);
  return e;
};

const shortLabel = (n) => {
  const t = label(n);
  return t.length > MAX_CHARS ? `${t.slice(0, MAX_CHARS - 1)}…` : t;
};
const kindMark = (n) => (n.leaf ? (n.leaf.kind === "condition" ? "◇ " : "▶ ") : n.control === "fallback" ? "? " : n.control ? "→ " : "◆ ");
const diffMark = (n) => (state.preview ? { "diff-added": "+ ", "diff-changed": "~ " }[state.preview.marks.get(n.id)] || "" : "");
const boxWidth = (n) => (diffMark(n).length + shortLabel(n).length + 2) * CHAR + 14;
// Collapsed subtrees are the user's tree's; a previewed suggestion is drawn whole.
const folded = (n) => !state.preview && collapsed.has(n.id);

/// Draws the tree on screen with its statuses, selection, marks and search hits; while a
/// suggestion is previewed (`state.preview`), that tree with its diff's marks instead.
export function renderCanvas() {
  const world = $("canvas-world");
  if (!world) return;
  world.innerHTML = "";
  $("canvas").classList.toggle("previewing", Boolean(state.preview));
  $("canvas-banner").hidden = !state.preview;
  const shown = state.preview ? state.preview.tree : state.tree;
  if (!shown) return;
  const root = shown.root;
  if (!state.preview) for (const id of [...collapsed]) if (!find(id)) collapsed.delete(id);
  layout = tidy(root, boxWidth, folded);
  const edges = svg("g", { class: "edges" });
  const boxes = svg("g", { class: "boxes" });
  const hits = new Set(matches);
  const walk = (n) => {
    const p = layout.placed.get(n.id);
    const kids = folded(n) ? [] : n.children || [];
    for (const c of kids) {
      const q = layout.placed.get(c.id);
      const mid = p.y + NODE_HEIGHT + 14;
      edges.appendChild(svg("path", { d: `M${p.x},${p.y + NODE_HEIGHT} V${mid} H${q.x} V${q.y}` }));
      walk(c);
    }
    const cls = state.preview ? `cnode ${state.preview.marks.get(n.id) || ""}` : nodeClass(n, hits);
    const g = svg("g", { class: cls, "data-id": n.id, transform: `translate(${p.x - p.w / 2},${p.y})` });
    g.appendChild(svg("rect", { width: p.w, height: NODE_HEIGHT, rx: 5 }));
    const text = svg("text", { x: 7, y: 17 });
    text.textContent = diffMark(n) + kindMark(n) + shortLabel(n);
    g.appendChild(text);
    const title = svg("title");
    title.textContent = label(n) + (state.failures.get(n.id) ? `\n${state.failures.get(n.id)}` : "") + (state.errors.get(n.id) ? `\n${state.errors.get(n.id)}` : "");
    g.appendChild(title);
    if ((n.children || []).length) {
      const hidden = folded(n) ? nodes(n).length - 1 : 0;
      const toggle = svg("g", { class: "toggle", "data-toggle": n.id, transform: `translate(${p.w / 2},${NODE_HEIGHT + 1})` });
      toggle.appendChild(svg("circle", { r: 6 }));
      const t = svg("text", { y: 3.5, "text-anchor": "middle" });
      t.textContent = hidden ? "+" : "−";
      toggle.appendChild(t);
      if (hidden) {
        const count = svg("text", { x: 10, y: 4, class: "hidden-count" });
        count.textContent = `${hidden} hidden`;
        toggle.appendChild(count);
      }
      g.appendChild(toggle);
    }
    boxes.appendChild(g);
  };
  walk(root);
  world.append(edges, boxes);
  world.appendChild(svg("g", { id: "drop-indicator" }));
  const { left, right, bottom } = layout.bounds;
  offset.x = PAD - left;
  offset.y = PAD;
  size.w = right - left + 2 * PAD;
  size.h = bottom + 2 * PAD;
  scaled = null;
  // A tree loaded (or put back by undo) is shown whole; an edit keeps the view.
  if (shown !== drawn) {
    drawn = shown;
    overview();
  } else applyView();
}

function nodeClass(n, hits) {
  const c = ["cnode"];
  const status = state.statuses && state.statuses.get(n.id);
  if (status) c.push(`status-${status}`);
  if (n.id === state.running) c.push("current");
  if (state.selection.has(n.id)) c.push("selected");
  if (n.id === focus) c.push("focused");
  if (n.locked) c.push("locked");
  if (hits.has(n.id)) c.push("match");
  if (state.failures.get(n.id) || state.errors.get(n.id)) c.push("has-error");
  const mark = state.marks.get(n.id);
  if (mark) c.push(mark);
  return c.join(" ");
}

const size = { w: 0, h: 0 }; // the drawing's, at scale 1
let scaled = null; // the scale the drawing was last drawn at

function applyView() {
  const drawing = $("canvas-svg");
  if (scaled !== view.k) {
    scaled = view.k;
    drawing.setAttribute("width", Math.ceil(size.w * view.k));
    drawing.setAttribute("height", Math.ceil(size.h * view.k));
    $("canvas-world").setAttribute("transform", `scale(${view.k}) translate(${offset.x},${offset.y})`);
    // Far out, labels would be a pixel high: boxes only (their tooltips keep the names).
    drawing.classList.toggle("far", view.k < FAR);
  }
  $("canvas-layer").style.transform = `translate(${view.x}px, ${view.y}px)`;
  const level = `${Math.round(view.k * 100)} %`;
  if ($("zoom-level").textContent !== level) $("zoom-level").textContent = level;
}

/// Zooms so the whole tree fits the canvas.
export function fit() {
  const box = $("canvas").getBoundingClientRect();
  const { left, right, bottom } = layout.bounds;
  const w = right - left + 2 * PAD;
  const h = bottom + 2 * PAD;
  view.k = Math.max(0.1, Math.min(1.5, box.width / w, box.height / h));
  view.x = (box.width - w * view.k) / 2;
  view.y = 0;
  applyView();
}

/// A new tree's first view: whole if it is readable so, else readable with its root at the
/// top centre (pan or Fit for the rest).
function overview() {
  fit();
  if (view.k >= READABLE) return;
  const box = $("canvas").getBoundingClientRect();
  const root = layout.placed.get((state.preview ? state.preview.tree : state.tree).root.id);
  view.k = READABLE;
  view.x = box.width / 2 - (root.x + offset.x) * view.k;
  view.y = 0;
  applyView();
}

function zoom(factor, cx, cy) {
  const k = Math.max(0.1, Math.min(4, view.k * factor));
  view.x = cx - ((cx - view.x) * k) / view.k;
  view.y = cy - ((cy - view.y) * k) / view.k;
  view.k = k;
  applyView();
}

/// Screen (client) coordinates to the layout's.
function toWorld(clientX, clientY) {
  const box = $("canvas").getBoundingClientRect();
  const sx = clientX - box.left;
  const sy = clientY - box.top;
  return { x: (sx - view.x) / view.k - offset.x, y: (sy - view.y) / view.k - offset.y, sx, sy };
}

/// The node under a world point and where a drop there goes: before, after or as child.
function dropTarget(w) {
  for (const [id, p] of layout.placed) {
    if (w.x < p.x - p.w / 2 - 6 || w.x > p.x + p.w / 2 + 6 || w.y < p.y - 4 || w.y > p.y + NODE_HEIGHT + 14) continue;
    const n = find(id);
    const takesChildren = Boolean(n.control);
    const root = id === state.tree.root.id;
    const f = (w.x - (p.x - p.w / 2)) / p.w;
    let zone = f < 0.3 ? "before" : f > 0.7 ? "after" : takesChildren ? "child" : f < 0.5 ? "before" : "after";
    if (root) zone = "child";
    if (!takesChildren && zone === "child") zone = "after";
    return { id, zone };
  }
  return null;
}

function showDrop(t) {
  const g = $("drop-indicator");
  if (!g) return;
  g.innerHTML = "";
  g.removeAttribute("data-zone");
  if (!t) return;
  const p = layout.placed.get(t.id);
  g.setAttribute("data-zone", t.zone);
  g.setAttribute("data-target", t.id);
  if (t.zone === "child") {
    g.appendChild(svg("rect", { class: "drop-child", x: p.x - p.w / 2, y: p.y + NODE_HEIGHT + 4, width: p.w, height: 10, rx: 3 }));
  } else {
    const x = t.zone === "before" ? p.x - p.w / 2 - 6 : p.x + p.w / 2 + 6;
    g.appendChild(svg("line", { class: "drop-line", x1: x, x2: x, y1: p.y - 4, y2: p.y + NODE_HEIGHT + 4 }));
  }
}

// ---- pointer: select, move, pan, palette drops ----------------------------------------

function nodeOf(e) {
  const g = e.target.closest && e.target.closest("[data-id]");
  return g ? Number(g.dataset.id) : null;
}

function pointerDown(e) {
  // A previewed suggestion is looked at, not edited: only the view moves.
  if (state.preview) {
    drag = { kind: "pan", sx: e.clientX, sy: e.clientY, x: view.x, y: view.y };
    return;
  }
  const toggle = e.target.closest && e.target.closest("[data-toggle]");
  if (toggle) {
    toggleCollapse(Number(toggle.dataset.toggle));
    return;
  }
  const id = nodeOf(e);
  $("canvas").focus({ preventScroll: true });
  safeCapture(e.pointerId);
  if (id === null) {
    drag = { kind: "pan", sx: e.clientX, sy: e.clientY, x: view.x, y: view.y };
    return;
  }
  drag = { kind: "node", id, sx: e.clientX, sy: e.clientY, moved: false, extend: e.ctrlKey || e.metaKey || e.shiftKey };
}

function safeCapture(pointerId) {
  try {
    $("canvas").setPointerCapture(pointerId);
  } catch {
    // A synthetic pointer (tests) has nothing to capture.
  }
}

function pointerMove(e) {
  if (!drag) return;
  if (drag.kind === "pan") {
    view.x = drag.x + e.clientX - drag.sx;
    view.y = drag.y + e.clientY - drag.sy;
    applyView();
    return;
  }
  if (!drag.moved && Math.hypot(e.clientX - drag.sx, e.clientY - drag.sy) < 5) return;
  drag.moved = true;
  const t = dropTarget(toWorld(e.clientX, e.clientY));
  showDrop(t && t.id !== drag.id ? t : null);
}

function pointerUp(e) {
  const d = drag;
  drag = null;
  if (!d || d.kind !== "node") return;
  if (!d.moved) {
    choose(d.id, d.extend);
    return;
  }
  showDrop(null);
  const t = dropTarget(toWorld(e.clientX, e.clientY));
  if (t && t.id !== d.id) moveTo(d.id, t.id, t.zone);
}

/// Selects node `id` (alone, or added to / taken from the selection with `extend`).
export function choose(id, extend = false) {
  if (extend) {
    if (state.selection.has(id)) state.selection.delete(id);
    else state.selection.add(id);
  } else state.selection = new Set([id]);
  state.selected = state.selection.has(id) ? id : [...state.selection].pop() ?? null;
  focus = id;
  renderTree();
}

function paletteDragOver(e) {
  if (!e.dataTransfer || ![...e.dataTransfer.types].includes("application/x-betr-palette")) return;
  e.preventDefault();
  showDrop(dropTarget(toWorld(e.clientX, e.clientY)));
}

function paletteDrop(e) {
  if (state.preview) return;
  if (!e.dataTransfer || ![...e.dataTransfer.types].includes("application/x-betr-palette")) return;
  e.preventDefault();
  e.stopPropagation();
  showDrop(null);
  const t = dropTarget(toWorld(e.clientX, e.clientY));
  const item = JSON.parse(e.dataTransfer.getData("application/x-betr-palette"));
  if (t) insertNew(item, t.id, t.zone);
}

// ---- collapse, search, keyboard -------------------------------------------------------

export function toggleCollapse(id) {
  if (collapsed.has(id)) collapsed.delete(id);
  else if ((find(id).children || []).length) collapsed.add(id);
  renderTree();
}

function search() {
  const q = $("canvas-search").value.trim().toLowerCase();
  matches = q && state.tree ? nodes(state.tree.root).filter((n) => label(n).toLowerCase().includes(q)).map((n) => n.id) : [];
  // Hits inside collapsed subtrees are shown.
  for (const id of matches) for (let p = parentOf(id); p; p = parentOf(p.id)) collapsed.delete(p.id);
  $("search-count").textContent = q ? `${matches.length} found` : "";
  renderTree();
}

function nextMatch() {
  if (!matches.length) return;
  const k = (matches.indexOf(focus) + 1) % matches.length;
  focusOn(matches[k]);
  $("search-count").textContent = `${k + 1} of ${matches.length}`;
}

/// Moves the keyboard focus to `id`, panning it into view.
function focusOn(id) {
  focus = id;
  renderTree();
  const p = layout.placed.get(id);
  const box = $("canvas").getBoundingClientRect();
  const sx = (p.x + offset.x) * view.k + view.x;
  const sy = (p.y + offset.y) * view.k + view.y;
  if (sx < 20 || sx > box.width - 20 || sy < 10 || sy > box.height - 30) {
    view.x = box.width / 2 - (p.x + offset.x) * view.k;
    view.y = box.height / 3 - (p.y + offset.y) * view.k;
    applyView();
  }
}

function keyDown(e) {
  if (!state.tree || state.preview) return;
  const at = find(focus) || state.tree.root;
  const parent = parentOf(at.id);
  const siblings = parent ? parent.children : [at];
  const k = siblings.indexOf(at);
  const ctrl = e.ctrlKey || e.metaKey;
  if (e.key === "ArrowUp" && parent) focusOn(parent.id);
  else if (e.key === "ArrowDown" && (at.children || []).length) {
    collapsed.delete(at.id);
    focusOn(at.children[0].id);
  } else if (e.key === "ArrowLeft" && k > 0) focusOn(siblings[k - 1].id);
  else if (e.key === "ArrowRight" && k < siblings.length - 1) focusOn(siblings[k + 1].id);
  else if (e.key === "Enter") choose(at.id, e.shiftKey);
  else if (e.key === "Delete" || e.key === "Backspace") removeSelected();
  else if (e.key === "-" && !collapsed.has(at.id)) toggleCollapse(at.id);
  else if ((e.key === "+" || e.key === "=") && collapsed.has(at.id)) toggleCollapse(at.id);
  else if (ctrl && e.key === "c") copySelected();
  else if (ctrl && e.key === "x") cutSelected();
  else if (ctrl && e.key === "v") paste();
  else if (e.key === "f") fit();
  else if (e.key === "Home") focusOn(state.tree.root.id);
  else return;
  e.preventDefault();
  e.stopPropagation();
}

/// Wires the canvas's controls; call once.
export function wireCanvas() {
  const c = $("canvas");
  c.addEventListener("pointerdown", pointerDown);
  c.addEventListener("pointermove", pointerMove);
  c.addEventListener("pointerup", pointerUp);
  c.addEventListener("pointercancel", () => {
    drag = null;
    showDrop(null);
  });
  c.addEventListener("wheel", (e) => {
    e.preventDefault();
    const w = toWorld(e.clientX, e.clientY);
    zoom(e.deltaY < 0 ? 1.15 : 1 / 1.15, w.sx, w.sy);
  }, { passive: false });
  c.addEventListener("dragover", paletteDragOver);
  c.addEventListener("drop", paletteDrop);
  c.addEventListener("dragleave", () => showDrop(null));
  c.addEventListener("keydown", keyDown);
  c.addEventListener("focus", () => {
    if (focus === null && state.tree) focus = state.selected ?? state.tree.root.id;
    renderTree();
  });
  const box = () => $("canvas").getBoundingClientRect();
  $("zoom-in").onclick = () => zoom(1.25, box().width / 2, box().height / 2);
  $("zoom-out").onclick = () => zoom(1 / 1.25, box().width / 2, box().height / 2);
  $("zoom-fit").onclick = fit;
  $("canvas-search").oninput = search;
  $("canvas-search").onkeydown = (e) => {
    if (e.key === "Enter") nextMatch();
  };
  for (const b of document.querySelectorAll("[data-view]")) b.onclick = () => showView(b.dataset.view);
  window.betr.canvas = { view, fit, render: renderCanvas, layout: () => layout };
}

/// The tree views on screen: the canvas, the outline, or both.
export function showView(which) {
  $("middle").dataset.view = which;
  for (const b of document.querySelectorAll("[data-view]")) b.classList.toggle("on", b.dataset.view === which);
  if (which !== "outline") fit();
}

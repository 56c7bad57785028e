// The betr reference editor's tree: the model the page edits (bt-core's JSON tree), its
// drawing, edits with undo and the server's check of each, and the parameter inputs.

import { $, state, fill, element } from "./state.js";
import { call } from "./protocol.js";
import { converted, saveState } from "./store.js";
import { recordAction } from "./record.js";
import { treeChanged } from "./outcome.js";
import { renderCanvas, choose } from "./canvas.js";
import { removeSelected } from "./clipboard.js";
import { closePreview } from "./suggestions.js";

// ---- the tree -------------------------------------------------------------------------

export function nodes(n, out = []) {
  out.push(n);
  for (const c of n.children || []) nodes(c, out);
  return out;
}

export function find(id) {
  return state.tree ? nodes(state.tree.root).find((n) => n.id === id) || null : null;
}

export function parentOf(id) {
  return state.tree ? nodes(state.tree.root).find((n) => (n.children || []).some((c) => c.id === id)) || null : null;
}

/// The node a server message names by id ("node #4 (at pos)"), if the tree has it.
export function nodeNamed(message) {
  const m = /node #([0-9]+)/.exec(message);
  if (!m || !state.tree) return null;
  const id = Number(m[1]);
  return nodes(state.tree.root).some((n) => n.id === id) ? id : null;
}

export function freshId() {
  return state.tree ? Math.max(...nodes(state.tree.root).map((n) => n.id)) + 1 : 0;
}

export function behaviour(name) {
  return state.library.find((b) => b.name === name);
}

export function formatValue(v) {
  if ("object" in v) return `"${v.object}"`;
  if ("vec3" in v || "vec2" in v) return `(${(v.vec3 || v.vec2).join(", ")})`;
  const k = Object.keys(v)[0];
  return String(v[k]);
}

export function label(n) {
  const named = n.name ? ` "${n.name}"` : "";
  if (n.control) return n.control + named;
  if (n.decorator) return (typeof n.decorator === "string" ? n.decorator : Object.keys(n.decorator)[0]) + named;
  if (n.subtree) return `SubTree ${n.subtree.id}${named}`;
  if (n.custom) return `${n.custom.model_id}${named}`;
  const leaf = n.leaf;
  const b = behaviour(leaf.behavior);
  let text = b ? b.template : leaf.behavior;
  for (const [k, v] of Object.entries(leaf.params || {})) text = text.replace(`{${k}}`, formatValue(v));
  return text + (leaf.kind === "condition" ? "?" : "!");
}

/// Draws both views of the tree (the canvas and the outline) and the selected node's
/// parameters.
export function renderTree() {
  for (const id of [...state.selection]) if (!find(id)) state.selection.delete(id);
  if (state.selected !== null && !find(state.selected)) state.selected = null;
  const root = $("tree");
  root.innerHTML = "";
  if (state.tree) root.appendChild(renderNode(state.tree.root));
  renderCanvas();
  renderParams();
}

export function renderNode(n) {
  const box = document.createElement("div");
  const row = document.createElement("div");
  row.className = "node";
  row.dataset.id = n.id;
  if (n.locked) row.classList.add("locked");
  if (state.selection.has(n.id)) row.classList.add("selected");
  const status = state.statuses && state.statuses.get(n.id);
  if (status) row.classList.add(`status-${status}`);
  const mark = state.marks.get(n.id);
  if (mark) row.classList.add(mark);
  const kind = document.createElement("span");
  kind.className = "kind";
  kind.textContent = n.leaf ? (n.leaf.kind === "condition" ? "◇ " : "▶ ") : n.control === "fallback" ? "? " : "→ ";
  row.appendChild(kind);
  row.appendChild(document.createTextNode(label(n)));
  if (n.id === state.running) row.classList.add("current");
  for (const why of [state.errors.get(n.id), state.failures.get(n.id)]) {
    if (why) row.appendChild(element("span", why, "err"));
  }
  row.onclick = (ev) => {
    ev.stopPropagation();
    choose(n.id, ev.ctrlKey || ev.metaKey || ev.shiftKey);
  };
  // Drag a node onto a control node to move it in as its last child, onto another node to
  // move it after that one.
  if (n.id !== state.tree.root.id) {
    row.draggable = true;
    row.ondragstart = (ev) => ev.dataTransfer.setData("text/plain", String(n.id));
  }
  row.ondragover = (ev) => ev.preventDefault();
  row.ondrop = (ev) => {
    ev.preventDefault();
    moveNode(Number(ev.dataTransfer.getData("text/plain")), n.id);
  };
  box.appendChild(row);
  if ((n.children || []).length) {
    const kids = document.createElement("div");
    kids.className = "children";
    for (const c of n.children) kids.appendChild(renderNode(c));
    box.appendChild(kids);
  }
  return box;
}

/// Records the tree for undo, applies `change`, redraws, asks the server to check it and
/// writes the user's `action` to the study record.
export function edit(change, action, detail = "") {
  state.undo.push(JSON.stringify(state.tree));
  state.redo = [];
  change();
  changed();
  recordAction(action, detail);
}

/// The tree on screen changed: what was shown of the old one (its simulation, completion
/// offers, exported XML, a suggestion's marks) goes.
export function changed() {
  state.version += 1;
  if (state.preview) closePreview();
  state.statuses = null;
  state.marks.clear();
  treeChanged();
  renderTree();
  saveState();
  validate();
}

export async function validate() {
  if (!state.tree) return;
  try {
    const tree = JSON.stringify(state.tree);
    const r = await call("export", { tree: state.tree, format: "bt" });
    // Kept for downloads while the server is away (store.js), XML fetched with it.
    converted.set("bt", { tree, text: r.text });
    call("export", { tree: state.tree, format: "xml" })
      .then((x) => converted.set("xml", { tree, text: x.text }))
      .catch(() => {});
    state.errors.clear();
    $("tree-text").textContent = r.text;
    $("tree-text").classList.remove("error");
  } catch (e) {
    state.errors.clear();
    $("tree-text").textContent = e.message;
    $("tree-text").classList.add("error");
    const at = nodeNamed(e.message);
    if (at !== null) state.errors.set(at, e.message);
  }
  renderTree();
}

/// Puts `tree` on screen (an undo step); `why` names where it came from in the record.
export function load(tree, why = "load") {
  edit(() => {
    state.tree = JSON.parse(JSON.stringify(tree));
    state.selected = null;
    state.selection = new Set();
  }, why);
}

export function newNode(item) {
  const id = freshId();
  if (item.control) return { id, control: item.control, children: [] };
  const b = behaviour(item.behavior);
  const params = {};
  for (const p of b.params) params[p.name] = defaultValue(p.type);
  return { id, leaf: { behavior: b.name, kind: b.kind, params } };
}

export function objectsFor(domain) {
  return state.objects.filter((o) => domain === "any" || (domain === "movable" ? o.movable : domain === "container" ? o.container : true));
}

export function defaultValue(t) {
  switch (t.type) {
    case "object": {
      const o = objectsFor(t.domain)[0];
      return { object: o ? o.name : "" };
    }
    case "vec3": return { vec3: t.default.slice() };
    case "vec2": return { vec2: t.default.slice() };
    case "angle": return { angle: t.default };
    case "float": return { float: t.default ?? 0 };
    case "int": return { int: t.default ?? 0 };
    case "bool": return { bool: false };
    default: return { text: "" };
  }
}

export function add(item) {
  edit(() => {
    const n = newNode(item);
    const at = find(state.selected);
    if (at && at.control) at.children = [...(at.children || []), n];
    else if (at && parentOf(at.id)) {
      const p = parentOf(at.id);
      p.children.splice(p.children.indexOf(at) + 1, 0, n);
    } else state.tree.root.children = [...(state.tree.root.children || []), n];
    state.selected = n.id;
    state.selection = new Set([n.id]);
  }, "add", item.behavior || item.control);
}

export function move(delta) {
  const p = parentOf(state.selected);
  if (!p) return;
  const k = p.children.findIndex((c) => c.id === state.selected);
  const j = k + delta;
  if (j < 0 || j >= p.children.length) return;
  edit(() => {
    [p.children[k], p.children[j]] = [p.children[j], p.children[k]];
  }, delta < 0 ? "up" : "down", `node ${state.selected}`);
}

/// The outline's drop: node `id` into control node `target` (last child) or after it.
export function moveNode(id, target) {
  const t = find(target);
  if (t && id !== target) moveTo(id, target, t.control ? "child" : "after");
}

export function remove() {
  removeSelected();
}

/// Puts node `n` (not yet in the tree) `zone` ("before", "after", "child") of `target`;
/// false where it cannot go (a sibling of the root, a child of a leaf).
function place(n, target, zone) {
  const t = find(target);
  if (!t) return false;
  if (zone === "child") {
    if (!t.control) return false;
    t.children = [...(t.children || []), n];
    return true;
  }
  const p = parentOf(target);
  if (!p) return false;
  p.children.splice(p.children.indexOf(t) + (zone === "after" ? 1 : 0), 0, n);
  return true;
}

/// Moves node `id` `zone` of `target` (a drag on the canvas); not into its own subtree.
export function moveTo(id, target, zone) {
  const n = find(id);
  const from = parentOf(id);
  if (!n || !from || nodes(n).some((m) => m.id === target)) return;
  edit(() => {
    from.children = from.children.filter((c) => c.id !== id);
    if (!place(n, target, zone)) from.children.push(n);
    state.selected = id;
    state.selection = new Set([id]);
  }, "drag", `node ${id} ${zone} node ${target}`);
}

/// A palette entry dropped `zone` of `target`.
export function insertNew(item, target, zone) {
  const n = newNode(item);
  const t = find(target);
  if (!t || (zone === "child" && !t.control) || (zone !== "child" && !parentOf(target))) return;
  edit(() => {
    place(n, target, zone);
    state.selected = n.id;
    state.selection = new Set([n.id]);
  }, "add", `${item.behavior || item.control} ${zone} node ${target}`);
}

export function toggleLock() {
  const n = find(state.selected);
  if (!n) return;
  edit(() => {
    if (n.locked) delete n.locked;
    else n.locked = true;
  }, n.locked ? "unlock" : "lock", `node ${n.id}`);
}

export function undoRedo(from, to, action) {
  if (!from.length) return;
  to.push(JSON.stringify(state.tree));
  state.tree = JSON.parse(from.pop());
  if (!find(state.selected)) state.selected = null;
  changed();
  recordAction(action);
}

// ---- parameters -----------------------------------------------------------------------

export function renderParams() {
  const box = $("params");
  box.innerHTML = "";
  const n = find(state.selected);
  if (!n || !n.leaf) return;
  const b = behaviour(n.leaf.behavior);
  if (!b) return;
  for (const p of b.params) {
    const row = document.createElement("label");
    row.textContent = `${p.name} `;
    row.title = p.description || "";
    const v = n.leaf.params[p.name] || defaultValue(p.type);
    const set = (value) => edit(() => { find(n.id).leaf.params[p.name] = value; }, "parameter", `node ${n.id} ${p.name}`);
    const t = p.type;
    if (t.type === "object") {
      const s = document.createElement("select");
      s.dataset.param = p.name;
      fill(s, objectsFor(t.domain).map((o) => o.name), v.object);
      s.onchange = () => set({ object: s.value });
      row.appendChild(s);
    } else if (t.type === "vec3" || t.type === "vec2") {
      const key = t.type;
      v[key].forEach((x, i) => {
        const input = number(x, t.step, t.lower[i], t.upper[i]);
        input.dataset.param = `${p.name}.${i}`;
        input.onchange = () => {
          const next = v[key].slice();
          next[i] = Number(input.value);
          set({ [key]: next });
        };
        row.appendChild(input);
      });
    } else if (t.type === "bool") {
      const c = document.createElement("input");
      c.type = "checkbox";
      c.checked = v.bool;
      c.onchange = () => set({ bool: c.checked });
      row.appendChild(c);
    } else if (t.type === "text") {
      const input = document.createElement("input");
      input.value = v.text;
      input.onchange = () => set({ text: input.value });
      row.appendChild(input);
    } else {
      const key = Object.keys(v)[0];
      const input = number(v[key], t.step, t.lower, t.upper);
      input.dataset.param = p.name;
      input.onchange = () => set({ [key]: Number(input.value) });
      row.appendChild(input);
    }
    box.appendChild(row);
  }
}

export function number(value, step, lower, upper) {
  const input = document.createElement("input");
  input.type = "number";
  input.value = value;
  if (step) input.step = step;
  if (lower !== undefined) input.min = lower;
  if (upper !== undefined) input.max = upper;
  return input;
}

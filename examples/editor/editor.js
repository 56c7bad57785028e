// The betr reference editor: a behaviour tree built with the assistant, over the assistant
// protocol (docs/protocol.md v1) on a WebSocket. No framework, no build step.
"use strict";

const $ = (id) => document.getElementById(id);

const state = {
  ws: null,
  nextId: 1,
  pending: new Map(),
  library: [],
  objects: [],
  tree: null,
  selected: null,
  undo: [],
  redo: [],
  errors: new Map(), // node id -> the server's message
  frames: [],
  started: null,
  suggestions: [],
  playing: null,
};

// ---- protocol -------------------------------------------------------------------------

function connect() {
  state.ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws.onopen = async () => {
    $("connection").textContent = "connected";
    const hello = await call("hello");
    fill($("task"), hello.tasks, "cubes_and_bowl");
    fill($("variant"), hello.variants, "FULL");
  };
  state.ws.onclose = (e) => {
    // The server says why it closed (its session limit, a frame too big).
    const why = e.reason ? `: ${e.reason}` : "";
    $("connection").textContent = `disconnected${why} (reload to start again)`;
    if (e.reason) note(`the server closed the connection${why}`, true);
  };
  state.ws.onmessage = (m) => {
    const msg = JSON.parse(m.data);
    if ("event" in msg) return onEvent(msg);
    // A refusal of no request (the server's session limit, a frame over the limit).
    if (msg.reply === null && !msg.ok) return note(`server: ${msg.error.message}`, true);
    const p = state.pending.get(msg.reply);
    state.pending.delete(msg.reply);
    if (!p) return note(`reply nobody asked for: ${m.data.slice(0, 200)}`, true);
    if (msg.ok) p.resolve(msg);
    else p.reject(msg.error);
  };
}

function call(cmd, args = {}) {
  return new Promise((resolve, reject) => {
    const id = state.nextId++;
    state.pending.set(id, { resolve, reject });
    state.ws.send(JSON.stringify({ id, cmd, ...args }));
  });
}

/// Calls `cmd`; a refusal goes to the messages (and beside the node it names).
async function ask(cmd, args = {}) {
  try {
    return await call(cmd, args);
  } catch (e) {
    showError(cmd, e);
    return null;
  }
}

function showError(cmd, e) {
  const message = e && e.message ? e.message : String(e);
  note(`${cmd}: ${message}`, true);
  const at = nodeNamed(message);
  if (at !== null) {
    state.errors.set(at, message);
    renderTree();
  }
}

function fill(select, values, chosen) {
  select.innerHTML = "";
  for (const v of values) {
    const o = document.createElement("option");
    o.value = o.textContent = v;
    if (v === chosen) o.selected = true;
    select.appendChild(o);
  }
}

function note(text, bad = false) {
  const li = document.createElement("li");
  li.textContent = text;
  if (bad) li.className = "error";
  $("messages").prepend(li);
}

// ---- events ---------------------------------------------------------------------------

function onEvent(e) {
  switch (e.event) {
    case "goals_translated":
      showGoals(e.goals, e.unparsed || []);
      break;
    case "planned":
      note(`planned: ${e.text}`);
      break;
    case "improved":
      addSuggestion(e);
      break;
    case "feedback_applied":
      note(`feedback: ${e.changes.join("; ")}`);
      break;
    case "finished":
      $("run-status").textContent = `run ${e.run} finished (${e.reason}, ${e.evaluations} evaluations)`;
      break;
    case "error":
      note(`${e.source}: ${e.message}`, true);
      break;
    default:
      break;
  }
}

function addSuggestion(e) {
  state.suggestions.unshift(e);
  const row = document.createElement("tr");
  if (e.success) row.className = "reaches";
  const norm = e.normalised === null || e.normalised === undefined ? "-" : e.normalised.toFixed(1);
  const goals = `${e.goals_reached}/${(e.goals || []).length}`;
  for (const v of [e.score.toFixed(2), norm, e.size, goals, e.method]) {
    const td = document.createElement("td");
    td.textContent = v;
    row.appendChild(td);
  }
  row.title = e.text;
  row.onclick = () => load(e.tree);
  $("suggestions").querySelector("tbody").prepend(row);
  $("run-status").textContent = `run ${e.run}: best ${e.score.toFixed(2)} (${e.method})`;
}

function showGoals(goals, unparsed) {
  const ul = $("goals-understood");
  ul.innerHTML = "";
  for (const g of goals) {
    const li = document.createElement("li");
    li.textContent = g;
    ul.appendChild(li);
  }
  const bad = $("goals-unparsed");
  bad.innerHTML = "";
  for (const u of unparsed) {
    const li = document.createElement("li");
    li.textContent = `not understood: "${u.line}" (${u.reason})`;
    bad.appendChild(li);
  }
}

// ---- the tree -------------------------------------------------------------------------

function nodes(n, out = []) {
  out.push(n);
  for (const c of n.children || []) nodes(c, out);
  return out;
}

function find(id) {
  return state.tree ? nodes(state.tree.root).find((n) => n.id === id) || null : null;
}

function parentOf(id) {
  return state.tree ? nodes(state.tree.root).find((n) => (n.children || []).some((c) => c.id === id)) || null : null;
}

/// The node a server message names by path ("node /0/1 (at pos)"), if any.
function nodeNamed(message) {
  const m = /node (\/[0-9/]*)/.exec(message);
  if (!m || !state.tree) return null;
  let n = state.tree.root;
  for (const k of m[1].split("/").filter((s) => s !== "")) {
    n = (n.children || [])[Number(k)];
    if (!n) return null;
  }
  return n.id;
}

function freshId() {
  return state.tree ? Math.max(...nodes(state.tree.root).map((n) => n.id)) + 1 : 0;
}

function behaviour(name) {
  return state.library.find((b) => b.name === name);
}

function formatValue(v) {
  if ("object" in v) return `"${v.object}"`;
  if ("vec3" in v || "vec2" in v) return `(${(v.vec3 || v.vec2).join(", ")})`;
  const k = Object.keys(v)[0];
  return String(v[k]);
}

function label(n) {
  if (n.control) return n.control;
  if (n.decorator) return n.decorator;
  const leaf = n.leaf;
  const b = behaviour(leaf.behavior);
  let text = b ? b.template : leaf.behavior;
  for (const [k, v] of Object.entries(leaf.params || {})) text = text.replace(`{${k}}`, formatValue(v));
  return text + (leaf.kind === "condition" ? "?" : "!");
}

function renderTree() {
  const root = $("tree");
  root.innerHTML = "";
  if (state.tree) root.appendChild(renderNode(state.tree.root));
  renderParams();
}

function renderNode(n) {
  const box = document.createElement("div");
  const row = document.createElement("div");
  row.className = "node";
  row.dataset.id = n.id;
  if (n.locked) row.classList.add("locked");
  if (n.id === state.selected) row.classList.add("selected");
  const status = state.statuses && state.statuses.get(n.id);
  if (status) row.classList.add(`status-${status}`);
  const kind = document.createElement("span");
  kind.className = "kind";
  kind.textContent = n.leaf ? (n.leaf.kind === "condition" ? "◇ " : "▶ ") : n.control === "fallback" ? "? " : "→ ";
  row.appendChild(kind);
  row.appendChild(document.createTextNode(label(n)));
  if (state.errors.has(n.id)) {
    const err = document.createElement("span");
    err.className = "err";
    err.textContent = state.errors.get(n.id);
    row.appendChild(err);
  }
  row.onclick = (ev) => {
    ev.stopPropagation();
    state.selected = n.id;
    renderTree();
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

/// Records the tree for undo, applies `change`, redraws and asks the server to check it.
function edit(change) {
  state.undo.push(JSON.stringify(state.tree));
  state.redo = [];
  change();
  changed();
}

function changed() {
  state.statuses = null;
  renderTree();
  validate();
}

async function validate() {
  if (!state.tree) return;
  try {
    const r = await call("export", { tree: state.tree, format: "bt" });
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

function load(tree) {
  edit(() => {
    state.tree = JSON.parse(JSON.stringify(tree));
    state.selected = null;
  });
}

function newNode(item) {
  const id = freshId();
  if (item.control) return { id, control: item.control, children: [] };
  const b = behaviour(item.behavior);
  const params = {};
  for (const p of b.params) params[p.name] = defaultValue(p.type);
  return { id, leaf: { behavior: b.name, kind: b.kind, params } };
}

function objectsFor(domain) {
  return state.objects.filter((o) => domain === "any" || (domain === "movable" ? o.movable : domain === "container" ? o.container : true));
}

function defaultValue(t) {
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

function add(item) {
  edit(() => {
    const n = newNode(item);
    const at = find(state.selected);
    if (at && at.control) at.children = [...(at.children || []), n];
    else if (at && parentOf(at.id)) {
      const p = parentOf(at.id);
      p.children.splice(p.children.indexOf(at) + 1, 0, n);
    } else state.tree.root.children = [...(state.tree.root.children || []), n];
    state.selected = n.id;
  });
}

function move(delta) {
  const p = parentOf(state.selected);
  if (!p) return;
  const k = p.children.findIndex((c) => c.id === state.selected);
  const j = k + delta;
  if (j < 0 || j >= p.children.length) return;
  edit(() => {
    [p.children[k], p.children[j]] = [p.children[j], p.children[k]];
  });
}

/// Moves node `id` into control node `target` (last child) or after node `target`; not into
/// its own subtree.
function moveNode(id, target) {
  const n = find(id);
  const from = parentOf(id);
  const t = find(target);
  if (!n || !from || !t || id === target || nodes(n).some((m) => m.id === target)) return;
  edit(() => {
    from.children = from.children.filter((c) => c.id !== id);
    if (t.control) t.children = [...(t.children || []), n];
    else {
      const p = parentOf(target);
      p.children.splice(p.children.indexOf(t) + 1, 0, n);
    }
    state.selected = id;
  });
}

function remove() {
  const p = parentOf(state.selected);
  if (!p) return;
  edit(() => {
    p.children = p.children.filter((c) => c.id !== state.selected);
    state.selected = p.id;
  });
}

function toggleLock() {
  const n = find(state.selected);
  if (!n) return;
  edit(() => {
    if (n.locked) delete n.locked;
    else n.locked = true;
  });
}

function undoRedo(from, to) {
  if (!from.length) return;
  to.push(JSON.stringify(state.tree));
  state.tree = JSON.parse(from.pop());
  if (!find(state.selected)) state.selected = null;
  changed();
}

// ---- parameters -----------------------------------------------------------------------

function renderParams() {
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
    const set = (value) => edit(() => { find(n.id).leaf.params[p.name] = value; });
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

function number(value, step, lower, upper) {
  const input = document.createElement("input");
  input.type = "number";
  input.value = value;
  if (step) input.step = step;
  if (lower !== undefined) input.min = lower;
  if (upper !== undefined) input.max = upper;
  return input;
}

// ---- palette and skills ---------------------------------------------------------------

function renderPalette() {
  const ul = $("palette");
  ul.innerHTML = "";
  const items = [
    { control: "sequence", name: "Sequence →" },
    { control: "fallback", name: "Fallback ?" },
    ...state.library.map((b) => ({ behavior: b.name, name: `${b.name}${b.kind === "condition" ? "?" : "!"}`, title: b.description })),
  ];
  for (const item of items) {
    const li = document.createElement("li");
    if (item.behavior) {
      const c = document.createElement("input");
      c.type = "checkbox";
      c.checked = true;
      c.className = "skill";
      c.value = item.behavior;
      c.title = "the AI may use this";
      c.onchange = setSkills;
      li.appendChild(c);
    }
    const a = document.createElement("span");
    a.className = "add";
    a.textContent = item.name;
    a.title = item.title || "";
    a.dataset.add = item.behavior || item.control;
    a.onclick = () => add(item);
    li.appendChild(a);
    ul.appendChild(li);
  }
}

async function setSkills() {
  const enabled = [...document.querySelectorAll("#palette .skill")].filter((c) => c.checked).map((c) => c.value);
  const r = await ask("skills", { enabled });
  if (r) note(`the AI uses: ${r.enabled.join(", ")}`);
}

// ---- simulation -----------------------------------------------------------------------

async function simulate() {
  if (!state.tree) return;
  const r = await ask("replay", { tree: state.tree, every: 2 });
  if (!r) return;
  state.frames = r.frames;
  const slider = $("slider");
  slider.max = Math.max(0, r.frames.length - 1);
  slider.value = slider.max;
  $("sim-status").textContent = `end: ${r.end || "still running"} after ${r.frames.length ? r.frames[r.frames.length - 1].tick : 0} ticks`;
  await showFrame(Number(slider.value));
}

async function showFrame(k) {
  const f = state.frames[k];
  if (!f) return;
  state.statuses = new Map(f.statuses.map((s) => [s.node, s.status]));
  $("tick").textContent = `tick ${f.tick}`;
  renderTree();
  const r = await ask("picture", { tree: state.tree, tick: f.tick });
  if (r && Number($("slider").value) === k) $("scene").innerHTML = r.svg;
  const held = f.held ? `, holding ${f.held}` : "";
  $("sim-status").textContent = `tick ${f.tick}: ${f.running_action || "no action running"}${held}; root ${f.root || "-"}`;
}

function play() {
  if (state.playing) {
    clearInterval(state.playing);
    state.playing = null;
    $("play").textContent = "Play";
    return;
  }
  const slider = $("slider");
  if (Number(slider.value) >= Number(slider.max)) slider.value = 0;
  $("play").textContent = "Pause";
  state.playing = setInterval(() => {
    if (Number(slider.value) >= Number(slider.max)) return play();
    slider.value = Number(slider.value) + 1;
    showFrame(Number(slider.value));
  }, 150);
}

// ---- wiring ---------------------------------------------------------------------------

async function start() {
  const r = await ask("start", { task: $("task").value, variant: $("variant").value, seconds: 30 });
  if (!r) return;
  state.library = r.session.library.behaviors;
  state.objects = r.session.objects.objects;
  state.tree = { version: 1, root: { id: 0, control: "sequence", children: [] } };
  state.selected = 0;
  state.undo = [];
  state.redo = [];
  state.started = Date.now();
  $("suggestions").querySelector("tbody").innerHTML = "";
  renderPalette();
  renderTree();
  $("model").textContent = r.session.language_model
    ? "language model: on"
    : "language model: off (offline methods)";
  note(`session on ${r.session.domain}`);
}

function tickClock() {
  if (!state.started) return;
  const s = Math.floor((Date.now() - state.started) / 1000);
  $("clock").textContent = `${String(Math.floor(s / 60)).padStart(2, "0")}:${String(s % 60).padStart(2, "0")}`;
}

function wire() {
  $("start").onclick = start;
  $("set-goals").onclick = async () => {
    const r = await ask("goals_text", { text: $("goals-text").value });
    if (!r) return;
    showGoals(r.goals, r.unparsed);
    $("run-status").textContent = `run ${r.run}: planning`;
    const p = await ask("preview");
    if (p && p.svg) $("preview").innerHTML = p.svg;
  };
  $("send").onclick = async () => {
    const r = await ask("send", { tree: state.tree });
    if (r) $("run-status").textContent = `run ${r.run}: sent`;
  };
  $("structure").onchange = async () => {
    const r = await ask("allow_structure", { allow: $("structure").checked });
    if (r) $("run-status").textContent = `run ${r.run}: structure changes ${$("structure").checked ? "on" : "off"}`;
  };
  $("cancel").onclick = () => ask("cancel");
  $("load-best").onclick = async () => {
    const r = await ask("best");
    if (r && r.tree) load(r.tree);
  };
  $("undo").onclick = () => undoRedo(state.undo, state.redo);
  $("redo").onclick = () => undoRedo(state.redo, state.undo);
  $("up").onclick = () => move(-1);
  $("down").onclick = () => move(1);
  $("delete").onclick = remove;
  $("lock").onclick = toggleLock;
  $("expand").onclick = async () => {
    const r = await ask("expand", { tree: state.tree, node: state.selected });
    if (r) load(r.tree);
  };
  $("complete").onclick = async () => {
    const r = await ask("complete", { tree: state.tree });
    const ul = $("completions");
    ul.innerHTML = "";
    if (!r) return;
    if (!r.suggestions.length) note("complete: nothing is missing");
    for (const c of r.suggestions) {
      const li = document.createElement("li");
      const b = document.createElement("button");
      b.textContent = "Apply";
      b.onclick = () => load(c.tree);
      li.appendChild(b);
      li.appendChild(document.createTextNode(` (${c.method}) adds ${c.expanded.join(", ")}`));
      ul.appendChild(li);
    }
  };
  $("feedback").onclick = async () => {
    const r = await ask("feedback", { text: $("feedback-text").value });
    if (!r) return;
    const ul = $("feedback-out");
    ul.innerHTML = "";
    for (const c of r.changes) {
      const li = document.createElement("li");
      li.textContent = c;
      ul.appendChild(li);
    }
  };
  $("simulate").onclick = simulate;
  $("slider").oninput = () => showFrame(Number($("slider").value));
  $("play").onclick = play;
  $("export-xml").onclick = async () => {
    const r = await ask("export", { tree: state.tree, format: "xml" });
    if (!r) return;
    const out = $("xml-out");
    out.hidden = false;
    out.value = r.text;
  };
  $("xml-file").onchange = async () => {
    const file = $("xml-file").files[0];
    if (!file) return;
    const r = await ask("export", { tree: await file.text(), format: "json" });
    if (r) load(JSON.parse(r.text));
  };
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" || e.target.tagName === "TEXTAREA" || e.target.tagName === "SELECT") return;
    if ((e.ctrlKey || e.metaKey) && e.key === "z") undoRedo(state.undo, state.redo);
    else if ((e.ctrlKey || e.metaKey) && e.key === "y") undoRedo(state.redo, state.undo);
    else if (e.key === "Delete") remove();
    else return;
    e.preventDefault();
  });
  setInterval(tickClock, 1000);
}

wire();
connect();

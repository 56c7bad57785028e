// The betr reference editor: a behaviour tree built with the assistant, over the assistant
// protocol (docs/protocol.md v1) on a WebSocket. No framework, no build step. The tree and
// its parameters are in tree.js, log replays in log.js, autosave, reconnection and
// downloads in store.js, all loaded first.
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
  log: null, // the file name of the log being replayed
  goalsSet: false, // goals were set in this session (a resume sets them again)
  resumeFrom: null, // the work to resume after a reconnection
  everConnected: false,
  sessionTask: null, // the task of the session on screen
};

// ---- protocol -------------------------------------------------------------------------

function connect() {
  state.ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws.onopen = async () => {
    connected();
    const hello = await call("hello");
    fill($("task"), hello.tasks, "cubes_and_bowl");
    fill($("variant"), hello.variants, "FULL");
    // After a reload the saved work, after a dropped connection the work on screen.
    const again = state.everConnected;
    const s = state.resumeFrom || (again ? null : savedState());
    state.resumeFrom = null;
    state.everConnected = true;
    if (s) await resume(s, again ? "reconnected" : "restored");
    $("connection").textContent = "connected";
  };
  // The server says why it closed (its session limit, a frame too big).
  state.ws.onclose = connectionLost;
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
      showGoals(e.goals, e.unparsed || [], e.ambiguous || []);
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
    case "evaluated":
      $("run-status").textContent = `run ${e.run}: the sent tree scores ${e.score.toFixed(2)}, goals ${e.goals_reached}/${e.goals.length} (${e.end || "still running"})`;
      break;
    case "warning":
      note(`warning: ${e.source}: ${e.message}`, false);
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
  // Goals and the green row are the user's goals; the study's 0-100 figure is the task's benchmark.
  const normalised = e.benchmark ? e.benchmark.normalised : null;
  const norm = normalised === null || normalised === undefined ? "-" : normalised.toFixed(1);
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

function showGoals(goals, unparsed, ambiguous = []) {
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
  for (const a of ambiguous) {
    const li = document.createElement("li");
    li.className = "ambiguous";
    li.textContent = `ambiguous: "${a.line}" read as ${a.chosen}, not ${a.alternatives.join(" or ")}`;
    bad.appendChild(li);
  }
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
  state.log = null;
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
  $("tick").textContent = `${f.log ? "frame" : "tick"} ${f.tick}`;
  renderTree();
  if (f.log) {
    $("scene").innerHTML = "";
    $("sim-status").textContent = logFrameText(f);
    return;
  }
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
  const task = $("task").value;
  const r = await ask("start", { task, variant: $("variant").value, seconds: 30 });
  if (!r) return false;
  // Goals typed for another task do not carry over to this one.
  if (state.sessionTask && state.sessionTask !== task) $("goals-text").value = "";
  state.sessionTask = task;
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
  state.goalsSet = false;
  note(`session on ${r.session.domain}`);
  saveState();
  return true;
}

async function setGoals() {
  const r = await ask("goals_text", { text: $("goals-text").value });
  if (!r) return;
  state.goalsSet = true;
  saveState();
  showGoals(r.goals, r.unparsed, r.ambiguous || []);
  $("run-status").textContent = `run ${r.run}: planning`;
  const p = await ask("preview");
  if (p && p.svg) $("preview").innerHTML = p.svg;
}

function tickClock() {
  if (!state.started) return;
  const s = Math.floor((Date.now() - state.started) / 1000);
  $("clock").textContent = `${String(Math.floor(s / 60)).padStart(2, "0")}:${String(s % 60).padStart(2, "0")}`;
}

function wire() {
  $("start").onclick = start;
  $("set-goals").onclick = setGoals;
  $("send").onclick = async () => {
    const r = await ask("send", { tree: state.tree });
    if (r) $("run-status").textContent = `run ${r.run}: sent`;
  };
  $("structure").onchange = async () => {
    saveState();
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
    const text = await file.text();
    // Cleared, so that choosing the same file again is a change too.
    $("xml-file").value = "";
    let r;
    try {
      // The server reads the file (any format it knows) and answers with its JSON.
      r = await call("export", { tree: text, format: "json" });
    } catch (e) {
      return showError(`import ${file.name}`, e);
    }
    load(JSON.parse(r.text));
    note(`import: ${file.name} read (${nodes(state.tree.root).length} nodes)`);
  };
  for (const format of ["xml", "json", "bt"]) $(`download-${format}`).onclick = () => download(format);
  $("log-file").onchange = () => {
    const file = $("log-file").files[0];
    if (file) openLog(file);
  };
  // A .btlog dropped anywhere but on a node (nodes take drops of nodes) is replayed.
  document.addEventListener("dragover", (e) => e.preventDefault());
  document.addEventListener("drop", (e) => {
    const file = e.dataTransfer.files[0];
    if (!file) return;
    e.preventDefault();
    if (file.name.endsWith(".btlog")) openLog(file);
    else note(`${file.name}: drop a .btlog to replay it (Import XML reads trees)`, true);
  });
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

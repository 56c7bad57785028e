// The betr reference editor: a behaviour tree built with the assistant, over the assistant
// protocol (docs/protocol.md v1) on a WebSocket. ES modules served as they are (no
// framework, no build step): state.js (the state and page helpers), protocol.js, tree.js
// (the tree model, outline and edits), session.js (task, goals, palette), outcome.js
// (Simulate), suggestions.js (grouped suggestions and their diff), diff.js, store.js
// (autosave, reconnection, downloads), record.js (the study record), log.js (.btlog
// replays). This module handles the events and wires the page.

import { $, state, note, fill } from "./state.js";
import { connect, ask, call, showError } from "./protocol.js";
import { nodes, load, renderTree, move, remove, toggleLock, undoRedo } from "./tree.js";
import { start, setGoals, showGoals, goalsOfRun, taskChosen, keepTask } from "./session.js";
import { simulate, showFrame, play } from "./outcome.js";
import { addSuggestion, runStarted, runFinished, closePreview } from "./suggestions.js";
import { savedState, resume, connected, download, saveState } from "./store.js";
import { recordAction, recordEvent, downloadRecord, clearRecord } from "./record.js";
import { openLog } from "./log.js";
import { wireCanvas, showView } from "./canvas.js";
import { copySelected, cutSelected, paste } from "./clipboard.js";

// ---- events ---------------------------------------------------------------------------

const lockedByFeedback = new Map(); // run -> node ids its feedback locked

function onEvent(e) {
  recordEvent(e);
  switch (e.event) {
    case "goals_translated":
      showGoals(e.goals.map((text) => ({ text })), e.unparsed || [], e.ambiguous || []);
      break;
    case "planned":
      note(`planned: ${e.text}`);
      break;
    case "improved":
      addSuggestion(e);
      break;
    case "feedback_applied":
      note(`feedback: ${e.changes.join("; ")}`);
      if (e.request.kind === "keep" || e.request.kind === "keep_angle") {
        lockedByFeedback.set(e.run, e.changes.flatMap((c) => [...c.matchAll(/locked node #?([0-9]+)/g)].map((m) => Number(m[1]))));
      }
      break;
    case "evaluated":
      goalsOfRun(e.goals || []);
      $("run-status").textContent = `run ${e.run}: the seed scores ${e.score.toFixed(2)}, goals ${e.goals_reached}/${e.goals.length} (${e.end || "still running"})`;
      // Feedback locked nodes of the best tree and sent it: that tree, locks shown, on screen.
      if (lockedByFeedback.has(e.run)) {
        const ids = lockedByFeedback.get(e.run);
        lockedByFeedback.delete(e.run);
        load(e.tree, `feedback locks of run ${e.run}`);
        for (const id of ids) state.marks.set(id, "named");
        renderTree();
      }
      break;
    case "finished":
      runFinished(e);
      $("run-status").textContent = `run ${e.run} finished (${e.reason}, ${e.evaluations} evaluations)`;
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

// ---- commands that start runs ---------------------------------------------------------

async function send() {
  recordAction("send");
  const r = await ask("send", { tree: state.tree });
  if (!r) return;
  runStarted(r.run, "Send");
  $("run-status").textContent = `run ${r.run}: sent`;
}

/// The switch shows what the session holds: a refused change is undone on screen.
async function structureSwitched() {
  const allow = $("structure").checked;
  recordAction("structure", allow ? "on" : "off");
  const r = await ask("allow_structure", { allow }, "structure changes");
  if (!r) {
    $("structure").checked = state.allowStructure;
    return;
  }
  state.allowStructure = allow;
  saveState();
  runStarted(r.run, `structure changes ${allow ? "on" : "off"}`);
  $("run-status").textContent = `run ${r.run}: structure changes ${allow ? "on" : "off"}`;
}

async function feedback() {
  const text = $("feedback-text").value;
  const ul = $("feedback-out");
  // A refusal must not leave the previous answer standing as if it were this one's.
  ul.innerHTML = "";
  recordAction("feedback", text);
  const r = await ask("feedback", { text });
  if (!r) {
    ul.appendChild(Object.assign(document.createElement("li"), { textContent: "not applied (see the message)", className: "error" }));
    return;
  }
  runStarted(r.run, `feedback "${text.slice(0, 40)}"`);
  for (const c of r.changes) ul.appendChild(Object.assign(document.createElement("li"), { textContent: c }));
}

async function complete() {
  const r = await ask("complete", { tree: state.tree });
  const ul = $("completions");
  ul.innerHTML = "";
  if (!r) return;
  if (!r.suggestions.length) note("complete: nothing is missing");
  for (const c of r.suggestions) {
    const li = document.createElement("li");
    const b = document.createElement("button");
    b.textContent = "Apply";
    b.onclick = () => load(c.tree, `complete (${c.method})`);
    li.appendChild(b);
    li.appendChild(document.createTextNode(` (${c.method}) adds ${c.expanded.join(", ")}`));
    ul.appendChild(li);
  }
}

async function importFile() {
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
  load(JSON.parse(r.text), `import ${file.name}`);
  note(`import: ${file.name} read (${nodes(state.tree.root).length} nodes)`);
}

// ---- wiring ---------------------------------------------------------------------------

function tickClock() {
  if (!state.started) return;
  const s = Math.floor((Date.now() - state.started) / 1000);
  $("clock").textContent = `${String(Math.floor(s / 60)).padStart(2, "0")}:${String(s % 60).padStart(2, "0")}`;
}

/// On each (re)connection: the server's tasks, then the saved work or the work on screen.
async function opened() {
  connected();
  const hello = await ask("hello");
  if (!hello) return;
  fill($("task"), hello.tasks, state.sessionTask || "cubes_and_bowl");
  fill($("variant"), hello.variants, "FULL");
  // After a reload the saved work, after a dropped connection the work on screen.
  const again = state.everConnected;
  const s = state.resumeFrom || (again ? null : savedState());
  state.resumeFrom = null;
  state.everConnected = true;
  if (s) await resume(s, again ? "reconnected" : "restored");
  $("connection").textContent = "connected";
}

function wire() {
  $("start").onclick = start;
  $("task").onchange = taskChosen;
  $("task-change-start").onclick = start;
  $("task-change-keep").onclick = keepTask;
  $("set-goals").onclick = setGoals;
  $("send").onclick = send;
  $("structure").onchange = structureSwitched;
  $("cancel").onclick = () => {
    recordAction("stop");
    ask("cancel", {}, "stop");
  };
  $("load-best").onclick = async () => {
    const r = await ask("best", {}, "load best");
    if (r && r.tree) load(r.tree, "load best");
  };
  $("undo").onclick = () => undoRedo(state.undo, state.redo, "undo");
  $("redo").onclick = () => undoRedo(state.redo, state.undo, "redo");
  $("up").onclick = () => move(-1);
  $("down").onclick = () => move(1);
  $("delete").onclick = remove;
  $("lock").onclick = toggleLock;
  $("expand").onclick = async () => {
    const r = await ask("expand", { tree: state.tree, node: state.selected }, "plan in place");
    if (r) load(r.tree, "plan in place");
  };
  $("complete").onclick = complete;
  $("feedback").onclick = feedback;
  $("simulate").onclick = simulate;
  $("slider").oninput = () => showFrame(Number($("slider").value));
  $("play").onclick = play;
  $("export-xml").onclick = async () => {
    const r = await ask("export", { tree: state.tree, format: "xml" }, "export");
    if (!r) return;
    const out = $("xml-out");
    out.hidden = false;
    out.value = r.text;
  };
  $("xml-file").onchange = importFile;
  for (const format of ["xml", "json", "bt"]) $(`download-${format}`).onclick = () => download(format);
  $("download-record").onclick = downloadRecord;
  $("copy").onclick = copySelected;
  $("cut").onclick = cutSelected;
  $("paste").onclick = paste;
  wireCanvas();
  $("clear-record").onclick = clearRecord;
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
    else note(`replay: ${file.name}: drop a .btlog to replay it (Import XML reads trees)`, true);
  });
  document.addEventListener("keydown", (e) => {
    if (e.target.tagName === "INPUT" || e.target.tagName === "TEXTAREA" || e.target.tagName === "SELECT") return;
    if ((e.ctrlKey || e.metaKey) && e.key === "z") undoRedo(state.undo, state.redo, "undo");
    else if ((e.ctrlKey || e.metaKey) && e.key === "y") undoRedo(state.redo, state.undo, "redo");
    else if (e.key === "Delete") remove();
    else if (e.key === "Escape") closePreview();
    else return;
    e.preventDefault();
  });
  setInterval(tickClock, 1000);
}

wire();
showView("both");
connect(opened, onEvent);

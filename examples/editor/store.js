// Nothing lost: the editor's work (task, goals, tree with its locks, undo history) kept in
// this browser's localStorage after every change and restored on reload; a connection
// that drops is opened again on its own and the session resumed; trees downloaded as files
// (JSON always, XML and the string form from the server's last conversion when it is away).

import { $, state, note } from "./state.js";
import { ask } from "./protocol.js";
import { nodes, changed } from "./tree.js";
import { start, setGoals } from "./session.js";

const STORE_KEY = "betr-editor";
const UNDO_KEPT = 100;

/// Writes what a reload must bring back.
export function saveState() {
  if (!state.tree || state.restoring) return;
  const saved = {
    version: 1,
    task: $("task").value,
    variant: $("variant").value,
    goalsText: $("goals-text").value,
    goalsSet: state.goalsSet,
    structure: $("structure").checked,
    tree: state.tree,
    undo: state.undo.slice(-UNDO_KEPT),
    redo: state.redo.slice(-UNDO_KEPT),
  };
  try {
    localStorage.setItem(STORE_KEY, JSON.stringify(saved));
  } catch (e) {
    note(`autosave: ${e.message}`, true);
  }
}

/// What was saved, or null; a store this page cannot read is dropped with a message.
export function savedState() {
  const text = localStorage.getItem(STORE_KEY);
  if (!text) return null;
  try {
    const s = JSON.parse(text);
    if (s.version !== 1 || typeof s.task !== "string" || !s.tree || !s.tree.root) throw new Error("not this editor's");
    return s;
  } catch (e) {
    localStorage.removeItem(STORE_KEY);
    note(`restore: the saved work could not be read (${e.message}); starting afresh`, true);
    return null;
  }
}

/// Starts the session again as `s` left it: task, tree, undo history, goals (sent again).
export async function resume(s, why) {
  if (![...$("task").options].some((o) => o.value === s.task)) {
    note(`${why}: task ${s.task} is not on this server`, true);
    return;
  }
  $("task").value = s.task;
  if ([...$("variant").options].some((o) => o.value === s.variant)) $("variant").value = s.variant;
  $("goals-text").value = s.goalsText || "";
  // The fresh session's empty tree must not overwrite the saved work.
  state.restoring = true;
  const started = await start();
  state.restoring = false;
  if (!started) return;
  state.tree = s.tree;
  state.undo = s.undo || [];
  state.redo = s.redo || [];
  state.selected = null;
  state.selection = new Set();
  changed();
  if (s.structure === false) {
    $("structure").checked = false;
    if (await ask("allow_structure", { allow: false }, "restore")) state.allowStructure = false;
  }
  if (s.goalsSet && s.goalsText) await setGoals();
  note(`${why}: ${s.task}, the tree (${nodes(s.tree.root).length} nodes)${s.goalsSet ? " and the goals" : ""} as you left them`);
}

// ---- reconnecting ---------------------------------------------------------------------

let reconnectDelay = 1000;

/// The connection closed: every pending request fails (nothing waits forever), and the
/// page connects again after a delay that doubles up to 16 s.
export function connectionLost(e, reconnect) {
  for (const p of state.pending.values()) p.reject({ message: "the connection to the server closed" });
  state.pending.clear();
  const why = e.reason ? `: ${e.reason}` : "";
  if (e.reason) note(`the server closed the connection${why}`, true);
  state.resumeFrom = state.tree ? currentState() : state.resumeFrom;
  const delay = reconnectDelay;
  reconnectDelay = Math.min(reconnectDelay * 2, 16000);
  $("connection").textContent = `disconnected${why}; reconnecting in ${Math.round(delay / 1000)} s`;
  $("connection").classList.add("bad");
  setTimeout(reconnect, delay);
}

export function connected() {
  reconnectDelay = 1000;
  $("connection").classList.remove("bad");
}

function currentState() {
  saveState();
  return savedState();
}

// ---- downloads ------------------------------------------------------------------------

export const converted = new Map(); // format -> { tree: JSON text, text }

/// Asks the server for `format` of the tree on screen and remembers the answer.
async function convert(format) {
  const tree = JSON.stringify(state.tree);
  const hit = converted.get(format);
  if (hit && hit.tree === tree) return hit.text;
  if (!state.ws || state.ws.readyState !== WebSocket.OPEN) return null;
  const r = await ask("export", { tree: state.tree, format }, `download ${format}`);
  if (!r) return null;
  converted.set(format, { tree, text: r.text });
  return r.text;
}

/// Saves `text` as a file named `name`, through the browser's own download.
export function saveFile(name, text, type) {
  const a = document.createElement("a");
  a.href = URL.createObjectURL(new Blob([text], { type }));
  a.download = name;
  document.body.appendChild(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(a.href), 1000);
}

export async function download(format) {
  if (!state.tree) return note(`download: no tree yet`, true);
  const base = `${$("task").value}_tree`;
  if (format === "json") return saveFile(`${base}.json`, JSON.stringify(state.tree, null, 2), "application/json");
  const text = await convert(format);
  if (text === null) {
    return note(`download ${format}: the server is away and has not converted this tree yet; JSON works offline`, true);
  }
  saveFile(`${base}.${format}`, text, format === "xml" ? "application/xml" : "text/plain");
}

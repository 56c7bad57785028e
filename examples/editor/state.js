// The editor's one state object and the page helpers every module uses. The state is
// also `window.betr.state`, for the browser tests and for a person at the console.

/** @type {(id: string) => any} */
export const $ = (id) => document.getElementById(id);

export const state = {
  ws: null,
  nextId: 1,
  pending: new Map(), // request id -> { resolve, reject }
  library: [],
  objects: [],
  tree: null,
  version: 0, // counts the changes of the tree on screen
  selected: null, // the node whose parameters show (the last one chosen)
  selection: new Set(), // the nodes chosen (Ctrl or Shift + click adds), for copy, cut, delete
  undo: [],
  redo: [],
  errors: new Map(), // node id -> the server's message
  statuses: null, // node id -> status at the frame shown
  marks: new Map(), // node id -> a CSS class: nodes feedback named
  preview: null, // { tree, marks }: a suggestion shown on the canvas with its diff
  frames: [],
  running: null, // the node running at the frame shown
  failures: new Map(), // node id -> why it failed at the frame shown
  started: null,
  playing: null,
  log: null, // the file name of the log being replayed
  goalsSet: false, // goals were set in this session (a resume sets them again)
  resumeFrom: null, // the work to resume after a reconnection
  everConnected: false,
  restoring: false, // a resume is starting the session: its empty tree is not saved
  sessionTask: null, // the task of the session on screen
  allowStructure: true, // the session's structure switch, as the server last accepted it
};

window.betr = { state };

/// A message in the fixed message bar, prefixed by the action that caused it.
export function note(text, bad = false) {
  const li = document.createElement("li");
  li.textContent = text;
  if (bad) li.className = "error";
  $("messages").prepend(li);
}

export function fill(select, values, chosen) {
  select.innerHTML = "";
  for (const v of values) {
    const o = document.createElement("option");
    o.value = o.textContent = v;
    if (v === chosen) o.selected = true;
    select.appendChild(o);
  }
}

/// An element `tag` with `text` and, optionally, a class.
export function element(tag, text = "", className = "") {
  const e = document.createElement(tag);
  if (text) e.textContent = text;
  if (className) e.className = className;
  return e;
}

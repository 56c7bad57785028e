// A record for user studies: every action of the person (edits, sends, loads, simulations,
// goals, feedback) with its time and the tree after it, and every event the assistant sent,
// as JSON lines in the session log's own format (bt-assistant's `LogLine`: `{"t": seconds,
// "call": {"name", "args"}}` or `{"t", "event": {...}}`, so `bt_assistant::read_events`
// reads it). Kept across reloads in localStorage; "Study record" downloads it.

import { $, state, note } from "./state.js";
import { saveFile } from "./store.js";

const RECORD_KEY = "betr-editor-record";
/// Lines kept: a long study's oldest lines go first (the download says how many went).
const RECORD_KEPT = 5000;

const record = { lines: loadRecord(), dropped: 0, warned: false };

function loadRecord() {
  try {
    const lines = JSON.parse(localStorage.getItem(RECORD_KEY) || "[]");
    return Array.isArray(lines) ? lines : [];
  } catch {
    return [];
  }
}

function push(line) {
  record.lines.push(line);
  if (record.lines.length > RECORD_KEPT) {
    record.lines.splice(0, record.lines.length - RECORD_KEPT);
    record.dropped += 1;
  }
  try {
    localStorage.setItem(RECORD_KEY, JSON.stringify(record.lines));
  } catch (e) {
    if (!record.warned) note(`study record: kept in memory only (${e.message})`, true);
    record.warned = true;
  }
  const count = $("record-count");
  if (count) count.textContent = String(record.lines.length);
}

const now = () => Date.now() / 1000;

/// The person did `action` (`detail` says to what); the tree on screen after it goes along.
export function recordAction(action, detail = "") {
  if (state.restoring) return;
  push({ t: now(), call: { name: `editor.${action}`, args: { detail, task: state.sessionTask, tree: state.tree } } });
}

/// A session started on `task`.
export function recordStart(task, variant) {
  if (state.restoring) return;
  push({ t: now(), call: { name: "editor.start", args: { detail: variant, task, tree: null } } });
}

/// An event as the page received it.
export function recordEvent(e) {
  push({ t: now(), event: e });
}

/// Saves the record as a .jsonl file.
export function downloadRecord() {
  if (!record.lines.length) return note("study record: nothing recorded yet", true);
  const text = record.lines.map((l) => JSON.stringify(l)).join("\n") + "\n";
  saveFile(`${state.sessionTask || "editor"}_study_record.jsonl`, text, "application/x-ndjson");
  const lost = record.dropped ? ` (the oldest ${record.dropped} over ${RECORD_KEPT} lines were dropped)` : "";
  note(`study record: ${record.lines.length} lines downloaded${lost}`);
}

/// Starts a new record (a new participant).
export function clearRecord() {
  record.lines = [];
  record.dropped = 0;
  localStorage.removeItem(RECORD_KEY);
  note("study record: cleared");
  $("record-count").textContent = "0";
}
const shown = $("record-count");
if (shown) shown.textContent = String(record.lines.length);

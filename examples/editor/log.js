// The betr reference editor's log replay: a BT.CPP FileLogger2 file (.btlog, written by
// BT.CPP or by betr's --btlog), dropped on the page or opened, is read here in the browser
// (docs/monitor.md has its layout; nothing is sent but its tree), its tree loaded and its
// transitions shown frame by frame on the Simulate slider.

import { $, state, note } from "./state.js";
import { ask } from "./protocol.js";
import { load, nodes } from "./tree.js";
import { showFrame } from "./outcome.js";

const LOG_MAGIC = "BTCPP4-FileLogger2";
const LOG_STATUS = [null, "running", "success", "failure", "skipped"];

/// The tree (XML with UIDs) and the transitions of a .btlog's bytes; an Error naming what
/// is wrong and at which byte.
export function readBtlog(buffer) {
  const bytes = new Uint8Array(buffer);
  const view = new DataView(buffer);
  const head = new TextDecoder().decode(bytes.slice(0, LOG_MAGIC.length));
  if (head !== LOG_MAGIC) throw new Error(`not a BT.CPP FileLogger2 log: it starts ${JSON.stringify(head)}`);
  let at = LOG_MAGIC.length;
  const need = (n, what) => {
    if (at + n > bytes.length) throw new Error(`it ends at byte ${bytes.length} inside ${what}`);
  };
  need(1, "the protocol byte");
  if (bytes[at] !== 1) throw new Error(`protocol ${bytes[at]} is not 1`);
  at += 1;
  need(4, "the XML's length");
  const length = view.getUint32(at, true);
  at += 4;
  need(length, "the XML");
  const xml = new TextDecoder("utf-8", { fatal: true }).decode(bytes.slice(at, at + length));
  at += length;
  need(8, "the start time");
  at += 8;
  if ((bytes.length - at) % 9) throw new Error(`${bytes.length - at} bytes of transitions after byte ${at} are not whole 9-byte records`);
  const transitions = [];
  for (; at < bytes.length; at += 9) {
    const status = bytes[at + 8];
    if (status > 4) throw new Error(`status ${status} at byte ${at + 8} is no status`);
    const time = view.getUint32(at, true) + view.getUint16(at + 4, true) * 2 ** 32;
    transitions.push({ time, uid: view.getUint16(at + 6, true), status: LOG_STATUS[status] });
  }
  return { xml, transitions };
}

/// A log's frames, one per distinct time (a tick of betr's logs, a transition of most of
/// BT.CPP's), as bt-monitor's BtLog::frames makes them: each node not IDLE at the end of
/// that time (one still RUNNING from before included) and each node that went IDLE during
/// it, with the last status it had; by node id (`order`: the tree's node ids in pre-order,
/// a UID being a position plus one).
export function logFrames(log, order) {
  const frames = [];
  const now = new Map(); // UID -> status, for the nodes not IDLE
  let shown = new Map();
  let time = null;
  const close = () => {
    const statuses = [...shown].sort((a, b) => a[0] - b[0]).map(([uid, status]) => ({ node: order[uid - 1], status }));
    frames.push({ log: true, tick: frames.length + 1, time, root: shown.get(1) || null, statuses });
    shown = new Map(now);
  };
  for (const t of log.transitions) {
    if (order[t.uid - 1] === undefined) throw new Error(`the log names UID ${t.uid}, its tree has ${order.length} nodes`);
    if (time !== null && t.time !== time) close();
    time = t.time;
    if (t.status) {
      now.set(t.uid, t.status);
      shown.set(t.uid, t.status);
    } else {
      now.delete(t.uid);
    }
  }
  if (time !== null) close();
  return frames;
}

/// Loads a dropped or opened .btlog: its tree into the editor, its frames onto the slider.
export async function openLog(file) {
  let log;
  try {
    log = readBtlog(await file.arrayBuffer());
  } catch (e) {
    return note(`${file.name}: ${e.message}`, true);
  }
  const r = await ask("export", { tree: log.xml, format: "json" }, `replay ${file.name}`);
  if (!r) return;
  load(JSON.parse(r.text), `replay log ${file.name}`);
  let frames;
  try {
    frames = logFrames(log, nodes(state.tree.root).map((n) => n.id));
  } catch (e) {
    return note(`${file.name}: ${e.message}`, true);
  }
  state.frames = frames;
  state.log = file.name;
  const slider = $("slider");
  slider.max = Math.max(0, frames.length - 1);
  slider.value = 0;
  note(`${file.name}: ${log.transitions.length} transitions in ${frames.length} frames`);
  await showFrame(0);
}

/// What the Simulate panel says about a log's frame.
export function logFrameText(f) {
  const seconds = ((f.time - state.frames[0].time) / 1e6).toFixed(3);
  return `${state.log}: frame ${f.tick} of ${state.frames.length}, ${seconds} s; root ${f.root || "-"}`;
}

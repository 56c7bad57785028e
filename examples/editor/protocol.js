// The assistant protocol (docs/protocol.md v1) on a WebSocket: requests with ids, their
// replies matched back, events handed to the page, refusals shown where they belong.

import { state, note } from "./state.js";
import { nodeNamed, renderTree } from "./tree.js";
import { connectionLost } from "./store.js";

/// Opens the socket; `opened` runs on each (re)connection, `onEvent` gets every event.
export function connect(opened, onEvent) {
  state.ws = new WebSocket(`ws://${location.host}/ws`);
  state.ws.onopen = opened;
  // The server says why it closed (its session limit, a frame too big).
  state.ws.onclose = (e) => connectionLost(e, () => connect(opened, onEvent));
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

export function call(cmd, args = {}) {
  return new Promise((resolve, reject) => {
    if (!state.ws || state.ws.readyState !== WebSocket.OPEN) {
      reject({ message: "not connected to the server" });
      return;
    }
    const id = state.nextId++;
    state.pending.set(id, { resolve, reject });
    state.ws.send(JSON.stringify({ id, cmd, ...args }));
  });
}

/// Calls `cmd`; a refusal goes to the messages under the user's `action` (the command's
/// name unless told) and beside the node it names.
export async function ask(cmd, args = {}, action = cmd) {
  try {
    return await call(cmd, args);
  } catch (e) {
    showError(action, e);
    return null;
  }
}

export function showError(action, e) {
  const message = e && e.message ? e.message : String(e);
  // Some refusals name their command already ("feedback: ..."): said once.
  note(message.startsWith(`${action}:`) ? message : `${action}: ${message}`, true);
  const at = nodeNamed(message);
  if (at !== null) {
    state.errors.set(at, message);
    renderTree();
  }
}

// The selection as a whole: delete, copy, cut and paste of the chosen subtrees, carried as
// the string form (one subtree per line, the server converting both ways), shown in the
// page's clipboard field so it can be pasted elsewhere or text from elsewhere pasted in.

import { $, state, note } from "./state.js";
import { ask } from "./protocol.js";
import { nodes, find, parentOf, edit, freshId } from "./tree.js";

/// The chosen subtrees in pre-order, each once (not inside another chosen one), the root
/// left out.
function chosenRoots() {
  if (!state.tree) return [];
  const out = [];
  const walk = (n, inside) => {
    const mine = state.selection.has(n.id) && n.id !== state.tree.root.id;
    if (mine && !inside) out.push(n);
    for (const c of n.children || []) walk(c, inside || mine);
  };
  walk(state.tree.root, false);
  return out;
}

/// Deletes every chosen subtree, as one undo step.
export function removeSelected() {
  const gone = chosenRoots();
  if (!gone.length) return;
  const first = parentOf(gone[0].id);
  edit(() => {
    for (const n of gone) {
      const p = parentOf(n.id);
      p.children = p.children.filter((c) => c.id !== n.id);
    }
    state.selected = first ? first.id : null;
    state.selection = new Set(first ? [first.id] : []);
  }, "delete", gone.map((n) => `node ${n.id}`).join(", "));
}

/// The chosen subtrees' string forms into the clipboard field (and the system clipboard
/// where the browser allows); true when something was copied.
export async function copySelected() {
  const chosen = chosenRoots();
  if (!chosen.length) {
    note("copy: choose nodes first (Ctrl or Shift + click adds to the choice)", true);
    return false;
  }
  const lines = [];
  for (const n of chosen) {
    const r = await ask("export", { tree: { version: 1, root: n }, format: "bt" }, "copy");
    if (!r) return false;
    lines.push(r.text);
  }
  const text = lines.join("\n");
  $("clipboard").value = text;
  if (navigator.clipboard) navigator.clipboard.writeText(text).catch(() => {});
  note(`copy: ${chosen.length} subtree${chosen.length > 1 ? "s" : ""} (${lines.reduce((k, l) => k + l.length, 0)} characters of the string form)`);
  return true;
}

export async function cutSelected() {
  if (await copySelected()) removeSelected();
}

/// Pastes the clipboard field's subtrees after the chosen node (into it, as last children,
/// when it is a control node), with fresh ids, as one undo step.
export async function paste() {
  const lines = $("clipboard").value.split("\n").map((l) => l.trim()).filter(Boolean);
  if (!lines.length || !state.tree) return note("paste: the clipboard field is empty", true);
  const trees = [];
  for (const [i, line] of lines.entries()) {
    const r = await ask("export", { tree: line, format: "json" }, `paste (line ${i + 1})`);
    if (!r) return;
    trees.push(JSON.parse(r.text).root);
  }
  const at = find(state.selected) || state.tree.root;
  edit(() => {
    let id = freshId();
    for (const t of trees) for (const n of nodes(t)) n.id = id++;
    const p = at.control ? at : parentOf(at.id);
    const k = at.control ? p.children.length : p.children.indexOf(at) + 1;
    p.children.splice(k, 0, ...trees);
    state.selection = new Set(trees.map((t) => t.id));
    state.selected = trees[trees.length - 1].id;
  }, "paste", `${trees.length} subtrees`);
}

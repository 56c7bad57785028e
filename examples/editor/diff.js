// What a suggested tree changes against the tree on screen: children lists aligned by a
// weighted longest common subsequence (a node of the same kind matches, an identical one
// matches better), matched leaves compared parameter by parameter. Pure: no page, no
// state, so `node --test` checks it (examples/editor/diff.test.js).

/// The node's kind: its control, decorator, subtree, custom model or behaviour.
export function kind(n) {
  if (n.control) return `control ${n.control}`;
  if (n.decorator) return `decorator ${typeof n.decorator === "string" ? n.decorator : Object.keys(n.decorator)[0]}`;
  if (n.subtree) return `subtree ${n.subtree.id}`;
  if (n.custom) return `custom ${n.custom.model_id}`;
  return `${n.leaf.kind} ${n.leaf.behavior}`;
}

/// The node without ids and locks, as text: equal for the same subtree anywhere.
function canonical(n) {
  const { id: _id, locked: _locked, children, ...rest } = n;
  return JSON.stringify([rest, (children || []).map(canonical)]);
}

function subtree(n, out = []) {
  out.push(n);
  for (const c of n.children || []) subtree(c, out);
  return out;
}

/// Aligns `a` and `b` (children lists): the pairs [i, j] of a best weighted common
/// subsequence, where nodes of one kind weigh 1 and identical subtrees 3.
function align(a, b) {
  const ca = a.map(canonical);
  const cb = b.map(canonical);
  const w = (i, j) => (ca[i] === cb[j] ? 3 : kind(a[i]) === kind(b[j]) ? 1 : 0);
  const best = Array.from({ length: a.length + 1 }, () => new Array(b.length + 1).fill(0));
  for (let i = a.length - 1; i >= 0; i--) {
    for (let j = b.length - 1; j >= 0; j--) {
      const here = w(i, j);
      best[i][j] = Math.max(best[i + 1][j], best[i][j + 1], here ? here + best[i + 1][j + 1] : 0);
    }
  }
  const pairs = [];
  for (let i = 0, j = 0; i < a.length && j < b.length; ) {
    const here = w(i, j);
    if (here && best[i][j] === here + best[i + 1][j + 1]) pairs.push([i++, j++]);
    else if (best[i + 1][j] >= best[i][j + 1]) i++;
    else j++;
  }
  return pairs;
}

/// The difference from tree `before` to tree `after` (bt-core's JSON trees): `marks` maps
/// each node id of `after` that is new (`diff-added`) or has other parameters
/// (`diff-changed`) to that class; `added`, `removed` and `changed` describe them with
/// `label` (node -> text).
export function diffTrees(before, after, label) {
  const out = { marks: new Map(), added: [], removed: [], changed: [] };
  const addAll = (n) => {
    out.added.push(label(n));
    for (const m of subtree(n)) out.marks.set(m.id, "diff-added");
  };
  const walk = (a, b) => {
    if (kind(a) !== kind(b)) {
      out.removed.push(label(a));
      addAll(b);
      return;
    }
    const pa = JSON.stringify((a.leaf && a.leaf.params) || a.decorator || {});
    const pb = JSON.stringify((b.leaf && b.leaf.params) || b.decorator || {});
    if (pa !== pb) {
      out.changed.push(`${label(a)} → ${label(b)}`);
      out.marks.set(b.id, "diff-changed");
    }
    const ka = a.children || [];
    const kb = b.children || [];
    const pairs = align(ka, kb);
    const matchedA = new Set(pairs.map(([i]) => i));
    const matchedB = new Set(pairs.map(([, j]) => j));
    ka.forEach((c, i) => matchedA.has(i) || out.removed.push(label(c)));
    kb.forEach((c, j) => matchedB.has(j) || addAll(c));
    for (const [i, j] of pairs) walk(ka[i], kb[j]);
  };
  walk(before.root, after.root);
  return out;
}

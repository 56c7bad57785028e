// `node --test examples/editor`: the canvas layout keeps boxes apart, parents centred over
// their children, children in order, and collapsed subtrees out.
import { test } from "node:test";
import assert from "node:assert/strict";
import { tidy, GAP, NODE_HEIGHT } from "./layout.js";

let next = 0;
const n = (w, ...children) => ({ id: next++, w, children });
const width = (x) => x.w;
const none = () => false;

function all(root, out = []) {
  out.push(root);
  for (const c of root.children) all(c, out);
  return out;
}

/// The checks every layout must pass.
function check(name, root, hidden = none) {
  test(name, () => {
    const { placed, bounds } = tidy(root, width, hidden);
    const shown = [];
    const walk = (x) => {
      shown.push(x);
      if (!hidden(x)) x.children.forEach(walk);
    };
    walk(root);
    assert.equal(placed.size, shown.length, "each shown node placed once, no hidden one");
    for (const a of shown) {
      const p = placed.get(a.id);
      assert.equal(p.y, p.depth * (NODE_HEIGHT + GAP.y));
      assert.ok(p.x - p.w / 2 >= bounds.left - 1e-9 && p.x + p.w / 2 <= bounds.right + 1e-9);
      const kids = hidden(a) ? [] : a.children;
      if (kids.length) {
        const first = placed.get(kids[0].id);
        const last = placed.get(kids[kids.length - 1].id);
        assert.ok(Math.abs(p.x - (first.x + last.x) / 2) < 1e-9, "centred over its children");
        for (let i = 1; i < kids.length; i++) {
          assert.ok(placed.get(kids[i - 1].id).x < placed.get(kids[i].id).x, "children in order");
        }
      }
    }
    // No two boxes of one row overlap (nor come closer than the gap).
    for (const a of shown) {
      for (const b of shown) {
        const p = placed.get(a.id);
        const q = placed.get(b.id);
        if (a === b || p.depth !== q.depth || p.x > q.x) continue;
        assert.ok(q.x - q.w / 2 - (p.x + p.w / 2) >= GAP.x - 1e-9, `${a.id} and ${b.id} overlap`);
      }
    }
  });
}

check("one node", n(40));
check("a wide parent over narrow children", n(300, n(20), n(20)));
check("a deep left subtree and a shallow right one", n(50, n(50, n(50, n(50, n(200)))), n(50), n(50, n(80), n(80))));
check("uneven widths three levels down", n(60, n(40, n(120), n(30, n(90), n(90))), n(40, n(200, n(10))), n(40)));
const big = n(50, ...Array.from({ length: 40 }, (_, i) => n(30 + (i % 7) * 20, n(40), n(60, n(20)))));
check("a broad tree", big);
const folded = n(50, n(50, n(500), n(500)), n(50));
check("a collapsed subtree takes no room", folded, (x) => x === folded.children[0]);

test("the same tree, the same layout", () => {
  const a = tidy(big, width, none);
  const b = tidy(big, width, none);
  assert.deepEqual([...a.placed], [...b.placed]);
  assert.ok(all(big).length > 100);
});

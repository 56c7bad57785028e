// `node --test examples/editor`: the suggestion diff on small trees (run by .ci/editor_check).
import { test } from "node:test";
import assert from "node:assert/strict";
import { diffTrees } from "./diff.js";

let next = 0;
const leaf = (behavior, params = {}, kind = "action") => ({ id: next++, leaf: { behavior, kind, params } });
const seq = (...children) => ({ id: next++, control: "sequence", children });
const fb = (...children) => ({ id: next++, control: "fallback", children });
const tree = (root) => ({ version: 1, root });
const label = (n) => (n.leaf ? `${n.leaf.behavior}(${Object.values(n.leaf.params).map((v) => JSON.stringify(v)).join(",")})` : n.control);

function check(name, before, after, want) {
  test(name, () => {
    const d = diffTrees(tree(before), tree(after), label);
    const marks = Object.fromEntries([...d.marks].map(([id, m]) => [label(findId(after, id)), m]));
    assert.deepEqual({ added: d.added, removed: d.removed, changed: d.changed, marks }, want);
  });
}

function findId(n, id) {
  if (n.id === id) return n;
  for (const c of n.children || []) {
    const f = findId(c, id);
    if (f) return f;
  }
  return null;
}

const grasp = (o) => leaf("grasp", { object: { object: o } });
const place = (x) => leaf("place", { offset: { vec3: [x, 0, 0] } });

check("the same tree under new ids: no change", seq(grasp("red"), place(0.1)), seq(grasp("red"), place(0.1)),
  { added: [], removed: [], changed: [], marks: {} });
check("a parameter changed", seq(grasp("red"), place(0.1)), seq(grasp("red"), place(0.2)),
  { added: [], removed: [], changed: ['place({"vec3":[0.1,0,0]}) → place({"vec3":[0.2,0,0]})'], marks: { 'place({"vec3":[0.2,0,0]})': "diff-changed" } });
check("a subtree added in the middle", seq(grasp("red"), place(0.1)), seq(grasp("red"), fb(leaf("holds", {}, "condition"), grasp("blue")), place(0.1)),
  { added: ["fallback"], removed: [], changed: [], marks: { fallback: "diff-added", "holds()": "diff-added", 'grasp({"object":"blue"})': "diff-added" } });
check("a node removed, the identical one kept", seq(grasp("red"), grasp("blue"), place(0.1)), seq(grasp("blue"), place(0.1)),
  { added: [], removed: ['grasp({"object":"red"})'], changed: [], marks: {} });
check("a control of another kind replaces the old", seq(seq(grasp("red"))), seq(fb(grasp("red"))),
  { added: ["fallback"], removed: ["sequence"], changed: [], marks: { fallback: "diff-added", 'grasp({"object":"red"})': "diff-added" } });

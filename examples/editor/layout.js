// A tidy top-down layout for the canvas (Reingold and Tilford's idea, written here): each
// subtree is laid out on its own, with its left and right contour per depth; siblings are
// placed left to right, each as close to the ones before as their contours allow at every
// depth; a parent sits centred over its first and last child. Node widths vary (labels), so
// contours are in pixels. Pure: `node --test` checks it (layout.test.js).

/** Gaps between boxes, pixels. */
export const GAP = { x: 14, y: 34 };
export const NODE_HEIGHT = 26;

/// Lays out `root`: `width(n)` is a node's box width, `hidden(n)` true where its children
/// are not drawn (collapsed). Returns a Map id -> { x, y, w, depth } (x the box's centre, y
/// its top) and the drawing's bounds { left, right, bottom }.
export function tidy(root, width, hidden) {
  const placed = new Map();
  const shape = (n) => {
    const w = width(n);
    const kids = hidden(n) ? [] : n.children || [];
    if (!kids.length) return { n, w, kids: [], left: [-w / 2], right: [w / 2] };
    const subs = kids.map(shape);
    const offsets = [0];
    const accLeft = subs[0].left.slice();
    const accRight = subs[0].right.slice();
    for (let i = 1; i < subs.length; i++) {
      const s = subs[i];
      let shift = -Infinity;
      for (let d = 0; d < Math.min(accRight.length, s.left.length); d++) {
        shift = Math.max(shift, accRight[d] - s.left[d] + GAP.x);
      }
      offsets.push(shift);
      for (let d = 0; d < s.left.length; d++) {
        if (d >= accLeft.length) {
          accLeft.push(shift + s.left[d]);
          accRight.push(shift + s.right[d]);
        } else accRight[d] = Math.max(accRight[d], shift + s.right[d]);
      }
    }
    const centre = (offsets[0] + offsets[offsets.length - 1]) / 2;
    return {
      n,
      w,
      kids: subs.map((s, i) => [s, offsets[i] - centre]),
      left: [-w / 2, ...accLeft.map((v) => v - centre)],
      right: [w / 2, ...accRight.map((v) => v - centre)],
    };
  };
  const bounds = { left: Infinity, right: -Infinity, bottom: 0 };
  const place = (s, x, depth) => {
    const y = depth * (NODE_HEIGHT + GAP.y);
    placed.set(s.n.id, { x, y, w: s.w, depth });
    bounds.left = Math.min(bounds.left, x - s.w / 2);
    bounds.right = Math.max(bounds.right, x + s.w / 2);
    bounds.bottom = Math.max(bounds.bottom, y + NODE_HEIGHT);
    for (const [k, dx] of s.kids) place(k, x + dx, depth + 1);
  };
  place(shape(root), 0, 0);
  return { placed, bounds };
}

//! How BT.CPP orders a tree's nodes by instance, for the formats that list them so.

use bt_core::prelude::*;

/// The nodes in the order BT.CPP lists them (its `tree.subtrees` with their nodes: Groot2's
/// status buffer, the SQLite logger's Nodes table): each tree instance (the main
/// tree, then each SubTree in pre-order) with its own nodes in pre-order, a SubTree node in
/// its parent's list; pre-order indices.
pub(crate) fn buffer_order(root: &Node) -> Vec<usize> {
    fn walk<'a>(
        n: &'a Node,
        next: &mut usize,
        own: &mut Vec<usize>,
        later: &mut Vec<(usize, &'a Node)>,
    ) {
        own.push(*next);
        *next += 1;
        if matches!(n.kind(), NodeKind::SubTree(_)) {
            // Its tree is listed as an instance of its own, numbered where it stands.
            if let Some(child) = n.children().first() {
                later.push((*next, child));
                *next += count(child);
            }
            return;
        }
        for c in n.children() {
            walk(c, next, own, later);
        }
    }
    fn count(n: &Node) -> usize {
        1 + n.children().iter().map(count).sum::<usize>()
    }
    let mut order = Vec::new();
    let mut queue = vec![(0, root)];
    let mut k = 0;
    while k < queue.len() {
        let (start, n) = queue[k];
        let mut next = start;
        let mut later = Vec::new();
        walk(n, &mut next, &mut order, &mut later);
        // Nested instances come right after their parent instance, in pre-order.
        for (j, item) in later.into_iter().enumerate() {
            queue.insert(k + 1 + j, item);
        }
        k += 1;
    }
    order
}

//! The order of the goals the offline goal parser proposes: what a stack stands on first.

use bt_core::prelude::*;

/// The object a stacking goal puts on another: (upper, lower).
pub(super) fn stacked(n: &Node) -> Option<(&str, &str)> {
    let l = n.as_leaf().filter(|l| l.behavior == "at pos")?;
    match l.params.get("offset") {
        Some(ParamValue::Vec3([x, y, z])) if *x == 0.0 && *y == 0.0 && *z > 0.0 => {
            Some((l.object("target_object")?, l.object("relative_object")?))
        }
        _ => None,
    }
}

/// Stacking goals from the bottom up ("blue on red, red on yellow" plans red first): a goal
/// placing the object another goal stacks on moves in front of it, the rest keeping their
/// order. A depth-first walk (each goal after the goals placing what it stands on), whose
/// cursor per supporting object only moves forward: linear in the goals, and circular
/// goals ("the fork on the glass and the glass on the fork") end it like any other.
pub(super) fn bottom_first(conditions: &mut Vec<Node>) {
    let n = conditions.len();
    let keys: Vec<Option<(&str, &str)>> = conditions.iter().map(stacked).collect();
    let mut by_upper: std::collections::HashMap<&str, (Vec<usize>, usize)> = Default::default();
    for (i, k) in keys.iter().enumerate() {
        if let Some((upper, _)) = k {
            by_upper.entry(upper).or_default().0.push(i);
        }
    }
    let mut entered = vec![false; n];
    let mut order = Vec::with_capacity(n);
    for start in 0..n {
        if entered[start] {
            continue;
        }
        entered[start] = true;
        let mut stack = vec![start];
        while let Some(&i) = stack.last() {
            let next = keys[i]
                .and_then(|(_, lower)| by_upper.get_mut(lower))
                .and_then(|(members, cursor)| {
                    while members.get(*cursor).is_some_and(|m| entered[*m]) {
                        *cursor += 1;
                    }
                    members.get(*cursor).copied()
                });
            match next {
                Some(d) => {
                    entered[d] = true;
                    stack.push(d);
                }
                None => {
                    order.push(i);
                    stack.pop();
                }
            }
        }
    }
    let mut slots: Vec<Option<Node>> = std::mem::take(conditions).into_iter().map(Some).collect();
    conditions.extend(order.into_iter().filter_map(|i| slots[i].take()));
}

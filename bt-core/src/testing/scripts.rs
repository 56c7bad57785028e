//! Random scripts in BehaviorTree.CPP's language, for comparing ours with BT.CPP's
//! (`.ci/btcpp_check`). Every operand that is not an atom is parenthesised: BT.CPP before
//! 4.9 groups and mixes operators differently from 4.9 and ours (docs/scripts.md), and the
//! comparison is about what each operator does to each type, which both agree on.

use crate::script::{COMPARISON, LEVELS};
use rand::{Rng, RngExt};

/// Keys the scripts read and write.
pub const SCRIPT_KEYS: [&str; 5] = ["a", "b", "c", "d", "s"];

const ATOMS: [&str; 24] = [
    "0", "1", "1", "2", "3", "7", "12", "0x1F", "1.5", "0.25", "2.0", "1e2", "'x'", "'12'",
    "\"q\"", "true", "false", "a", "a", "a", "b", "b", "b", "s",
];
/// `:=` three times as often as each other assignment, so that most scripts run far.
const ASSIGNMENTS: [&str; 8] = [":=", ":=", ":=", "=", "+=", "-=", "*=", "/="];
/// Mostly the keys set first; `c` (created only by `:=`) now and then.
const TARGETS: [&str; 7] = ["a", "a", "b", "b", "s", "c", "d"];

fn pick<'a>(rng: &mut impl Rng, from: &[&'a str]) -> &'a str {
    from[rng.random_range(0..from.len())]
}

/// A script that sets `a`, `b` and `s` (an integer, a double, a string), then one to three
/// statements, each an assignment to one of [`SCRIPT_KEYS`].
pub fn random_script(rng: &mut impl Rng) -> String {
    let mut statements = vec![
        format!("a := {}", rng.random_range(0..5)),
        format!("b := {}.5", rng.random_range(0..5)),
        format!("s := {}", pick(rng, &["'x'", "'12'", "'true'"])),
    ];
    for _ in 0..rng.random_range(1..=3) {
        let key = pick(rng, &TARGETS);
        let op = pick(rng, &ASSIGNMENTS);
        statements.push(format!("{key} {op} {}", expression(rng, 3).0));
    }
    statements.join("; ")
}

/// An expression and its level: 0 ternary, 1 `||`, 2 `&&`, 3 comparison, 4 `| ^`, 5 `&`,
/// 6 `+ - ..`, 7 `* /`, 8 unary, 9 atom.
fn expression(rng: &mut impl Rng, depth: u32) -> (String, u32) {
    if depth == 0 || rng.random_bool(0.3) {
        return (pick(rng, &ATOMS).to_string(), 9);
    }
    let operand = |rng: &mut _| wrap(expression(rng, depth - 1));
    match rng.random_range(0..10) {
        0 => {
            let condition = operand(rng);
            let then = operand(rng);
            let otherwise = operand(rng);
            (format!("{condition} ? {then} : {otherwise}"), 0)
        }
        1 => {
            let op = pick(rng, &["-", "!", "~"]);
            (format!("{op}{}", operand(rng)), 8)
        }
        2 | 3 => {
            let links = rng.random_range(1..=2);
            let mut text = operand(rng);
            for _ in 0..links {
                text = format!("{text} {} {}", pick(rng, &COMPARISON), operand(rng));
            }
            (text, 3)
        }
        _ => {
            let i = rng.random_range(0..LEVELS.len());
            let level = match i {
                0 | 1 => i as u32 + 1,
                _ => i as u32 + 2,
            };
            let left = operand(rng);
            let right = operand(rng);
            (format!("{left} {} {right}", pick(rng, LEVELS[i])), level)
        }
    }
}

/// `e` in parentheses unless it is an atom.
fn wrap((text, level): (String, u32)) -> String {
    if level == 9 {
        text
    } else {
        format!("({text})")
    }
}

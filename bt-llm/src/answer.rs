//! A tolerant parser for answers in the "Reasoning: / Conditions:" format: numbering,
//! bullets, quotes, stray spaces and a missing "Reasoning:" are accepted; a line that is no
//! condition of the library (or names an object the scene lacks) is rejected with the
//! reason, never guessed.

use bt_core::goals::{Proposal, Rejected, SceneInfo};
use bt_core::prelude::*;

fn strip_line(line: &str) -> String {
    let mut s = line
        .trim()
        .replace(['\u{201c}', '\u{201d}'], "\"")
        .replace('`', "");
    // Numbering "1." "2)" and bullets "-" "*" "•".
    let t = s.trim_start();
    let digits = t.chars().take_while(char::is_ascii_digit).count();
    if digits > 0 && t[digits..].starts_with(['.', ')', ':']) {
        s = t[digits + 1..].to_string();
    } else if let Some(rest) = t.strip_prefix(['-', '*', '\u{2022}']) {
        s = rest.to_string();
    }
    let s = s
        .trim()
        .trim_end_matches(['.', ',', ';'])
        .trim()
        .to_string();
    // A whole line in single quotes.
    let s = s
        .strip_prefix('\'')
        .and_then(|x| x.strip_suffix('\''))
        .map_or(s.clone(), str::to_string);
    s.split_whitespace().collect::<Vec<_>>().join(" ")
}

/// Parses an answer into conditions (leaves, or Inverters over leaves for `~`).
pub fn parse_answer(text: &str, library: &NodeLibrary, scene: &SceneInfo) -> Proposal {
    let mut proposal = Proposal::default();
    let lower = text.to_ascii_lowercase();
    let (reasoning, body) = match lower.find("conditions:") {
        Some(i) => (text[..i].to_string(), &text[i + "conditions:".len()..]),
        None => (String::new(), text),
    };
    proposal.reasoning = reasoning
        .trim()
        .trim_start_matches("Reasoning:")
        .trim()
        .to_string();
    for raw in body.lines() {
        let line = strip_line(raw);
        if line.is_empty() || line.to_ascii_lowercase().starts_with("reasoning") {
            continue;
        }
        let with_mark = if line.ends_with('?') {
            line.clone()
        } else {
            format!("{line}?")
        };
        let reject = |reason: String| Rejected {
            line: raw.trim().to_string(),
            reason,
        };
        match import(
            &with_mark,
            library,
            Format::StringForm,
            &Origin::Text("answer".into()),
        ) {
            Ok(imported) => {
                let tree = imported.tree;
                let node = tree.root().clone();
                let leaf = match node.kind() {
                    NodeKind::Leaf(l) => Some(l.clone()),
                    NodeKind::Decorator(Decorator::Inverter) => {
                        node.children().first().and_then(Node::as_leaf).cloned()
                    }
                    _ => None,
                };
                let Some(leaf) = leaf.filter(|l| l.kind == LeafKind::Condition) else {
                    proposal
                        .rejected
                        .push(reject("not a single condition".into()));
                    continue;
                };
                let unknown = leaf
                    .params
                    .values()
                    .filter_map(ParamValue::as_object)
                    .find(|o| !scene.objects.iter().any(|s| s.name == *o));
                match unknown {
                    Some(o) => proposal
                        .rejected
                        .push(reject(format!("{o:?} is not an object of the scene"))),
                    None => proposal.conditions.push(node),
                }
            }
            Err(e) => {
                let reason = match e {
                    CoreError::Syntax { message, .. } => message,
                    other => other.to_string(),
                };
                proposal.rejected.push(reject(reason));
            }
        }
    }
    proposal
}

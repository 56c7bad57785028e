//! Reading words: object names and their aliases, phrases on word boundaries, numbers with
//! units (distances, angles), and the split of a text into clauses.

use super::{HALF_TURN, QUARTER_TURN};
use bt_core::goals::SceneInfo;
use std::f64::consts::PI;

/// Words that name each object: its full name, and each word of it no other object shares
/// (but no article or preposition); longest first, so "green cube" wins over "green".
pub(super) fn aliases(scene: &SceneInfo) -> Vec<(String, usize)> {
    let mut out = Vec::new();
    for (i, o) in scene.objects.iter().enumerate() {
        let name = o.name.to_lowercase();
        out.push((name.clone(), i));
        for w in name.split_whitespace() {
            let shared =
                scene.objects.iter().enumerate().any(|(j, p)| {
                    j != i && p.name.to_lowercase().split_whitespace().any(|x| x == w)
                });
            // "shelf a" is not named by every "a".
            let function_word = ["a", "an", "the", "i", "of", "on", "in", "to", "at", "and"];
            if !shared && w != name && !function_word.contains(&w) {
                out.push((w.to_string(), i));
            }
        }
    }
    out.sort_by_key(|a| std::cmp::Reverse(a.0.len()));
    out
}

/// Whether `text[start..start + len]` stands as whole words.
fn is_word_at(text: &str, start: usize, len: usize) -> bool {
    let before = text[..start]
        .chars()
        .next_back()
        .is_none_or(|c| !c.is_alphanumeric());
    let after = text[start + len..]
        .chars()
        .next()
        .is_none_or(|c| !c.is_alphanumeric());
    before && after
}

/// A name found in a clause: where it starts and ends, and which object it names.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub(super) struct Mention {
    pub start: usize,
    pub end: usize,
    pub object: usize,
}

/// The objects a clause names, in the order written.
pub(super) fn mentions(clause: &str, aliases: &[(String, usize)]) -> Vec<Mention> {
    let mut taken = vec![false; clause.len()];
    let mut out = Vec::new();
    for (alias, i) in aliases {
        let mut from = 0;
        while let Some(k) = clause[from..].find(alias.as_str()) {
            let start = from + k;
            let end = start + alias.len();
            if is_word_at(clause, start, alias.len()) && !taken[start..end].iter().any(|t| *t) {
                taken[start..end].iter_mut().for_each(|t| *t = true);
                out.push(Mention {
                    start,
                    end,
                    object: *i,
                });
            }
            from = end;
        }
    }
    out.sort();
    out
}

/// Where the first of `phrases` stands as whole words in `text`.
pub(super) fn find_any(text: &str, phrases: &[&str]) -> Option<usize> {
    phrases
        .iter()
        .filter_map(|w| {
            let mut from = 0;
            while let Some(k) = text[from..].find(w) {
                if is_word_at(text, from + k, w.len()) {
                    return Some(from + k);
                }
                from += k + w.len();
            }
            None
        })
        .min()
}

/// Whether one of `phrases` stands as whole words in `text`.
pub(super) fn has_any(text: &str, phrases: &[&str]) -> bool {
    find_any(text, phrases).is_some()
}

/// Numbers in the text with the word (or sign) after each: "20 cm" and "20cm" give
/// (20, "cm"), "180°" gives (180, "°"), "3.14" alone gives (3.14, "").
fn quantities(text: &str) -> Vec<(f64, String)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let boundary = i == 0 || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'.');
        if !(b[i].is_ascii_digit() && boundary) {
            i += 1;
            continue;
        }
        let mut j = i;
        while j < b.len() && (b[j].is_ascii_digit() || b[j] == b'.') {
            j += 1;
        }
        let mut k = j;
        while k < b.len() && b[k] == b' ' {
            k += 1;
        }
        let rest = &text[k..];
        let unit = if rest.starts_with('°') {
            "°".to_string()
        } else {
            rest.chars().take_while(|c| c.is_alphabetic()).collect()
        };
        if let Ok(v) = text[i..j].trim_end_matches('.').parse() {
            out.push((v, unit));
        }
        i = j;
    }
    out
}

/// Phrases of a quarter turn.
pub(super) const QUARTER: [&str; 5] = [
    "pi/2",
    "π/2",
    "half pi",
    "quarter turn",
    "quarter of a turn",
];
/// Phrases of a half turn.
pub(super) const HALF: [&str; 14] = [
    "half a turn",
    "half turn",
    "half-turn",
    "upside down",
    "the other way",
    "turned around",
    "turn around",
    "turn it around",
    "flipped",
    "flip",
    "facing the other way",
    "face the other way",
    "pi",
    "π",
];
/// Words of turning that take a number ("rotated 90 degrees").
pub(super) const TURNING: [&str; 5] = ["rotated", "rotate", "turned", "turn", "rotating"];
/// Units of angles and of distances.
pub(super) const UNITS: [&str; 21] = [
    "degrees",
    "degree",
    "deg",
    "radians",
    "radian",
    "rad",
    "mm",
    "millimetres",
    "millimeters",
    "millimetre",
    "millimeter",
    "cm",
    "centimetres",
    "centimeters",
    "centimetre",
    "centimeter",
    "m",
    "metres",
    "meters",
    "metre",
    "meter",
];

/// A yaw the words ask for: "half a turn", "turned around", "pi", "90 degrees", "180°",
/// "1.57 rad", or a bare number after "rotated" / "turned".
pub(super) fn rotation(clause: &str) -> Option<f64> {
    if has_any(clause, &QUARTER) {
        return Some(QUARTER_TURN);
    }
    if has_any(clause, &HALF) {
        return Some(HALF_TURN);
    }
    // "turn the fork and the knife around": the clause after the split ends in "around".
    if clause.ends_with(" around") {
        return Some(HALF_TURN);
    }
    let turning = has_any(clause, &TURNING);
    for (v, unit) in quantities(clause) {
        match unit.as_str() {
            // Rounded to 2 decimals, like the study's 1.57 and 3.14.
            "degrees" | "degree" | "deg" | "°" => {
                return Some((v * PI / 180.0 * 100.0).round() / 100.0);
            }
            "radians" | "radian" | "rad" => return Some(v),
            "" if turning && v <= HALF_TURN + 0.01 => return Some(v),
            _ => {}
        }
    }
    None
}

/// A distance the words give, in metres: "15 cm", "200 mm", "0.1 m", "20 centimetres".
pub(super) fn distance(clause: &str) -> Option<f64> {
    quantities(clause).into_iter().find_map(|(v, unit)| {
        let scale = match unit.as_str() {
            "mm" | "millimetres" | "millimeters" | "millimetre" | "millimeter" => 0.001,
            "cm" | "centimetres" | "centimeters" | "centimetre" | "centimeter" => 0.01,
            "m" | "metres" | "meters" | "metre" | "meter" => 1.0,
            _ => return None,
        };
        Some(v * scale)
    })
}

/// Phrases that give a tower's order rather than a place in it.
pub(super) const TOP_DOWN: [&str; 5] = [
    "from the top down",
    "from top to bottom",
    "top to bottom",
    "from the top",
    "top down",
];
pub(super) const BOTTOM_UP: [&str; 4] = [
    "from the bottom up",
    "bottom to top",
    "from the bottom",
    "bottom up",
];

/// The text in lower case, split into sentences and each sentence into clauses at list
/// words and punctuation: (clause, sentence) pairs. Order phrases of towers are removed,
/// arrows read as "to", "as its base" as "at the base".
pub(super) fn clauses(text: &str) -> Vec<(String, usize)> {
    let mut t = format!(" {} ", text.to_lowercase())
        .replace(['\u{2019}', '\u{2018}'], "'")
        .replace(['(', ')'], " | ")
        .replace("->", " to ")
        .replace("=>", " to ")
        .replace('→', " to ")
        .replace("top-down", "top down")
        .replace("bottom-up", "bottom up")
        .replace(" as its base", " at the base")
        .replace(" as the base", " at the base")
        .replace(" at its base", " at the base");
    for phrase in TOP_DOWN.iter().chain(&BOTTOM_UP) {
        t = t.replace(phrase, " ");
    }
    for end in [". ", "! ", "? "] {
        t = t.replace(end, " \u{1} ");
    }
    for sep in [
        " and then ",
        " then ",
        " and ",
        ",",
        ";",
        " also ",
        " after that ",
        " afterwards ",
        " finally ",
        " plus ",
        " with ",
    ] {
        t = t.replace(sep, " | ");
    }
    // "the red cube which is on the yellow cube": the relative clause on its own.
    t = t.replace(" which ", " | which ");
    t.split('\u{1}')
        .enumerate()
        .flat_map(|(k, sentence)| {
            sentence
                .split('|')
                .map(|c| {
                    c.trim()
                        .trim_end_matches(['.', '!', '?'])
                        .trim()
                        .to_string()
                })
                .filter(|c| !c.is_empty())
                .map(move |c| (c, k))
                .collect::<Vec<_>>()
        })
        .collect()
}

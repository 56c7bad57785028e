//! The coverage check: every word of the text is an object's name, a word of a phrase the
//! parser reads (relations, rotations, towers, units), or one of the words that carry no
//! goal of their own (articles, verbs of placing, politeness); any other word is reported
//! in `Proposal::unparsed` with the clause it stood in, so a goal set that silently left
//! part of the sentence out cannot look complete.

use super::relations::{
    ABOVE, BEHIND, BESIDE, FRONT, GRASP, IN, LEFT, LEFT_ALONE, LEFT_AS_IS, NEAR, OFF, ON, PRONOUNS,
    RIGHT, TOWER, UNDER,
};
use super::words::{BOTTOM_UP, HALF, QUARTER, TOP_DOWN, TURNING, UNITS};
use bt_core::goals::{Proposal, Rejected, SceneInfo};
use std::collections::HashSet;

/// Words that carry no goal of their own: what a goal sentence is made of around its
/// objects and relations.
#[rustfmt::skip]
const CARRY_NOTHING: &[&str] = &[
    "a", "an", "the", "and", "or", "to", "of", "at", "by", "for", "as", "so", "than", "its",
    "i", "we", "you", "me", "my", "our", "your", "it", "they", "them", "their", "there", "here",
    "this", "that", "these", "those", "one", "ones", "other", "others", "each", "every", "all",
    "both", "two", "three", "four", "five", "over", "up", "down", "out", "where", "when",
    "while", "about", "either", "way", "same", "is", "are", "be", "been", "being", "am", "was",
    "were", "should", "must", "has", "have", "had", "will", "would", "can", "could", "shall",
    "want", "wants", "like", "need", "needs", "please", "kindly", "let", "us", "i'd", "i'm",
    "we'd", "let's", "it's", "just", "only", "ok", "okay", "now", "end", "ends", "ended",
    "done", "finish", "finished", "state", "result", "goal", "task", "job", "wish", "sure",
    "then", "next", "first", "second", "third", "last", "finally", "after", "afterwards",
    "also", "too", "well", "does", "do", "likewise", "again", "middle", "very", "little",
    "small", "big", "level", "per", "order", "bottom", "top", "base", "highest", "lowest",
    "else", "nothing", "rest", "remaining", "what", "which", "put", "puts", "place", "placed",
    "places", "set", "sets", "lay", "laid", "lays", "lie", "lies", "lying", "move", "moved",
    "moves", "drop", "dropped", "throw", "thrown", "toss", "bring", "brought", "take", "taken",
    "get", "gets", "got", "carry", "deliver", "push", "roll", "kick", "slide", "stack",
    "stacked", "pile", "piled", "build", "built", "make", "made", "arrange", "arranged",
    "position", "positioned", "sort", "go", "goes", "going", "belong", "belongs", "sit", "sits",
    "sitting", "rests", "resting", "stand", "stands", "standing", "contain", "contains",
    "containing", "hold", "holds", "holding", "receive", "receives", "stay", "stays", "remain",
    "remains", "keep", "kept", "leave", "left", "ending", "turned", "rotated", "facing", "face",
    "around", "cutlery", "item", "items", "thing", "things", "piece", "pieces", "see", "marked",
    "shove", "deposit", "centre", "center", "setting", "settings",
];

/// The words the study's parser reads in `scene`'s texts.
pub(super) fn study_vocabulary(scene: &SceneInfo) -> HashSet<String> {
    let lists: [&[&str]; 22] = [
        &LEFT,
        &RIGHT,
        &BEHIND,
        &FRONT,
        &BESIDE,
        &UNDER,
        &ABOVE,
        &ON,
        &IN,
        &OFF,
        &TOWER,
        &GRASP,
        &NEAR,
        &PRONOUNS,
        &LEFT_ALONE,
        &LEFT_AS_IS,
        &TOP_DOWN,
        &BOTTOM_UP,
        &QUARTER,
        &HALF,
        &TURNING,
        &UNITS,
    ];
    let mut words = vocabulary(scene);
    words.extend(lists.iter().flat_map(|l| l.iter()).flat_map(|p| tokens(p)));
    words
}

/// The words any parser reads in `scene`'s texts: its objects' names (and their plurals)
/// and the words that carry no goal.
pub(super) fn vocabulary(scene: &SceneInfo) -> HashSet<String> {
    let mut words: HashSet<String> = CARRY_NOTHING.iter().flat_map(|p| tokens(p)).collect();
    for o in &scene.objects {
        for w in tokens(&o.name) {
            words.insert(format!("{w}s"));
            words.insert(w);
        }
    }
    words
}

/// The words of `text`: letters and digits, "'s" dropped ("the plate's left"), digits
/// before a unit dropped ("20cm").
pub(super) fn tokens(text: &str) -> Vec<String> {
    text.to_lowercase()
        .replace(['\u{2019}', '\u{2018}'], "'")
        .split(|c: char| !(c.is_alphanumeric() || c == '\''))
        .map(|w| w.trim_matches('\'').trim_end_matches("'s"))
        .map(|w| w.trim_start_matches(|c: char| c.is_ascii_digit()))
        .filter(|w| !w.is_empty())
        .map(str::to_string)
        .collect()
}

/// Reports each clause with a word the parser does not read, unless the clause was
/// reported already.
pub(super) fn report_unread(
    p: &mut Proposal,
    clauses: &[(String, usize)],
    known: &HashSet<String>,
) {
    for (clause, _) in clauses {
        if p.unparsed
            .iter()
            .chain(&p.rejected)
            .any(|r| r.line == *clause)
        {
            continue;
        }
        let unread: Vec<String> = tokens(clause)
            .into_iter()
            .filter(|w| !known.contains(w))
            .map(|w| format!("{w:?}"))
            .collect();
        if !unread.is_empty() {
            p.unparsed.push(Rejected {
                line: clause.clone(),
                reason: format!("words not understood: {}", unread.join(", ")),
            });
        }
    }
}

//! Goals in words for a robot of one's own: the conditions of any node library read from
//! their templates. `{item} on {place}` reads "put the apple on the shelf", `holding {item}`
//! "hold the apple", `at {place}` "go to the shelf": each template's words (or a phrase of
//! the same meaning: "onto" for "on", "pick up" for "holding") must stand between and
//! around the objects as the template places them, and each object must fit its parameter's
//! domain. What no template reads goes to `unparsed`, a clause two templates read alike to
//! `ambiguous`, with the same coverage check as the study's parser.

use super::coverage::{report_unread, tokens, vocabulary};
use super::relations::{ABOVE, BESIDE, GRASP, IN, NEAR, ON, PRONOUNS, UNDER};
use super::words::{Mention, aliases, clauses, find_any, has_any, mentions};
use bt_core::goals::{Ambiguity, GoalTranslator, Proposal, Rejected, SceneInfo};
use bt_core::library::{ObjectDomain, ParamType};
use bt_core::prelude::*;
use std::collections::HashSet;

/// Reads goal text against any node library's condition templates.
///
/// ```
/// use bt_core::goals::{GoalTranslator, SceneInfo, SceneObject};
/// use bt_core::prelude::*;
/// let library = NodeLibrary::from_toml_str(r#"
/// version = 1
/// [[conditions]]
/// template = "{item} on {place}"
/// params = [{ name = "item", type = { type = "object", domain = "any" } },
///           { name = "place", type = { type = "object", domain = "any" } }]
/// "#).unwrap();
/// let scene = SceneInfo {
///     objects: ["apple", "shelf"].iter().map(|n| SceneObject {
///         name: n.to_string(), movable: false, container: false,
///         position: [0.0; 3], half_extents: [0.0; 3],
///     }).collect(),
///     ..SceneInfo::default()
/// };
/// let p = bt_llm::LibraryGoalParser::new(library.clone())
///     .translate("put the apple onto the shelf", &scene)
///     .unwrap();
/// let goal = BehaviorTree::new(p.conditions[0].clone()).unwrap();
/// assert_eq!(export(&goal, &library, Format::StringForm), r#""apple" on "shelf"?"#);
/// ```
#[derive(Debug, Clone)]
pub struct LibraryGoalParser {
    library: NodeLibrary,
    patterns: Vec<Pattern>,
}

/// One piece of a condition's template.
#[derive(Debug, Clone)]
enum Part {
    /// A literal word.
    Word(String),
    /// An object parameter.
    Object(String, ObjectDomain),
}

/// A condition template as a sequence of words and object slots; parameters of other
/// types take their defaults.
#[derive(Debug, Clone)]
struct Pattern {
    behavior: String,
    parts: Vec<Part>,
    defaults: Vec<(String, ParamValue)>,
}

impl Pattern {
    fn of(b: &Behavior) -> Option<Pattern> {
        let mut parts = Vec::new();
        let mut defaults = Vec::new();
        for token in b.template.split_whitespace() {
            let Some(name) = token.strip_prefix('{').and_then(|t| t.strip_suffix('}')) else {
                parts.push(Part::Word(token.to_lowercase()));
                continue;
            };
            let spec = b.param(name)?;
            match &spec.ty {
                ParamType::Object { domain } => parts.push(Part::Object(name.into(), *domain)),
                other => defaults.push((name.to_string(), other.default_value()?)),
            }
        }
        let slots = parts
            .iter()
            .filter(|p| matches!(p, Part::Object(..)))
            .count();
        (slots > 0).then(|| Pattern {
            behavior: b.name.clone(),
            parts,
            defaults,
        })
    }

    fn slots(&self) -> usize {
        self.parts
            .iter()
            .filter(|p| matches!(p, Part::Object(..)))
            .count()
    }
}

/// Phrases that say what a template's word says: "onto" for "on", "pick up" for "holding".
fn synonyms(word: &str) -> Vec<&'static str> {
    let groups: [&[&str]; 6] = [&ON, &IN, &UNDER, &ABOVE, &BESIDE, &GRASP];
    let mut out: Vec<&'static str> = groups
        .into_iter()
        .filter(|g| g.contains(&word))
        .flat_map(|g| g.iter().copied())
        .collect();
    if ["at", "near"].contains(&word) {
        out.extend(NEAR);
        out.extend(["at", "near", "by", "to"]);
    }
    let holding = [
        "holding", "hold", "holds", "held", "carrying", "carry", "carries",
    ];
    if holding.contains(&word) {
        out.extend(GRASP);
        out.extend(holding);
        out.extend(["has", "have", "grasping"]);
    }
    out
}

/// Whether `segment` holds `word` or a phrase of the same meaning; exact when the word
/// itself is there.
fn says(segment: &str, word: &str) -> Option<bool> {
    if has_any(segment, &[word]) {
        return Some(true);
    }
    has_any(segment, &synonyms(word)).then_some(false)
}

impl LibraryGoalParser {
    /// A parser of `library`'s condition templates.
    pub fn new(library: NodeLibrary) -> Self {
        let patterns = library
            .behaviors()
            .iter()
            .filter(|b| b.kind == LeafKind::Condition)
            .filter_map(Pattern::of)
            .collect();
        LibraryGoalParser { library, patterns }
    }

    /// The words the library's templates give, and their phrases of the same meaning.
    fn vocabulary(&self, scene: &SceneInfo) -> HashSet<String> {
        let mut words = vocabulary(scene);
        words.extend(PRONOUNS.iter().flat_map(|p| tokens(p)));
        for b in self.library.behaviors() {
            for w in b
                .template
                .split_whitespace()
                .filter(|w| !w.starts_with('{'))
            {
                words.extend(tokens(w));
                words.extend(synonyms(&w.to_lowercase()).iter().flat_map(|p| tokens(p)));
            }
        }
        words
    }

    /// How well `pattern` reads `clause` with `objects` in its slots: the number of its
    /// words found as written (`None` if one is missing or an object does not fit).
    fn fit(
        &self,
        pattern: &Pattern,
        clause: &str,
        objects: &[Mention],
        scene: &SceneInfo,
    ) -> Option<usize> {
        let flagged = scene.objects.iter().any(|o| o.movable || o.container);
        let mut exact = 0;
        let mut slot = 0;
        let mut words: Vec<&str> = Vec::new();
        let mut check_words = |words: &mut Vec<&str>, from: usize, to: usize| -> Option<()> {
            for w in words.drain(..) {
                exact += usize::from(says(&clause[from..to], w)?);
            }
            Some(())
        };
        for part in &pattern.parts {
            match part {
                Part::Word(w) => words.push(w),
                Part::Object(_, domain) => {
                    let m = objects.get(slot)?;
                    let from = if slot == 0 { 0 } else { objects[slot - 1].end };
                    check_words(&mut words, from, m.start)?;
                    let o = &scene.objects[m.object];
                    let fits = match domain {
                        ObjectDomain::Any => true,
                        ObjectDomain::Movable => o.movable || !flagged,
                        ObjectDomain::Container => o.container || !flagged,
                    };
                    if !fits {
                        return None;
                    }
                    slot += 1;
                }
            }
        }
        let from = objects.get(slot.wrapping_sub(1)).map_or(0, |m| m.end);
        check_words(&mut words, from, clause.len())?;
        Some(exact)
    }

    fn leaf(pattern: &Pattern, objects: &[Mention], scene: &SceneInfo) -> Leaf {
        let mut leaf = Leaf::condition(&pattern.behavior, []);
        let slots = pattern.parts.iter().filter_map(|p| match p {
            Part::Object(name, _) => Some(name),
            Part::Word(_) => None,
        });
        for (name, m) in slots.zip(objects) {
            let object = ParamValue::Object(scene.objects[m.object].name.clone());
            leaf.params.insert(name.clone(), object);
        }
        for (name, v) in &pattern.defaults {
            leaf.params.insert(name.clone(), v.clone());
        }
        leaf
    }

    /// Whether `first` is a step toward `later` rather than a goal: a precondition of an
    /// action that achieves `later` ("pick up the apple and put it on the shelf").
    fn is_step(&self, first: &Leaf, later: &Leaf) -> bool {
        self.library.achievers(&later.behavior).iter().any(|a| {
            a.preconditions
                .iter()
                .any(|c| c.behavior == first.behavior && !c.negated)
        }) && first
            .params
            .values()
            .all(|v| later.params.values().any(|w| w == v))
    }
}

impl GoalTranslator for LibraryGoalParser {
    fn translate(&mut self, text: &str, scene: &SceneInfo) -> Result<Proposal, CoreError> {
        let aliases = aliases(scene);
        let parts = clauses(text);
        let mut p = Proposal {
            reasoning: "offline parser over the library's condition templates".into(),
            ..Proposal::default()
        };
        let mut last: Option<usize> = None;
        // Each goal with the sentence it came from, for the steps dropped at the end.
        let mut read: Vec<(Leaf, usize)> = Vec::new();
        for (clause, sentence) in &parts {
            let mut objects = mentions(clause, &aliases);
            if let (Some(at), Some(l)) = (find_any(clause, &PRONOUNS), last)
                && objects.iter().all(|m| m.object != l)
            {
                let word = PRONOUNS
                    .iter()
                    .find(|w| clause[at..].starts_with(*w))
                    .map_or(2, |w| w.len());
                objects.push(Mention {
                    start: at,
                    end: at + word,
                    object: l,
                });
                objects.sort();
            }
            if let Some(m) = objects.last() {
                last = Some(m.object);
            }
            let mut fits: Vec<(usize, &Pattern)> = self
                .patterns
                .iter()
                .filter(|pat| pat.slots() == objects.len())
                .filter_map(|pat| self.fit(pat, clause, &objects, scene).map(|e| (e, pat)))
                .collect();
            fits.sort_by_key(|(exact, _)| std::cmp::Reverse(*exact));
            let Some(&(best, pattern)) = fits.first() else {
                let known: Vec<&str> = self
                    .patterns
                    .iter()
                    .map(|pat| pat.behavior.as_str())
                    .collect();
                p.unparsed.push(Rejected {
                    line: clause.clone(),
                    reason: format!(
                        "no condition of the library reads it with its {} object(s) ({})",
                        objects.len(),
                        known.join(", ")
                    ),
                });
                continue;
            };
            let same: Vec<&Pattern> = fits
                .iter()
                .skip(1)
                .filter(|(e, _)| *e == best)
                .map(|(_, pat)| *pat)
                .collect();
            if !same.is_empty() {
                p.ambiguous.push(Ambiguity {
                    line: clause.clone(),
                    chosen: format!("{:?}", pattern.behavior),
                    alternatives: same
                        .iter()
                        .map(|pat| format!("{:?}", pat.behavior))
                        .collect(),
                });
            }
            read.push((Self::leaf(pattern, &objects, scene), *sentence));
        }
        let steps: Vec<bool> = (0..read.len())
            .map(|i| {
                read[i + 1..]
                    .iter()
                    .any(|(later, k)| *k == read[i].1 && self.is_step(&read[i].0, later))
            })
            .collect();
        p.conditions = read
            .into_iter()
            .zip(steps)
            .filter(|(_, step)| !step)
            .map(|((leaf, _), _)| Node::leaf(leaf))
            .collect();
        report_unread(&mut p, &parts, &self.vocabulary(scene));
        Ok(p)
    }
}

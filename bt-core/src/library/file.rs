//! A library file as people write it. Besides the library's own form (`behaviors`, each with
//! its kind, condition templates as tables), a file may list `conditions` and `actions` in
//! sections of their own, leave a name to its template's words (`{item} on {place}` is
//! `on`), and write pre- and postconditions in the string form over the behaviour's own
//! parameters (`"holding {item}"`, `"not holding {item}"`). Loading turns all of it into
//! [`NodeLibrary`]'s one form, which is what libraries are written back as.

use super::template::{Piece, pieces};
use super::{Arg, Behavior, ConditionTemplate, NodeLibrary, ParamSpec};
use crate::tree::LeafKind;
use serde::Deserialize;

/// The top level of a library file; behaviours keep the order `behaviors`, `conditions`,
/// `actions`.
#[derive(Debug, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
pub(crate) struct LibraryFile {
    version: u32,
    #[serde(default)]
    behaviors: Vec<BehaviorEntry>,
    #[serde(default)]
    conditions: Vec<BehaviorEntry>,
    #[serde(default)]
    actions: Vec<BehaviorEntry>,
    #[serde(default)]
    custom: Vec<super::CustomSpec>,
}

/// One behaviour as written; see [`Behavior`] for the fields' meaning.
#[derive(Debug, Deserialize, schemars::JsonSchema)]
#[serde(deny_unknown_fields)]
struct BehaviorEntry {
    #[serde(default)]
    name: String,
    #[serde(default)]
    model_id: String,
    kind: Option<LeafKind>,
    #[serde(default)]
    description: String,
    #[serde(default)]
    params: Vec<ParamSpec>,
    template: String,
    #[serde(default)]
    preconditions: Vec<ConditionEntry>,
    #[serde(default)]
    postconditions: Vec<ConditionEntry>,
    #[serde(default = "super::default_cost")]
    cost: f64,
    #[serde(default)]
    foreign: bool,
}

/// A pre- or postcondition: the string form or the library's own table.
#[derive(Debug, Deserialize, schemars::JsonSchema)]
#[serde(untagged)]
enum ConditionEntry {
    Text(String),
    Table(ConditionTemplate),
}

impl TryFrom<LibraryFile> for NodeLibrary {
    type Error = String;

    fn try_from(file: LibraryFile) -> Result<Self, String> {
        let sections = [
            ("behaviors", None, file.behaviors),
            ("conditions", Some(LeafKind::Condition), file.conditions),
            ("actions", Some(LeafKind::Action), file.actions),
        ];
        let mut entries = Vec::new();
        for (section, implied, list) in sections {
            for (i, e) in list.into_iter().enumerate() {
                let kind = match (implied, e.kind) {
                    (Some(k), None) | (None, Some(k)) => k,
                    (Some(k), Some(given)) if k == given => k,
                    (Some(_), Some(given)) => {
                        return Err(format!("{section}[{i}] says kind {given:?}"));
                    }
                    (None, None) => return Err(format!("{section}[{i}] has no kind")),
                };
                entries.push((kind, e));
            }
        }
        let mut behaviors: Vec<Behavior> = entries
            .iter()
            .map(|(kind, e)| Behavior {
                name: match e.name.is_empty() {
                    true => words_of(&e.template),
                    false => e.name.clone(),
                },
                model_id: e.model_id.clone(),
                kind: *kind,
                description: e.description.clone(),
                params: e.params.clone(),
                template: e.template.clone(),
                preconditions: Vec::new(),
                postconditions: Vec::new(),
                cost: e.cost,
                foreign: e.foreign,
            })
            .collect();
        // Conditions written as text are read against every condition's template, so they
        // are resolved once all names are known.
        let conditions: Vec<Behavior> = behaviors
            .iter()
            .filter(|b| b.kind == LeafKind::Condition)
            .cloned()
            .collect();
        for (b, (_, e)) in behaviors.iter_mut().zip(&entries) {
            let read = |list: &[ConditionEntry], what: &str| -> Result<_, String> {
                list.iter()
                    .map(|c| match c {
                        ConditionEntry::Table(t) => Ok(t.clone()),
                        ConditionEntry::Text(text) => read_condition(text, &conditions)
                            .map_err(|m| format!("{what} {text:?} of {:?}: {m}", b.name)),
                    })
                    .collect()
            };
            b.preconditions = read(&e.preconditions, "precondition")?;
            b.postconditions = read(&e.postconditions, "postcondition")?;
        }
        // The version is checked with the rest by `NodeLibrary::check`.
        Ok(NodeLibrary {
            version: file.version,
            behaviors,
            custom: file.custom,
        })
    }
}

/// A template's words without its placeholders: `drop {item} on {place}` -> `drop on`.
fn words_of(template: &str) -> String {
    let ps = pieces(template).unwrap_or_default();
    let words = ps.iter().filter_map(|p| match p {
        Piece::Text(t) => Some(t.split_whitespace()),
        Piece::Param(_) => None,
    });
    words.flatten().collect::<Vec<_>>().join(" ")
}

/// Reads `[not] <a condition's template with the owner's {parameters}>`, e.g.
/// `not holding {item}` against `holding {item}`.
fn read_condition(text: &str, conditions: &[Behavior]) -> Result<ConditionTemplate, String> {
    let (negated, rest) = match text.trim().strip_prefix("not ") {
        Some(rest) => (true, rest),
        None => (false, text.trim()),
    };
    let written = tokens(rest)?;
    for c in conditions {
        let Ok(wanted) = tokens(&c.template) else {
            continue;
        };
        if wanted.len() != written.len() {
            continue;
        }
        let mut args = std::collections::BTreeMap::new();
        let fits = wanted.iter().zip(&written).all(|(w, t)| match (w, t) {
            (Token::Word(a), Token::Word(b)) => a == b,
            (Token::Param(p), Token::Param(q)) => {
                args.insert(p.to_string(), Arg::Param(q.to_string()));
                true
            }
            _ => false,
        });
        if fits {
            return Ok(ConditionTemplate {
                behavior: c.name.clone(),
                negated,
                args,
            });
        }
    }
    let known: Vec<&str> = conditions.iter().map(|c| c.template.as_str()).collect();
    Err(format!(
        "matches no condition's template ({})",
        known.join(", ")
    ))
}

enum Token<'a> {
    Word(&'a str),
    Param(&'a str),
}

fn tokens(template: &str) -> Result<Vec<Token<'_>>, String> {
    let mut out = Vec::new();
    for p in pieces(template)? {
        match p {
            Piece::Text(t) => out.extend(t.split_whitespace().map(Token::Word)),
            Piece::Param(name) => out.push(Token::Param(name)),
        }
    }
    Ok(out)
}

impl NodeLibrary {
    /// Fills each model ID left out with the behaviour's name in camel case.
    pub(super) fn with_model_ids(mut self) -> Self {
        for b in self.behaviors.iter_mut().filter(|b| b.model_id.is_empty()) {
            b.model_id = b
                .name
                .split(|c: char| !c.is_alphanumeric())
                .flat_map(|w| {
                    let mut cs = w.chars();
                    cs.next()
                        .map(|f| f.to_uppercase().chain(cs).collect::<String>())
                })
                .collect();
        }
        self
    }
}

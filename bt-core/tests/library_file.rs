//! Library files in their short forms: `[[conditions]]` / `[[actions]]` sections, names
//! from the template's words, pre- and postconditions in the string form, and the errors
//! that name a bad entry.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::library::{Arg, ConditionTemplate};
use bt_core::prelude::*;

const GRIPPER: &str = r#"
version = 1
[[conditions]]
template = "at {place}"
params = [{ name = "place", type = { type = "object", domain = "any" } }]
[[conditions]]
template = "holding {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
[[actions]]
template = "pick {item}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }]
preconditions = ["at {item}"]
postconditions = ["holding {item}", { behavior = "at", negated = true, args = { place = { value = { object = "shelf" } } } }]
[[actions]]
name = "drop"
template = "drop {item} at {place}"
params = [{ name = "item", type = { type = "object", domain = "movable" } }, { name = "place", type = { type = "object", domain = "any" } }]
preconditions = ["holding {item}", "at  {place}"]
postconditions = ["not holding {item}"]
"#;

fn check(text: &str, expected: Result<&str, &str>) {
    let got = NodeLibrary::from_toml_str(text);
    match (got, expected) {
        (Ok(lib), Ok(json)) => {
            let mine: serde_json::Value = serde_json::from_str(&lib.to_json()).unwrap();
            let want: serde_json::Value = serde_json::from_str(json).unwrap();
            assert_eq!(mine["behaviors"], want, "{text}");
        }
        (Err(e), Err(part)) => assert!(e.to_string().contains(part), "{e} lacks {part}"),
        (got, want) => panic!("{text}\ngot {got:?}, want {want:?}"),
    }
}

#[test]
fn sections_names_and_conditions_in_the_string_form() {
    let lib = NodeLibrary::from_toml_str(GRIPPER).unwrap();
    let names: Vec<(&str, LeafKind)> = lib
        .behaviors()
        .iter()
        .map(|b| (b.name.as_str(), b.kind))
        .collect();
    use LeafKind::*;
    let want = [
        ("at", Condition),
        ("holding", Condition),
        ("pick", Action),
        ("drop", Action),
    ];
    assert_eq!(names, want);
    let drop = lib.get("drop").unwrap();
    assert_eq!(drop.model_id, "Drop");
    let pre = &drop.preconditions;
    assert_eq!(pre[0], ConditionTemplate::same_params("holding", &["item"]));
    assert_eq!(pre[1], ConditionTemplate::same_params("at", &["place"]));
    assert!(drop.postconditions[0].negated);
    let pick = lib.get("pick").unwrap();
    assert_eq!(
        pick.preconditions[0].args["place"],
        Arg::Param("item".into())
    );
    assert!(pick.postconditions[1].negated);
    // Written back in the library's one form, it loads as the same library.
    assert_eq!(NodeLibrary::from_json_str(&lib.to_json()).unwrap(), lib);
}

#[test]
fn bad_entries_are_named() {
    let cond = r#"params = [{ name = "p", type = { type = "object", domain = "any" } }]"#;
    let cases = [
        (
            "version = 1\n[[conditions]]\ntemplate = \"near {p}\"\n",
            Err("template \"near {p}\" of \"near\" names unknown parameter {p}"),
        ),
        (
            &format!("version = 1\n[[behaviors]]\ntemplate = \"near {{p}}\"\n{cond}\n"),
            Err("behaviors[0] has no kind"),
        ),
        (
            &format!(
                "version = 1\n[[actions]]\nkind = \"condition\"\ntemplate = \"near {{p}}\"\n{cond}\n"
            ),
            Err("actions[0] says kind Condition"),
        ),
        (
            &format!(
                "version = 1\n[[conditions]]\ntemplate = \"near {{p}}\"\n{cond}\n[[actions]]\ntemplate = \"go {{p}}\"\n{cond}\npostconditions = [\"close to {{p}}\"]\n"
            ),
            Err(
                "postcondition \"close to {p}\" of \"go\": matches no condition's template (near {p})",
            ),
        ),
        (
            &format!(
                "version = 1\n[[conditions]]\ntemplate = \"near {{p}}\"\n{cond}\n[[actions]]\ntemplate = \"go {{p}}\"\n{cond}\npostconditions = [\"near {{q}}\"]\n"
            ),
            Err("\"go\" has no parameter \"q\""),
        ),
        (
            &format!("version = 2\n[[conditions]]\ntemplate = \"near {{p}}\"\n{cond}\n"),
            Err("version 2 is not supported"),
        ),
        (
            &format!("version = 1\n[[conditions]]\ntemplate = \"near {{p}}\"\n{cond}\n"),
            Ok(
                r#"[{"name": "near", "model_id": "Near", "kind": "condition", "description": "",
                    "params": [{"name": "p", "description": "", "type": {"type": "object", "domain": "any"}}],
                    "template": "near {p}", "preconditions": [], "postconditions": [], "cost": 1.0}]"#,
            ),
        ),
    ];
    for (text, expected) in cases {
        check(text, expected);
    }
}

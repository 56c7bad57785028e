//! The BehaviorTree.CPP leaves every library has without listing them: `Script` (an action
//! that runs a script over the tree's blackboard) and `ScriptCondition` (a condition that
//! holds when its script's value is true). In the string form they are `script "code"!`
//! and `script "code"?`; in XML `<Script code="..."/>` and `<ScriptCondition code="..."/>`,
//! left out of the node model because BT.CPP knows them. A library's own behaviour of the
//! same name comes first.

use super::{Behavior, ParamSpec, ParamType};
use crate::tree::LeafKind;
use std::sync::LazyLock;

/// The `Script` behaviour's name.
pub const SCRIPT: &str = "script";
/// The `ScriptCondition` behaviour's name.
pub const SCRIPT_CONDITION: &str = "script condition";

static BUILTINS: LazyLock<[Behavior; 2]> = LazyLock::new(|| {
    let code = |what: &str| ParamSpec {
        name: "code".into(),
        description: format!("{what}, in BT.CPP's scripting language (docs/scripts.md)"),
        ty: ParamType::Text {
            default: String::new(),
        },
    };
    let behavior = |name: &str, model_id: &str, kind, description: &str, what: &str| Behavior {
        name: name.into(),
        model_id: model_id.into(),
        kind,
        description: description.into(),
        params: vec![code(what)],
        template: "script {code}".into(),
        preconditions: Vec::new(),
        postconditions: Vec::new(),
        cost: 1.0,
    };
    [
        behavior(
            SCRIPT,
            "Script",
            LeafKind::Action,
            "Runs a script over the blackboard; succeeds unless the script fails.",
            "statements",
        ),
        behavior(
            SCRIPT_CONDITION,
            "ScriptCondition",
            LeafKind::Condition,
            "Holds when the script's value is true.",
            "an expression",
        ),
    ]
});

/// The built-in behaviours.
pub fn builtins() -> &'static [Behavior] {
    &*BUILTINS
}

/// Whether `behavior` names a built-in behaviour that the tick engine runs itself.
pub fn is_script(behavior: &str) -> bool {
    behavior == SCRIPT || behavior == SCRIPT_CONDITION
}

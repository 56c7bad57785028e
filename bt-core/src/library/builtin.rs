//! The BehaviorTree.CPP leaves every library has without listing them: `Script` (an action
//! that runs a script over the tree's blackboard), `ScriptCondition` (a condition that
//! holds when its script's value is true), `AlwaysSuccess` and `AlwaysFailure`. In the
//! string form they are `script "code"!`, `script "code"?`, `always success!` and
//! `always failure!`; in XML `<Script code="..."/>`, `<ScriptCondition code="..."/>`,
//! `<AlwaysSuccess/>` and `<AlwaysFailure/>`, left out of the node model because BT.CPP
//! knows them. The executor runs them itself; the world never sees them. A library's own
//! behaviour of the same name comes first.

use super::{Behavior, ParamSpec, ParamType};
use crate::status::Status;
use crate::tree::LeafKind;
use std::sync::LazyLock;

/// The `Script` behaviour's name.
pub const SCRIPT: &str = "script";
/// The `ScriptCondition` behaviour's name.
pub const SCRIPT_CONDITION: &str = "script condition";
/// The `AlwaysSuccess` behaviour's name.
pub const ALWAYS_SUCCESS: &str = "always success";
/// The `AlwaysFailure` behaviour's name.
pub const ALWAYS_FAILURE: &str = "always failure";

static BUILTINS: LazyLock<[Behavior; 4]> = LazyLock::new(|| {
    let code = |what: &str| ParamSpec {
        name: "code".into(),
        description: format!("{what}, in BT.CPP's scripting language (docs/scripts.md)"),
        ty: ParamType::Text {
            default: String::new(),
        },
        direction: Default::default(),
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
        foreign: false,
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
        fixed(ALWAYS_SUCCESS, "AlwaysSuccess", "Succeeds at once."),
        fixed(ALWAYS_FAILURE, "AlwaysFailure", "Fails at once."),
    ]
});

fn fixed(name: &str, model_id: &str, description: &str) -> Behavior {
    Behavior {
        name: name.into(),
        model_id: model_id.into(),
        kind: LeafKind::Action,
        description: description.into(),
        params: Vec::new(),
        template: name.into(),
        preconditions: Vec::new(),
        postconditions: Vec::new(),
        cost: 1.0,
        foreign: false,
    }
}

/// The built-in behaviours.
pub fn builtins() -> &'static [Behavior] {
    &*BUILTINS
}

/// Whether `behavior` names a built-in behaviour that the tick engine runs itself.
pub fn is_script(behavior: &str) -> bool {
    behavior == SCRIPT || behavior == SCRIPT_CONDITION
}

/// The status a built-in `AlwaysSuccess` / `AlwaysFailure` leaf returns, if `behavior` is
/// one.
pub fn fixed_status(behavior: &str) -> Option<Status> {
    match behavior {
        ALWAYS_SUCCESS => Some(Status::Success),
        ALWAYS_FAILURE => Some(Status::Failure),
        _ => None,
    }
}

/// Whether `behavior` names one of the built-in behaviours (run by the executor itself).
pub fn is_builtin(behavior: &str) -> bool {
    builtins().iter().any(|b| b.name == behavior)
}

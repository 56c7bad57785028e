//! The BehaviorTree.CPP leaves every library has without listing them: `Script` (an action
//! that runs a script over the tree's blackboard), `ScriptCondition` (a condition that
//! holds when its script's value is true), `AlwaysSuccess` and `AlwaysFailure`. In the
//! string form they are `script "code"!`, `script "code"?`, `always success!` and
//! `always failure!`; in XML `<Script code="..."/>`, `<ScriptCondition code="..."/>`,
//! `<AlwaysSuccess/>` and `<AlwaysFailure/>`, left out of the node model because BT.CPP
//! knows them. The executor runs them itself; the world never sees them. A library's own
//! behaviour of the same name comes first. `SetBlackboard` and `UnsetBlackboard` are
//! leaves of the same kind (`set blackboard "x" "5"!`), and so are `Sleep` and
//! `WasEntryUpdated`; `Switch2`..`Switch6`, `Delay`, the loops (`LoopInt`, ...),
//! `SkipUnlessUpdated`, `WaitValueUpdate` and `Precondition` are [`builtin_custom`] nodes.

use super::{Behavior, CustomSpec, ParamSpec, ParamType, PortDirection};
use crate::status::Status;
use crate::tree::CustomCategory;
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
/// The `SetBlackboard` behaviour's name.
pub const SET_BLACKBOARD: &str = "set blackboard";
/// The `UnsetBlackboard` behaviour's name.
pub const UNSET_BLACKBOARD: &str = "unset blackboard";
/// The `Sleep` behaviour's name.
pub const SLEEP: &str = "sleep";
/// The `WasEntryUpdated` behaviour's name.
pub const WAS_ENTRY_UPDATED: &str = "was entry updated";

fn text_port(name: &str, description: &str) -> ParamSpec {
    ParamSpec {
        name: name.into(),
        description: description.into(),
        ty: ParamType::Text {
            default: String::new(),
        },
        direction: Default::default(),
    }
}

static CUSTOM: LazyLock<Vec<CustomSpec>> = LazyLock::new(|| {
    let mut out: Vec<CustomSpec> = (2..=6)
        .map(|n| CustomSpec {
            model_id: format!("Switch{n}"),
            category: CustomCategory::Control,
            description: format!(
                "Ticks the child of the first case_i equal to variable, else the last of its {} children.",
                n + 1
            ),
            ports: std::iter::once(text_port("variable", "The value compared"))
                .chain((1..=n).map(|i| text_port(&format!("case_{i}"), "A value to match")))
                .collect(),
        })
        .collect();
    out.push(CustomSpec {
        model_id: "Delay".into(),
        category: CustomCategory::Decorator,
        description: "Running for delay_msec of the world's clock, then ticks its child.".into(),
        ports: vec![text_port("delay_msec", "The delay, in milliseconds")],
    });
    for (id, item) in [
        ("LoopInt", "integer"),
        ("LoopDouble", "number"),
        ("LoopString", "string"),
        ("LoopBool", "boolean"),
    ] {
        out.push(CustomSpec {
            model_id: id.into(),
            category: CustomCategory::Decorator,
            description: format!(
                "Pops one {item} of queue into value a tick and ticks its child with it; if_empty once none is left."
            ),
            ports: vec![
                ParamSpec {
                    direction: PortDirection::InOut,
                    ..text_port("queue", "Items separated by ';', or {key} of an entry holding them")
                },
                text_port("if_empty", "The status returned when the queue is empty (default SUCCESS)"),
                ParamSpec {
                    direction: PortDirection::Output,
                    ..text_port("value", "The entry the item is written to")
                },
            ],
        });
    }
    for (id, otherwise) in [
        ("SkipUnlessUpdated", "Skipped"),
        ("WaitValueUpdate", "Running"),
    ] {
        out.push(CustomSpec {
            model_id: id.into(),
            category: CustomCategory::Decorator,
            description: format!(
                "Ticks its child if the entry was written since it last looked, else {otherwise}."
            ),
            ports: vec![text_port("entry", "The entry watched ({key} or key)")],
        });
    }
    out.push(CustomSpec {
        model_id: "Precondition".into(),
        category: CustomCategory::Decorator,
        description: "Ticks its child while the script `if` holds (checked when it starts), else returns `else`.".into(),
        ports: vec![
            text_port("if", "A script's condition (docs/scripts.md)"),
            text_port("else", "The status returned when it does not hold (default FAILURE)"),
        ],
    });
    out
});

/// BT.CPP's built-in controls and decorators with text ports, read as custom nodes the
/// executor knows: `Switch2` to `Switch6` and `Precondition`. Never written into a
/// `<TreeNodesModel>`.
pub fn builtin_custom() -> &'static [CustomSpec] {
    &CUSTOM
}

static BUILTINS: LazyLock<[Behavior; 8]> = LazyLock::new(|| {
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
        Behavior {
            params: vec![
                text_port(
                    "output_key",
                    "The entry written (a name, or {key} naming it)",
                ),
                text_port("value", "A literal, or {key} to copy that entry"),
            ],
            template: "set blackboard {output_key} {value}".into(),
            ..fixed(
                SET_BLACKBOARD,
                "SetBlackboard",
                "Writes value into the entry output_key.",
            )
        },
        Behavior {
            params: vec![text_port(
                "msec",
                "How long, in milliseconds of the world's clock",
            )],
            template: "sleep {msec}".into(),
            ..fixed(SLEEP, "Sleep", "Running until msec passed, then succeeds.")
        },
        Behavior {
            params: vec![text_port("entry", "The entry watched ({key} or key)")],
            template: "was entry updated {entry}".into(),
            ..fixed(
                WAS_ENTRY_UPDATED,
                "WasEntryUpdated",
                "Succeeds if the entry was written since it last looked, else fails.",
            )
        },
        Behavior {
            params: vec![text_port("key", "The entry removed")],
            template: "unset blackboard {key}".into(),
            ..fixed(
                UNSET_BLACKBOARD,
                "UnsetBlackboard",
                "Removes the entry key of its own scope.",
            )
        },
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

//! The offline goal parser and resolver: the defaults when no language model is configured.
//! Both say what they could not handle: `Proposal::unparsed` for words not understood,
//! `Proposal::rejected` for what was understood but refused.

mod coverage;
mod goal_parser;
mod heading;
mod library_parser;
mod order;
mod pronouns;
mod relations;
mod resolver;
mod words;

pub use goal_parser::OfflineGoalParser;
pub use library_parser::LibraryGoalParser;
pub use resolver::OfflineResolver;

use bt_core::goals::GoalTranslator;
use bt_core::prelude::*;

/// The offline goal translator for `library`: the study's parser when the library has one
/// of the study's goal conditions (`at pos`, `in` over a `target_object`; a task's subset
/// may lack the other), else [`LibraryGoalParser`] over its templates.
pub fn offline_translator(library: &NodeLibrary) -> Box<dyn GoalTranslator + Send> {
    let study = ["at pos", "in"].iter().any(|c| {
        library
            .get(c)
            .is_some_and(|b| b.kind == LeafKind::Condition && b.param("target_object").is_some())
    });
    if study {
        Box::new(OfflineGoalParser)
    } else {
        Box::new(LibraryGoalParser::new(library.clone()))
    }
}

/// Half a turn as the study's goals and the angle parameter's bounds write it.
#[expect(
    clippy::approx_constant,
    reason = "the study's tasks and the library's bounds use 3.14, not pi"
)]
pub(crate) const HALF_TURN: f64 = 3.14;
/// A quarter turn, likewise.
pub(crate) const QUARTER_TURN: f64 = 1.57;

/// Default distance of "left of", "behind"... when the words give none (docs/algorithms.md).
pub(crate) const DEFAULT_DISTANCE: f64 = 0.2;

fn round3(x: f64) -> f64 {
    let r = (x * 1000.0).round() / 1000.0;
    if r == 0.0 { 0.0 } else { r }
}

fn obj(name: &str) -> ParamValue {
    ParamValue::Object(name.to_string())
}

fn at_pos(a: &str, b: &str, off: [f64; 3], yaw: f64) -> Leaf {
    Leaf::condition(
        "at pos",
        [
            ("target_object", obj(a)),
            ("relative_object", obj(b)),
            ("offset", ParamValue::Vec3(off.map(round3))),
            ("angle", ParamValue::Angle(yaw)),
        ],
    )
}

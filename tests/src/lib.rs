#![doc = include_str!("../../README.md")]
//! (The workspace README above is compiled and run as this crate's doc test.)

use bt_core::prelude::*;

/// A tree of the study's library from its string form: the integration tests' shorthand
/// (it panics on text that does not import).
pub fn study_tree(text: &str) -> BehaviorTree {
    import(
        text,
        &NodeLibrary::study(),
        Format::StringForm,
        &Origin::Code,
    )
    .expect("the test's string-form tree imports")
    .tree
}

//! The planner and a robot's own nodes: an inferred action has no pre- or postconditions,
//! so the planner never uses it, until the library file the user edits gives it some.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::prelude::*;
use bt_core::symbolic::SymbolicWorld;
use bt_core::world::{Conditions, WorldError};
use bt_planner::{Planner, PlannerParams};

const DOOR: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
  <Sequence><DoorOpen/></Sequence></BehaviorTree>
  <TreeNodesModel><Condition ID="DoorOpen"/><Action ID="OpenDoor"/></TreeNodesModel></root>"#;

/// At the start nothing holds.
struct Nothing;
impl Conditions for Nothing {
    fn holds(&self, _: &Leaf) -> Result<bool, WorldError> {
        Ok(false)
    }
}

/// Plans the door tree over `library`: the plan's root status and its string form.
fn plan(library: &NodeLibrary) -> (Option<Status>, String) {
    let seed = import(DOOR, library, Format::Xml, &Origin::Code)
        .unwrap()
        .tree;
    let defaults = |_: &mut Leaf| {};
    let planner = Planner::new(
        library,
        PlannerParams::default().check().unwrap(),
        &defaults,
    );
    let plan = planner
        .plan(&seed, &mut || SymbolicWorld::new(library.clone(), Nothing))
        .unwrap();
    (plan.status, export(&plan.tree, library, Format::StringForm))
}

#[test]
fn a_foreign_action_is_planned_only_once_the_library_gives_it_postconditions() {
    let study = NodeLibrary::study();
    let found = study.infer(DOOR, &Origin::Code).unwrap();
    let inferred = study.extended(&found.library).unwrap();
    // As inferred: nothing achieves DoorOpen, the goal stays unplanned.
    let (status, tree) = plan(&inferred);
    assert_eq!(status, Some(Status::Failure), "{tree}");
    assert!(!tree.contains("OpenDoor"), "{tree}");
    // The user's edit of the saved library: OpenDoor makes DoorOpen hold.
    let mut file: serde_json::Value = serde_json::from_str(&found.library.to_json()).unwrap();
    for b in file["behaviors"].as_array_mut().unwrap() {
        if b["model_id"] == "OpenDoor" {
            b["postconditions"] =
                serde_json::json!([{"behavior": b_name(&found.library, "DoorOpen"), "args": {}}]);
        }
    }
    let edited = NodeLibrary::from_json_str(&file.to_string()).unwrap();
    let library = study.extended(&edited).unwrap();
    let (status, tree) = plan(&library);
    assert_eq!(status, Some(Status::Success), "{tree}");
    assert!(tree.contains("OpenDoor"), "{tree}");
}

/// The behaviour name the library gives model `id`.
fn b_name(library: &NodeLibrary, id: &str) -> String {
    library
        .behaviors()
        .iter()
        .find(|b| b.model_id == id)
        .map(|b| b.name.clone())
        .unwrap()
}

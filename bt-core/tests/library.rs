//! The node library as data.

use bt_core::prelude::*;

#[test]
fn study_library_ships_and_loads() {
    let lib = NodeLibrary::from_json_str(bt_core::library::STUDY_LIBRARY_JSON)
        .expect("shipped library loads");
    let names: Vec<&str> = lib
        .behaviors()
        .iter()
        .map(|b| b.model_id.as_str())
        .collect();
    assert_eq!(
        names,
        [
            "AtPos",
            "Grasped",
            "InContainer",
            "RobotAt",
            "RobotNear",
            "Grasp",
            "Place",
            "PlaceIn",
            "MoveTo",
            "Idle"
        ]
    );
    assert_eq!(NodeLibrary::study(), lib);
}

//! What a BO step reports as its cost besides its episodes (`StepReport::work`), which
//! schedules that share time between methods read.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]
use bt_core::params::ParamGuard;
use bt_core::prelude::*;
use bt_sim::TaskSimulator;

#[test]
fn surrogate_steps_report_their_work_and_the_initial_design_none() {
    let sim = TaskSimulator::load("cubes_and_bowl").unwrap();
    let lib = NodeLibrary::study();
    // Seven variables (a move's offset and angle, a place's offset and angle): the seed and
    // seven exploratory points come before the first surrogate step.
    let text = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( f( grasped "red cube"? grasp "red cube"! ) f( robot near "yellow cube"? move to "yellow cube" (-0.9, 0.9) 3.0! ) place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;
    let seed = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    // (step_work, the work of steps 1 to 12)
    let cases = [(75.0, [0.0; 8], [75.0; 4]), (0.0, [0.0; 8], [0.0; 4])];
    for (step_work, design, surrogate) in cases {
        let params = bt_bo::BoParams::default().step_work(step_work);
        let mut bo = bt_bo::Bo::new(params.check().unwrap(), lib.clone(), &sim, || {
            sim.scorer(None)
        });
        bo.init(&seed).unwrap();
        let work: Vec<f64> = (0..12).map(|_| bo.step().unwrap().work).collect();
        let want: Vec<f64> = design.iter().chain(&surrogate).copied().collect();
        assert_eq!(work, want, "step_work {step_work}");
    }
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let e = bt_bo::BoParams::default()
            .step_work(bad)
            .check()
            .unwrap_err();
        assert!(e.to_string().contains("step_work"), "{e}");
    }
}

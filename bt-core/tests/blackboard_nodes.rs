//! BT.CPP's blackboard built-ins: `SetBlackboard`, `UnsetBlackboard`, `Switch2`..`Switch6`
//! and `Precondition`, read from XML and ticked as BT.CPP 4.8 ticks them (the expected
//! entries were measured by ticking the same XML in behaviortreepy 0.1.4;
//! `.ci/btcpp_check` compares hundreds of random trees with them), and `ManualSelector`
//! refused with its reason.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::format::{string, xml};
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;

fn run(xml_text: &str, ticks: usize) -> (Vec<Status>, Vec<String>) {
    let lib = scripted_library();
    let tree = import(xml_text, &lib, Format::Xml, &Origin::Code)
        .unwrap()
        .tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.blackboard_mut().set("x", Value::Int(0));
    let mut world = ScriptedWorld::new();
    let roots = (0..ticks)
        .map(|_| exec.tick(&mut world).unwrap().root.unwrap())
        .collect();
    let entries = exec
        .blackboard()
        .entries()
        .map(|(k, v)| format!("{k}={v}"))
        .collect();
    (roots, entries)
}

const BUILTINS: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="Main"><Sequence>
  <SetBlackboard output_key="v" value="2"/>
  <SetBlackboard output_key="x" value="5"/>
  <SetBlackboard output_key="w" value="{x}"/>
  <Switch3 variable="{v}" case_1="1" case_2="2.0" case_3="abc">
    <Script code="r := 'one'"/><Script code="r := 'two'"/><Script code="r := 'three'"/>
    <Script code="r := 'default'"/>
  </Switch3>
  <Precondition if="x > 3" else="SUCCESS"><Script code="p := 1"/></Precondition>
  <Precondition if="x > 30" else="SUCCESS"><Script code="q := 1"/></Precondition>
  <UnsetBlackboard key="v"/>
</Sequence></BehaviorTree></root>"#;

#[test]
fn the_blackboard_builtins_tick_as_btcpp_does() {
    // BT.CPP after one tick: SUCCESS, p=1 r=two w=5 x=5 (v unset; "2" matched "2.0" as a
    // number; the literal 5 became an integer in the integer entry x).
    let (roots, entries) = run(BUILTINS, 1);
    assert_eq!(roots, [Status::Success]);
    assert_eq!(entries, ["p=1", "r=two", "w=5", "x=5"]);
}

#[test]
fn a_switch_halts_the_case_it_leaves() {
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="Main">
      <Switch2 variable="{mode}" case_1="go" case_2="wait"><A/><Script code="x := 9"/><C/>
      </Switch2></BehaviorTree></root>"#;
    let lib = scripted_library();
    let tree = import(xml, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    exec.blackboard_mut().set("mode", Value::Str("go".into()));
    let mut world = ScriptedWorld::new().script(NodeId(1), &[Status::Running; 4]);
    assert_eq!(exec.tick(&mut world).unwrap().root, Some(Status::Running));
    exec.blackboard_mut().set("mode", Value::Str("wait".into()));
    assert_eq!(exec.tick(&mut world).unwrap().root, Some(Status::Success));
    assert_eq!(exec.report().halted, [1], "the running case is halted");
    assert_eq!(exec.blackboard().get("x"), Some(&Value::Int(9)));
}

#[test]
fn bad_builtins_are_refused_by_name() {
    let lib = scripted_library();
    let manual = r#"<root BTCPP_format="4"><BehaviorTree ID="M"><ManualSelector><C/></ManualSelector></BehaviorTree></root>"#;
    let err = import(manual, &lib, Format::Xml, &Origin::Code)
        .unwrap_err()
        .to_string();
    assert!(err.contains("<ManualSelector> waits for a person"), "{err}");
    for (body, wanted) in [
        (
            r#"<Switch2 variable="{v}"><C/><C/></Switch2>"#,
            "<Switch2> has 2 children, needs 3",
        ),
        (
            r#"<Precondition else="SUCCESS"><C/></Precondition>"#,
            "needs its script in the port if",
        ),
        (
            r#"<Precondition if="x >" else="SUCCESS"><C/></Precondition>"#,
            "if=\"x >\" of <Precondition>",
        ),
        (
            r#"<Precondition if="x" else="DONE"><C/></Precondition>"#,
            "else=\"DONE\"",
        ),
    ] {
        let text =
            format!(r#"<root BTCPP_format="4"><BehaviorTree ID="M">{body}</BehaviorTree></root>"#);
        let tree = import(&text, &lib, Format::Xml, &Origin::Code)
            .unwrap()
            .tree;
        let err = Executor::new(&tree, &lib).unwrap_err().to_string();
        assert!(err.contains(wanted), "{body}: {err}");
    }
}

#[test]
fn every_format_keeps_the_builtins() {
    let lib = scripted_library();
    let tree = import(BUILTINS, &lib, Format::Xml, &Origin::Code)
        .unwrap()
        .tree;
    // Their ports are written even without the leaves' ports, and no model lists them.
    let opts = xml::XmlOptions {
        ports: false,
        ..Default::default()
    };
    let out = xml::to_string(&tree, &lib, &opts);
    for wanted in [
        r#"<SetBlackboard output_key="w" value="{x}"/>"#,
        r#"<Switch3 variable="{v}" case_1="1" case_2="2.0" case_3="abc">"#,
        r#"<Precondition if="x &gt; 3" else="SUCCESS">"#,
        r#"<UnsetBlackboard key="v"/>"#,
    ] {
        assert!(out.contains(wanted), "{out}");
    }
    assert!(!out.contains("ID=\"Switch3\""), "{out}");
    assert_eq!(
        import(&out, &lib, Format::Xml, &Origin::Code).unwrap().tree,
        tree
    );
    let s = string::to_string(&tree, &lib);
    assert!(s.contains(r#"set blackboard "v" "2"!"#), "{s}");
    let back = string::from_str(&s, &lib, &Origin::Code).unwrap();
    assert!(back.root().same_content(tree.root()));
}

/// `Delay` and `Sleep` run on the executor's clock: one tick is 200 ms of the world.
#[test]
fn delay_and_sleep_count_the_worlds_time() {
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="M"><Sequence>
      <Sleep msec="400"/><Delay delay_msec="200"><Script code="x := 7"/></Delay>
    </Sequence></BehaviorTree></root>"#;
    let (roots, entries) = run(xml, 5);
    use Status::{Running as R, Success as S};
    // Sleep: ticks 1-3 (0, 200, 400 ms); Delay: ticks 3-4; then the Sequence starts over.
    assert_eq!(roots, [R, R, R, S, R]);
    assert_eq!(entries, ["x=7"]);
    let lib = scripted_library();
    let bad = r#"<root BTCPP_format="4"><BehaviorTree ID="M"><Delay delay_msec="{d}"><C/></Delay></BehaviorTree></root>"#;
    let tree = import(bad, &lib, Format::Xml, &Origin::Code).unwrap().tree;
    let err = Executor::new(&tree, &lib).unwrap_err().to_string();
    assert!(
        err.contains("delay_msec=\"{d}\" of <Delay> is not a literal"),
        "{err}"
    );
}

//! Parameters bound to blackboard entries (BT.CPP's `target_object="{target}"`): read and
//! written in every format, read from the executor's blackboard at each tick and converted
//! to the parameter's type, refused with the port and the entry when they cannot be, and
//! never changed by the assistant.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::format::xml;
use bt_core::param_vector::variables;
use bt_core::prelude::*;
use bt_core::tick::Executor;

/// Records each leaf it is asked about, with the values it was given.
#[derive(Default)]
struct Recorder(Vec<String>);

impl World for Recorder {
    fn check(&mut self, _: NodeId, c: &Leaf) -> Result<bool, WorldError> {
        self.0.push(format!("check {:?}", c.params));
        Ok(false)
    }
    fn start(&mut self, _: NodeId, a: &Leaf) -> Result<ActionOutcome, WorldError> {
        self.0.push(format!("start {} {:?}", a.behavior, a.params));
        Ok(ActionOutcome::Success)
    }
}

fn study(text: &str, format: Format) -> BehaviorTree {
    import(text, &NodeLibrary::study(), format, &Origin::Code)
        .unwrap()
        .tree
}

fn xml_tree(body: &str) -> String {
    format!(r#"<root BTCPP_format="4"><BehaviorTree ID="M">{body}</BehaviorTree></root>"#)
}

#[test]
fn bound_ports_round_trip_through_every_format() {
    let lib = NodeLibrary::study();
    let t = study(
        &xml_tree(
            r#"<Sequence><Grasp target_object="{target}"/><MoveTo target_object="{=}" offset="{goal/offset}" angle="0"/></Sequence>"#,
        ),
        Format::Xml,
    );
    let text = export(&t, &lib, Format::StringForm);
    assert_eq!(
        text,
        "sm( grasp {target}! move to {target_object} {goal/offset} 0.0! )"
    );
    let xml = export(&t, &lib, Format::Xml);
    assert!(
        xml.contains(r#"<Grasp target_object="{target}"/>"#),
        "{xml}"
    );
    assert!(xml.contains(r#"offset="{goal/offset}""#), "{xml}");
    let json = export(&t, &lib, Format::Json);
    assert!(json.contains(r#""target_object": "target""#), "{json}");
    for format in [Format::Xml, Format::Json, Format::StringForm] {
        let back = import(&export(&t, &lib, format), &lib, format, &Origin::Code).unwrap();
        assert_eq!(back.tree, t, "{format:?}");
    }
}

#[test]
fn entries_are_read_each_tick_and_converted() {
    let lib = NodeLibrary::study();
    let t = study(
        r#"s( run_once( script "who := 'red cube'; where := '0.1;0.2'; turn := 1"! ) move to {who} {where} {turn}! )"#,
        Format::StringForm,
    );
    let mut exec = Executor::new(&t, &lib).unwrap();
    let mut world = Recorder::default();
    exec.tick(&mut world).unwrap();
    let last = world.0.last().unwrap();
    assert!(
        last.starts_with("start move to")
            && last.contains(r#""target_object": Object("red cube")"#)
            && last.contains("Vec2([0.1, 0.2])")
            && last.contains("Angle(1.0)"),
        "{:?}",
        world.0
    );
    // The next tick reads the entry again.
    exec.blackboard_mut().set("who", Value::Str("bowl".into()));
    exec.tick(&mut world).unwrap();
    assert!(
        world.0.last().unwrap().contains(r#"Object("bowl")"#),
        "{:?}",
        world.0
    );
}

#[test]
fn bad_entries_and_bindings_are_refused_by_name() {
    let lib = NodeLibrary::study();
    let tick_error = |text: &str, set: &[(&str, Value)]| {
        let t = study(text, Format::StringForm);
        let mut exec = Executor::new(&t, &lib).unwrap();
        for (k, v) in set {
            exec.blackboard_mut().set(k, v.clone());
        }
        exec.tick(&mut Recorder::default()).unwrap_err().to_string()
    };
    let e = tick_error("s( grasp {target}! )", &[]);
    assert!(
        e.contains(r#"port target_object="{target}": the blackboard has no entry "target""#),
        "{e}"
    );
    let e = tick_error(
        "s( move to \"bowl\" {where} 0.0! )",
        &[("where", Value::Str("1;x".into()))],
    );
    assert!(
        e.contains(r#"port offset="{where}""#) && e.contains("not a number"),
        "{e}"
    );
    let e = tick_error(
        "s( move to \"bowl\" {where} 0.0! )",
        &[("where", Value::Int(3))],
    );
    assert!(e.contains("the integer 3 is not a"), "{e}");
    let e = tick_error(
        "s( move to \"bowl\" (0.0, 0.0) {turn}! )",
        &[("turn", Value::Double(f64::NAN))],
    );
    assert!(e.contains(r#"port angle="{turn}""#), "{e}");
    // A binding to a parameter the behaviour lacks, or beside a value.
    let mut leaf = Leaf::action(
        "grasp",
        [("target_object", ParamValue::Object("bowl".into()))],
    );
    leaf.bindings.insert("target_object".into(), "t".into());
    let e = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf)]))
        .and_then(|t| Executor::new(&t, &lib).map(|_| ()))
        .unwrap_err()
        .to_string();
    assert!(
        e.contains(r#"parameter "target_object" has a value and is bound to {t}"#),
        "{e}"
    );
    let leaf = Leaf::action("grasp", []).bound("grip", "g");
    let t = BehaviorTree::new(Node::sequence(vec![Node::leaf(leaf)])).unwrap();
    let e = bt_core::validate::validate(&t, &lib)
        .unwrap_err()
        .to_string();
    assert!(e.contains(r#"has no parameter "grip" to bind"#), "{e}");
    let e = xml::from_str(
        &xml_tree(r#"<Grasp target_object="{not a key}"/>"#),
        &lib,
        &Origin::Code,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("is not a blackboard entry"), "{e}");
}

#[test]
fn the_assistant_never_changes_a_bound_leaf() {
    let lib = NodeLibrary::study();
    let mut t = study(
        // Below the root: leaves right under it are goals, which BO leaves alone anyway.
        r#"s( s( move to {who} (0.1, 0.2) 0.0! move to "bowl" (0.1, 0.2) 0.0! ) )"#,
        Format::StringForm,
    );
    let nodes: Vec<NodeId> = variables(&t, &lib).iter().map(|v| v.node).collect();
    assert!(
        !nodes.is_empty() && nodes.iter().all(|n| n.0 == 3),
        "{nodes:?}"
    );
    assert!(t.is_protected(NodeId(2)) && !t.is_protected(NodeId(3)));
    let e = t
        .set_param(&lib, NodeId(2), "angle", ParamValue::Angle(1.0))
        .unwrap_err();
    assert!(e.to_string().contains("locked"), "{e}");
}

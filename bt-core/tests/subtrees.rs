//! SubTrees: several `<BehaviorTree>`s in a file, `<SubTree ID>` inlined with its ports
//! (remapped entries, literals, `_autoremap`), each instance its own blackboard scope;
//! recursion and unknown IDs refused by name; every format keeps them. The expected
//! blackboards were measured by ticking the same XML in BT.CPP 4.8 (behaviortreepy 0.1.4);
//! `.ci/btcpp_check` compares hundreds of random trees with SubTrees the same way.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::format::{json, string, xml};
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;
use bt_core::tree::NodeKind;

const SCOPES: &str = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
  <BehaviorTree ID="Main"><Sequence><Script code="a := 1; b := 'x'"/>
    <SubTree ID="Sub" inner="{a}" lit="5"/>
    <SubTree ID="Auto" _autoremap="true"/>
    <SubTree ID="Sub" name="second" inner="{=}" lit="7"/>
  </Sequence></BehaviorTree>
  <BehaviorTree ID="Sub"><Sequence>
    <Script code="inner += 2; own := lit .. '!'; @g := own"/></Sequence></BehaviorTree>
  <BehaviorTree ID="Auto"><Script code="b := b .. 'y'; c := 3; _p := 1; inner := 10"/>
  </BehaviorTree>
</root>"#;

fn read(text: &str) -> BehaviorTree {
    import(text, &scripted_library(), Format::Xml, &Origin::Code)
        .unwrap()
        .tree
}

fn root_entries(exec: &Executor) -> Vec<String> {
    let bb = exec.blackboard();
    bb.entries()
        .filter(|(k, _)| !k.contains('#'))
        .map(|(k, v)| format!("{k}={v}"))
        .collect()
}

#[test]
fn each_instance_ticks_in_its_own_scope() {
    let tree = read(SCOPES);
    let subtrees: Vec<&str> = tree
        .root()
        .preorder()
        .into_iter()
        .filter_map(|n| match n.kind() {
            NodeKind::SubTree(t) => Some(t.id.as_str()),
            _ => None,
        })
        .collect();
    assert_eq!(subtrees, ["Sub", "Auto", "Sub"]);
    let mut exec = Executor::new(&tree, &scripted_library()).unwrap();
    let root = exec.tick(&mut ScriptedWorld::new()).unwrap().root;
    assert_eq!(root, Some(Status::Success));
    // BT.CPP's root blackboard after the same tick: a=3 b=xy c=3 g=7! inner=12.
    assert_eq!(
        root_entries(&exec),
        ["a=3", "b=xy", "c=3", "g=7!", "inner=12"]
    );
    // The instances' own entries are theirs, the private _p too.
    let bb = exec.blackboard();
    assert_eq!(bb.get("Sub#2/own").unwrap().to_string(), "5!");
    assert_eq!(bb.get("Sub#7/lit").unwrap().to_string(), "7");
    assert!(bb.get("Auto#5/_p").is_some());
    // A reset sets the literals again.
    exec.reset();
    assert_eq!(exec.blackboard().get("Sub#2/lit").unwrap().to_string(), "5");
}

#[test]
fn bad_subtrees_are_refused_by_name() {
    let recursive = r#"<root BTCPP_format="4" main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><SubTree ID="A"/></BehaviorTree>
      <BehaviorTree ID="A"><Sequence><C/><SubTree ID="B"/></Sequence></BehaviorTree>
      <BehaviorTree ID="B"><SubTree ID="A"/></BehaviorTree></root>"#;
    for (text, wanted) in [
        (recursive, "SubTree A is recursive: Main -> A -> B -> A"),
        (
            r#"<root BTCPP_format="4"><BehaviorTree ID="M"><SubTree ID="Nope"/></BehaviorTree></root>"#,
            "SubTree \"Nope\" names no <BehaviorTree> of the file (M)",
        ),
        (
            r#"<root BTCPP_format="4"><BehaviorTree ID="M"><SubTree ID="M"/></BehaviorTree></root>"#,
            "SubTree M is recursive: M -> M",
        ),
        (
            r#"<root BTCPP_format="4"><BehaviorTree ID="M"><SubTree ID="S" _autoremap="maybe"/></BehaviorTree><BehaviorTree ID="S"><C/></BehaviorTree></root>"#,
            "_autoremap=\"maybe\" on <SubTree> is not true or false",
        ),
        (
            r#"<root BTCPP_format="4"><BehaviorTree ID="M"><SubTree ID="S"><C/></SubTree></BehaviorTree><BehaviorTree ID="S"><C/></BehaviorTree></root>"#,
            "<SubTree> has child elements",
        ),
    ] {
        let err = import(text, &scripted_library(), Format::Xml, &Origin::Code)
            .unwrap_err()
            .to_string();
        assert!(err.contains(wanted), "{err}");
    }
}

#[test]
fn every_format_keeps_subtrees() {
    let lib = scripted_library();
    let tree = read(SCOPES);
    let out = xml::to_string(&tree, &lib, &Default::default());
    assert_eq!(out.matches("<BehaviorTree ID=").count(), 3, "{out}");
    // The main tree keeps its ID, in XML and JSON.
    assert_eq!(tree.id(), Some("Main"));
    assert!(out.contains(r#"main_tree_to_execute="Main""#), "{out}");
    let j = json::from_str(&json::to_string(&tree), &Origin::Code).unwrap();
    assert_eq!(j.id(), Some("Main"));
    assert!(
        out.contains(r#"<SubTree ID="Sub" name="second" inner="{=}" lit="7"/>"#),
        "{out}"
    );
    assert!(
        out.contains(r#"<SubTree ID="Auto" _autoremap="true"/>"#),
        "{out}"
    );
    assert_eq!(read(&out), tree);
    let s = string::to_string(&tree, &lib);
    assert!(
        s.contains(r#"subtree:Auto[_autoremap="true"]( script"#),
        "{s}"
    );
    let back = string::from_str(&s, &lib, &Origin::Code).unwrap();
    assert!(back.root().same_content(tree.root()));
    assert_eq!(
        json::from_str(&json::to_string(&tree), &Origin::Code).unwrap(),
        tree
    );
}

#[test]
fn an_edited_instance_is_written_as_a_tree_of_its_own() {
    let lib = scripted_library();
    let mut tree = read(SCOPES);
    // The second Sub's script changes: its tree is no longer the first one's.
    let second = tree.root().preorder()[8].id();
    tree.replace(second, Node::leaf(Leaf::script("inner := 0")))
        .unwrap();
    let out = xml::to_string(&tree, &lib, &Default::default());
    assert!(
        out.contains(r#"<SubTree ID="Sub_2" name="second""#),
        "{out}"
    );
    assert!(out.contains(r#"<BehaviorTree ID="Sub_2">"#), "{out}");
    // Read back, the instance is a Sub_2; the rest is the edited tree, and the export is
    // a fixed point.
    let again = read(&out);
    assert_eq!(xml::to_string(&again, &lib, &Default::default()), out);
    let text = string::to_string(&again, &lib);
    assert_eq!(
        text.replace("subtree:Sub_2", "subtree:Sub"),
        string::to_string(&tree, &lib)
    );
}

#[test]
fn v3_subtrees_read_as_v4() {
    let v3 = r#"<root main_tree_to_execute="Main">
      <BehaviorTree ID="Main"><Sequence>
        <SubTreePlus ID="S" __autoremap="true"/><SubTree ID="S" __shared_blackboard="true"/>
      </Sequence></BehaviorTree>
      <BehaviorTree ID="S"><Action ID="A"/></BehaviorTree></root>"#;
    let read = import(v3, &scripted_library(), Format::Xml, &Origin::Code).unwrap();
    let auto: Vec<bool> = read
        .tree
        .root()
        .preorder()
        .into_iter()
        .filter_map(|n| match n.kind() {
            NodeKind::SubTree(t) => Some(t.autoremap),
            _ => None,
        })
        .collect();
    assert_eq!(auto, [true, true]);
    let w = read.warnings.join("\n");
    for wanted in [
        "line 3: BT.CPP 3's <SubTreePlus> was read as v4's <SubTree>",
        "BT.CPP 3's __autoremap was read as v4's _autoremap",
        "BT.CPP 3's __shared_blackboard was read as v4's _autoremap",
    ] {
        assert!(w.contains(wanted), "{w}");
    }
}

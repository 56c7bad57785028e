//! Nodes of the user's robot: a BT.CPP file's own nodes inferred into a library (from its
//! `<TreeNodesModel>` or from their use), kept through every format, refused with
//! `--strict`'s plain import; and Nav2's controls and rate decorator ticked as
//! nav2_behavior_tree's sources tick them (the expected ticks below were worked out from
//! those sources by hand: behaviortreepy has no Nav2 nodes to measure against).

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::Value;
use bt_core::format::{Format, import_inferring, json, string, xml};
use bt_core::library::PortDirection;
use bt_core::prelude::*;
use bt_core::testing::{ScriptedWorld, scripted_library};
use bt_core::tick::Executor;
use bt_core::tree::{CustomCategory, NodeKind};

const NAV2_NODES: &str = r#"<root BTCPP_format="4"><BehaviorTree ID="T"><Sequence>
  <PipelineSequence><A/></PipelineSequence>
  <RecoveryNode number_of_retries="1"><A/><A/></RecoveryNode>
  <RoundRobin wrap_around="false"><A/><A/></RoundRobin>
  <RateController hz="1.0"><A/></RateController>
</Sequence></BehaviorTree></root>"#;

/// The scripted library with Nav2's four nodes.
fn library() -> NodeLibrary {
    let base = scripted_library();
    let found = base.infer(NAV2_NODES, &Origin::Code).unwrap();
    base.extended(&found.library).unwrap()
}

/// Ticks the string form `text` with leaf `id`s scripted, and compares each tick's
/// `ROOT [calls]` with `expected`.
fn check(text: &str, scripts: &[(u32, &[Status])], expected: &[&str]) {
    let lib = library();
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let mut exec = Executor::new(&tree, &lib).unwrap();
    let mut world = ScriptedWorld::new();
    for (id, s) in scripts {
        world = world.script(NodeId(*id), s);
    }
    let mut got = Vec::new();
    for _ in expected {
        let before = world.calls.len();
        let root = exec.tick(&mut world).unwrap().root.unwrap();
        let calls = world.calls_since(before);
        got.push(format!("{} [{}]", root.as_btcpp(), calls.join(", ")));
    }
    assert_eq!(got, expected, "{text}");
}

use Status::{Failure as F, Running as R, Success as S};

#[test]
fn pipeline_sequence_keeps_earlier_children_running() {
    // The first child is re-ticked each tick; once the pipeline reached its second child,
    // the first one running does not stop it.
    check(
        "@PipelineSequence( s( c? a! ) a! )",
        &[(3, &[S, R, R]), (4, &[R, R, R])],
        &[
            "RUNNING [check 2, start 3, start 4]",
            "RUNNING [check 2, start 3, resume 4]",
            "RUNNING [check 2, resume 3, resume 4]",
        ],
    );
    check(
        "@PipelineSequence( c? a! )",
        &[(1, &[S, S, F]), (2, &[R, R])],
        &[
            "RUNNING [check 1, start 2]",
            "RUNNING [check 1, resume 2]",
            "FAILURE [check 1, halt 2]",
        ],
    );
}

#[test]
fn recovery_node_runs_its_recovery_between_retries() {
    let one = r#"@RecoveryNode[number_of_retries="1"]( c? a! )"#;
    check(
        one,
        &[(1, &[F, S])],
        &["SUCCESS [check 1, start 2, check 1]"],
    );
    check(
        one,
        &[(1, &[F, F])],
        &["FAILURE [check 1, start 2, check 1]"],
    );
    check(
        one,
        &[(1, &[F, S]), (2, &[R, S])],
        &["RUNNING [check 1, start 2]", "SUCCESS [resume 2, check 1]"],
    );
    check(
        r#"@RecoveryNode[number_of_retries="0"]( c? a! )"#,
        &[(1, &[F])],
        &["FAILURE [check 1]"],
    );
    // A failing recovery fails the node.
    check(
        one,
        &[(1, &[F]), (2, &[F])],
        &["FAILURE [check 1, start 2]"],
    );
}

#[test]
fn round_robin_keeps_its_place() {
    // Success moves the place on; the next tick starts at the following child. Without
    // wrap_around, reaching the end of the list fails the node (as in Nav2's source).
    check(
        "@RoundRobin( c? c? c? )",
        &[(1, &[F, S]), (2, &[S]), (3, &[S])],
        &["SUCCESS [check 1, check 2]", "FAILURE [check 3]"],
    );
    check(
        r#"@RoundRobin[wrap_around="true"]( c? c? c? )"#,
        &[(1, &[F, S]), (2, &[S]), (3, &[F])],
        &["SUCCESS [check 1, check 2]", "SUCCESS [check 3, check 1]"],
    );
    check(
        r#"@RoundRobin[wrap_around="true"]( a! c? )"#,
        &[(1, &[R, F]), (2, &[F])],
        &["RUNNING [start 1]", "FAILURE [resume 1, check 2]"],
    );
}

#[test]
fn rate_controller_ticks_its_child_once_a_period() {
    // 2.5 Hz: a period of 0.4 s, two ticks of 200 ms; in between it is Running, which
    // the pipeline passes by once it reached its later child.
    check(
        r#"@PipelineSequence( @RateController[hz="2.5"]( c? ) a! )"#,
        &[(3, &[R; 4])],
        &[
            "RUNNING [check 2, start 3]",
            "RUNNING [resume 3]",
            "RUNNING [check 2, resume 3]",
            "RUNNING [resume 3]",
        ],
    );
    // A running child is ticked every tick.
    check(
        r#"@RateController[hz="0.1"]( a! )"#,
        &[(1, &[R, R, S])],
        // After the root completed it starts again and ticks its child at once, which
        // starts anew: BT.CPP's DecoratorNode resets a child that completed.
        &[
            "RUNNING [start 1]",
            "RUNNING [resume 1]",
            "SUCCESS [resume 1]",
            "SUCCESS [start 1]",
        ],
    );
}

#[test]
fn unknown_custom_nodes_are_kept_but_not_ticked() {
    let xml = r#"<root BTCPP_format="4"><BehaviorTree ID="T">
      <Control ID="MySelector" mode="fast"><C/><A/></Control></BehaviorTree></root>"#;
    let (read, libs) =
        import_inferring(xml, &scripted_library(), Format::Xml, &Origin::Code).unwrap();
    let spec = libs.inferred.custom_node("MySelector").unwrap();
    assert_eq!(spec.category, CustomCategory::Control);
    assert_eq!(spec.ports[0].name, "mode");
    let err = Executor::new(&read.tree, &libs.extended)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("#0 (MySelector)") && err.contains("cannot be ticked"),
        "{err}"
    );
    // The plain import refuses it by name.
    let err = import(xml, &scripted_library(), Format::Xml, &Origin::Code)
        .unwrap_err()
        .to_string();
    assert!(err.contains("unknown node <MySelector>"), "{err}");
}

#[test]
fn a_model_types_the_inferred_nodes() {
    let xml = r#"<root BTCPP_format="4">
      <BehaviorTree ID="T"><Sequence><Plan goal="{goal}" path="{path}"/>
        <Follow path="{path}" speed="0.5"/></Sequence></BehaviorTree>
      <TreeNodesModel>
        <Action ID="Plan"><input_port name="goal" type="geometry_msgs::msg::PoseStamped"/>
          <output_port name="path">The path found</output_port></Action>
        <Condition ID="Follow"><input_port name="path"/>
          <input_port name="speed" type="double" default="0.2"/></Condition>
      </TreeNodesModel></root>"#;
    let (read, libs) =
        import_inferring(xml, &NodeLibrary::study(), Format::Xml, &Origin::Code).unwrap();
    let plan = libs.inferred.get("Plan").unwrap();
    assert_eq!(plan.params[1].direction, PortDirection::Output);
    assert_eq!(plan.params[1].description, "The path found");
    let follow = libs.inferred.get("Follow").unwrap();
    assert_eq!(
        follow.kind,
        LeafKind::Condition,
        "the model's kind wins over the name"
    );
    assert_eq!(follow.param("speed").unwrap().ty.name(), "float");
    assert!(read.warnings.iter().all(|w| w.contains("<TreeNodesModel>")));
    // An output port's entry need not exist before the node runs; an input's must.
    let mut exec = Executor::new(&read.tree, &libs.extended).unwrap();
    let err = exec
        .tick(&mut ScriptedWorld::new())
        .unwrap_err()
        .to_string();
    assert!(err.contains("goal") && !err.contains("\"path\""), "{err}");
    // The world writes the output port; the next leaf reads it.
    exec.reset();
    exec.blackboard_mut()
        .set("goal", Value::Str("kitchen".into()));
    let plan = vec![("path".to_string(), Value::Str("p1".into()))];
    let mut world = ScriptedWorld::new().outputs(NodeId(1), plan);
    exec.tick(&mut world).unwrap();
    assert_eq!(
        exec.blackboard().get("path"),
        Some(&Value::Str("p1".into()))
    );
    // A value of the wrong type is refused naming the port.
    let bad = xml.replace("speed=\"0.5\"", "speed=\"fast\"");
    let err = import_inferring(&bad, &NodeLibrary::study(), Format::Xml, &Origin::Code)
        .unwrap_err()
        .to_string();
    assert!(err.contains("port speed=\"fast\" of <Follow>"), "{err}");
}

/// Every file of the corpus: imported with its nodes inferred; the XML export reads back
/// to the same tree (names, ports and attribute order kept) and exports the same text; the
/// string form and JSON keep the tree too; every inferred node is named in a warning.
#[test]
fn the_corpus_round_trips() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/nav2");
    let mut files: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "xml"))
        .collect();
    files.sort();
    assert!(files.len() >= 50, "{} files", files.len());
    let mut customs = 0;
    for path in &files {
        let text = std::fs::read_to_string(path).unwrap();
        let origin = Origin::File(path.display().to_string());
        let (read, libs) =
            import_inferring(&text, &NodeLibrary::study(), Format::Xml, &origin).unwrap();
        let lib = &libs.extended;
        let inferred = libs.inferred.behaviors().len() + libs.inferred.custom().len();
        let named = read
            .warnings
            .iter()
            .filter(|w| w.contains("is not in the node library"));
        assert_eq!(named.count(), inferred, "{}", path.display());
        let out = xml::to_string(&read.tree, lib, &xml::XmlOptions::default());
        let id = read.tree.id().unwrap();
        assert!(
            out.contains(&format!("<BehaviorTree ID=\"{id}\">")),
            "{out}"
        );
        assert!(text.contains(&format!("ID=\"{id}\"")), "{}", path.display());
        let again = import(&out, lib, Format::Xml, &origin).unwrap().tree;
        assert_eq!(again, read.tree, "{}", path.display());
        assert_eq!(xml::to_string(&again, lib, &Default::default()), out);
        // A v4 file's elements come out as written: names, attributes, their order.
        if text.contains("BTCPP_format=\"4\"") {
            assert_eq!(tree_tags(&out), tree_tags(&text), "{}", path.display());
        }
        // The export's own model is enough to read it back without the library.
        let (alone, _) =
            import_inferring(&out, &NodeLibrary::study(), Format::Xml, &origin).unwrap();
        assert_eq!(alone.tree, read.tree, "{}", path.display());
        let s = string::to_string(&read.tree, lib);
        let from_s = string::from_str(&s, lib, &origin).unwrap();
        assert!(from_s.root().same_content(read.tree.root()), "{s}");
        let j = json::from_str(&json::to_string(&read.tree), &origin).unwrap();
        assert_eq!(j, read.tree);
        customs += read
            .tree
            .root()
            .preorder()
            .into_iter()
            .filter(|n| matches!(n.kind(), NodeKind::Custom(_)))
            .count();
    }
    assert!(customs > 100, "Nav2 trees use Nav2's controls: {customs}");
}

/// The start tags of a file's `<BehaviorTree>`s, without comments, `/>` and spacing.
fn tree_tags(xml: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut inside = false;
    let mut rest = xml;
    while let Some(at) = rest.find('<') {
        rest = &rest[at..];
        if rest.starts_with("<!--") {
            rest = rest.find("-->").map_or("", |e| &rest[e + 3..]);
            continue;
        }
        let end = rest.find('>').unwrap_or(rest.len() - 1);
        let tag = rest[1..end].trim_end_matches('/').trim();
        let word = tag.split_whitespace().next().unwrap_or("");
        match word {
            "BehaviorTree" => inside = true,
            "/BehaviorTree" => inside = false,
            _ if inside && !word.starts_with('/') => {
                out.push(tag.split_whitespace().collect::<Vec<_>>().join(" "))
            }
            _ => {}
        }
        rest = &rest[end + 1..];
    }
    out
}

#[test]
fn the_string_form_of_custom_nodes_is_checked() {
    let lib = library();
    for (text, wanted) in [
        ("@Unknown( a! )", "unknown custom node @Unknown"),
        (
            "@RecoveryNode[number_of_retries=\"1\"( a! )",
            "is not a custom node",
        ),
        (
            "@RecoveryNode[number_of_retries=1]( a! a! )",
            "is not a custom node",
        ),
    ] {
        let err = string::from_str(text, &lib, &Origin::Code)
            .unwrap_err()
            .to_string();
        assert!(err.contains(wanted), "{text}: {err}");
    }
}

/// An edit of a library file.
type Edit<'a> = dyn Fn(&mut serde_json::Value) + 'a;

#[test]
fn a_library_refuses_custom_nodes_that_clash() {
    let found = scripted_library().infer(NAV2_NODES, &Origin::Code).unwrap();
    let file: serde_json::Value = serde_json::from_str(&found.library.to_json()).unwrap();
    let with = |edit: &Edit| {
        let mut f = file.clone();
        edit(&mut f);
        NodeLibrary::from_json_str(&f.to_string())
            .err()
            .map(|e| e.to_string())
            .unwrap_or_default()
    };
    let first = file["custom"][0].clone();
    let cases: [(&Edit<'_>, &str); 4] = [
        (
            &|f| f["custom"].as_array_mut().unwrap().push(first.clone()),
            r#"model ID "PipelineSequence" is used twice"#,
        ),
        (
            &|f| f["custom"][0]["model_id"] = "Sequence".into(),
            r#"custom node "Sequence" has the name of one of BT.CPP's own nodes"#,
        ),
        (
            &|f| f["custom"][0]["model_id"] = "LoopInt".into(),
            "one of BT.CPP's own nodes",
        ),
        (
            &|f| f["custom"][0]["model_id"] = "Pipe line".into(),
            "breaks BT.CPP's name rules",
        ),
    ];
    for (edit, message) in cases {
        let err = with(edit);
        assert!(err.contains(message), "{message}: {err}");
    }
    assert_eq!(with(&|_| {}), "");
}

//! Interchange formats: round trips over random trees, deterministic output, files as
//! BT.CPP and Groot2 save them, and errors with line and column for malformed input.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::format::xml;
use bt_core::prelude::*;
use bt_core::testing::random_tree;
use bt_core::tree::Hook;
use proptest::prelude::*;
use rand::SeedableRng;

const OBJECTS: &[&str] = &[
    "red cube",
    "yellow cube",
    "bowl",
    "a \"quoted\" <odd> & name",
];

fn tree_from_seed(seed: u64, size: usize) -> BehaviorTree {
    let mut rng = rand::rngs::SmallRng::seed_from_u64(seed);
    random_tree(&mut rng, &NodeLibrary::study(), OBJECTS, size)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    #[test]
    fn every_format_round_trips(seed in any::<u64>(), size in 1usize..40) {
        let lib = NodeLibrary::study();
        let tree = tree_from_seed(seed, size);
        for format in [Format::Json, Format::Xml, Format::StringForm] {
            let text = export(&tree, &lib, format);
            let back = import(&text, &lib, format, &Origin::Code).map(|i| i.tree);
            prop_assert_eq!(back.as_ref().ok(), Some(&tree), "{:?}:\n{}", format, text);
            // Same tree, same bytes.
            prop_assert_eq!(export(&tree, &lib, format), text);
        }
    }

    #[test]
    fn json_keeps_ids_locks_and_names_after_edits(seed in any::<u64>()) {
        let lib = NodeLibrary::study();
        // Under a Sequence, which takes any number of children (an IfThenElse root would not).
        let mut tree = BehaviorTree::new(Node::sequence(vec![tree_from_seed(seed, 12).root().clone()]))
            .expect("valid");
        let root = tree.root().id();
        let leaf = Node::leaf(Leaf::action("grasp", [("target_object", ParamValue::Object("bowl".into()))]));
        let id = tree.insert(root, 0, leaf.named("first")).expect("insert into root");
        tree.set_locked(id, true).expect("lock");
        let back = import(&export(&tree, &lib, Format::Json), &lib, Format::Json, &Origin::Code);
        prop_assert_eq!(back.ok().map(|i| i.tree), Some(tree));
    }
}

/// The three parsers never panic, whatever the input; they return a tree or an error.
mod fuzz {
    use super::*;

    fn parse_all(text: &str) {
        let lib = NodeLibrary::study();
        for format in [Format::Json, Format::Xml, Format::StringForm] {
            let _ = import(text, &lib, format, &Origin::Text("fuzz".into()));
        }
    }

    proptest! {
        #![proptest_config(ProptestConfig::with_cases(2000))]

        #[test]
        fn arbitrary_text(text in "\\PC{0,200}") {
            parse_all(&text);
        }

        #[test]
        fn mutated_valid_files(seed in any::<u64>(), cut in any::<prop::sample::Index>(), insert in "\\PC{0,6}", del in 0usize..8) {
            let lib = NodeLibrary::study();
            let tree = tree_from_seed(seed, 10);
            for format in [Format::Json, Format::Xml, Format::StringForm] {
                let text = export(&tree, &lib, format);
                let chars: Vec<char> = text.chars().collect();
                let at = cut.index(chars.len().max(1)).min(chars.len());
                let end = (at + del).min(chars.len());
                let mutated: String = chars[..at].iter().chain(insert.chars().collect::<Vec<_>>().iter()).chain(chars[end..].iter()).collect();
                parse_all(&mutated);
            }
        }
    }
}

#[track_caller]
fn check_error(format: Format, text: &str, line: usize, column: usize, needle: &str) {
    let lib = NodeLibrary::study();
    match import(text, &lib, format, &Origin::Text("input".into())) {
        Err(CoreError::Syntax {
            line: l,
            column: c,
            message,
            ..
        }) => {
            assert_eq!((l, c), (line, column), "position of {message:?}");
            assert!(
                message.contains(needle),
                "{message:?} should mention {needle:?}"
            );
        }
        other => panic!("expected a syntax error for {text:?}, got {other:?}"),
    }
}

#[test]
fn malformed_input_names_line_and_column() {
    use Format::*;
    // A mismatched end tag of 5,000 characters: the message quotes it, cut short (found by
    // the fuzz suite, seed 1).
    let long = format!(
        "<root BTCPP_format=\"4\"><BehaviorTree ID=\"t\"><Sequence></{}></BehaviorTree></root>",
        "x".repeat(5000)
    );
    let e = import(&long, &NodeLibrary::study(), Xml, &Origin::Code)
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("malformed XML") && e.len() < 500,
        "{} bytes: {e:.200}",
        e.len()
    );
    check_error(StringForm, "s( grasp \"red cube\"! ", 1, 1, "never closed");
    check_error(
        StringForm,
        "s(\n  fly \"red cube\"!\n)",
        2,
        3,
        "no action of the node library matches",
    );
    check_error(StringForm, "q( idle! )", 1, 1, "unknown node \"q(\"");
    check_error(StringForm, "s( idle! ) idle!", 1, 12, "after the root");
    check_error(
        StringForm,
        "s( grasp \"red cube\" )",
        1,
        4,
        "does not end with",
    );
    check_error(
        Xml,
        "<root BTCPP_format=\"4\">\n<BehaviorTree ID=\"t\">\n<Fly/>\n</BehaviorTree></root>",
        3,
        1,
        "unknown node <Fly>",
    );
    check_error(
        Xml,
        "<root BTCPP_format=\"4\"><BehaviorTree ID=\"t\">\n  <Grasp target_object=\"a\" speed=\"3\"/></BehaviorTree></root>",
        2,
        3,
        "unknown attribute speed",
    );
    check_error(
        Xml,
        "<root><BehaviorTree ID=\"t\"><Idle/></BehaviorTree>",
        1,
        1,
        "<root> is never closed",
    );
    check_error(
        Xml,
        "<root><BehaviorTree ID=\"t\">\n<Place target_object=\"a\" relative_object=\"b\" offset=\"0;x;0\" angle=\"0\"/></BehaviorTree></root>",
        2,
        1,
        "\"x\" is not a number",
    );
    check_error(
        Xml,
        "<root BTCPP_format=\"5\"/>",
        1,
        1,
        "BTCPP_format=\"5\" is not supported (expected \"4\" or \"3\")",
    );
    check_error(
        Json,
        "{\"version\": 1, \"root\": {\"id\": 0, \"colour\": 3}}",
        1,
        41,
        "at root",
    );
    check_error(
        Json,
        "{\"version\": 1, \"root\": {\"id\": 0, \"control\": \"sequence\", \"children\": [{\"id\": 1, \"leaf\": {\"behavior\": \"idle\", \"kind\": \"action\", \"extra\": 1}}]}}",
        1,
        133,
        "root.children[0].leaf",
    );
}

#[test]
fn invalid_trees_are_refused_with_node_id_and_value() {
    let lib = NodeLibrary::study();
    let cases = [
        (
            r#"s( place "red cube" at "yellow cube" (0.0, 0.0, 0.5) 0.0! )"#,
            "#1 (place)",
            "0.5 lies outside [0, 0.1]",
        ),
        (
            r#"s( grasp "red cube"! s( "red cube" at pos "red cube" (0.0, 0.0, 0.0) 0.0? ) )"#,
            "#3 (at pos)",
            "must differ",
        ),
        (
            r#"s( move to "bowl" (2.0, 0.0) 0.0! )"#,
            "#1 (move to)",
            "2 lies outside [-1, 1]",
        ),
    ];
    for (text, path, needle) in cases {
        match import(text, &lib, Format::StringForm, &Origin::Code) {
            Err(CoreError::Invalid { path: p, message }) => {
                assert_eq!(p, path, "{text}");
                assert!(
                    message.contains(needle),
                    "{message:?} should contain {needle:?}"
                );
            }
            other => panic!("{text}: expected a validation error, got {other:?}"),
        }
    }
    // NaN and infinities never pass (JSON cannot spell them; code can).
    let nan = Leaf::action(
        "place",
        [
            ("target_object", ParamValue::Object("red cube".into())),
            ("relative_object", ParamValue::Object("bowl".into())),
            ("offset", ParamValue::Vec3([0.0, f64::NAN, 0.0])),
            ("angle", ParamValue::Angle(f64::INFINITY)),
        ],
    );
    let tree = BehaviorTree::new(Node::sequence(vec![Node::leaf(nan)])).expect("structure is fine");
    let errors = bt_core::validate::validate_all(&tree, &lib);
    let text: Vec<String> = errors.iter().map(|e| e.to_string()).collect();
    assert!(
        text.iter()
            .any(|t| t.contains("NaN is not a finite number")),
        "{text:?}"
    );
    assert!(
        text.iter()
            .any(|t| t.contains("inf is not a finite number")),
        "{text:?}"
    );
    // Unknown behaviour, wrong type, decorator and control arity.
    let unknown = Leaf::action("fly", []);
    let wrong = Leaf::action("grasp", [("target_object", ParamValue::Angle(1.0))]);
    let tree = BehaviorTree::new(Node::sequence(vec![Node::leaf(unknown), Node::leaf(wrong)]))
        .expect("structure");
    let text: Vec<String> = bt_core::validate::validate_all(&tree, &lib)
        .iter()
        .map(|e| e.to_string())
        .collect();
    assert_eq!(
        text,
        [
            "node #1 (fly): unknown behaviour \"fly\"",
            "node #2 (grasp): parameter \"target_object\" = 1.0 should be a object"
        ]
    );
    let empty = BehaviorTree::new(Node::sequence(vec![]));
    assert_eq!(
        empty.map_err(|e| e.to_string()),
        Err("node #0 (s): control node has no children".to_string())
    );
    let mut two = Node::decorator(Decorator::Inverter, Node::leaf(Leaf::action("idle", [])));
    two = Node::sequence(vec![two]);
    let mut tree = BehaviorTree::new(two).expect("valid");
    let err = tree.insert(NodeId(1), 1, Node::leaf(Leaf::action("idle", [])));
    assert!(err.is_err_and(|e| {
        e.to_string()
            .contains("decorator has 2 children, needs exactly 1")
    }));
}

#[test]
fn groot2_files_import_to_the_same_tree() {
    let lib = NodeLibrary::study();
    let text = r#"s( f( "red cube" at pos "yellow cube" (0.0, 0.0, 0.06) 0.0? s( grasp "red cube"! move to "yellow cube" (-0.4, 0.0) 0.0! place "red cube" at "yellow cube" (0.0, 0.0, 0.06) 0.0! ) ) )"#;
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .expect("study example parses")
        .tree;
    // As Groot2 saves it: no main_tree_to_execute, `name` everywhere, attributes reordered,
    // the explicit <Action ID=...> form, comments.
    let groot = r#"<?xml version="1.0" encoding="UTF-8"?>
<root BTCPP_format="4">
  <!-- saved by Groot2 -->
  <BehaviorTree ID="MainTree">
    <ReactiveSequence name="ReactiveSequence">
      <ReactiveFallback name="ReactiveFallback">
        <AtPos angle="0" offset="0;0;0.06" relative_object="yellow cube" target_object="red cube" name="AtPos"/>
        <ReactiveSequence name="ReactiveSequence">
          <Action ID="Grasp" name="Grasp" target_object="red cube"/>
          <MoveTo name="MoveTo" angle="0.0" offset="-0.4;0" target_object="yellow cube"/>
          <Place target_object="red cube" relative_object="yellow cube" offset="0;0;0.06" angle="0" name="Place"/>
        </ReactiveSequence>
      </ReactiveFallback>
    </ReactiveSequence>
  </BehaviorTree>
  <TreeNodesModel><Action ID="Grasp"><input_port name="target_object" type="std::string">the object</input_port></Action></TreeNodesModel>
</root>"#;
    let imported =
        xml::from_str(groot, &lib, &Origin::Text("groot".into())).expect("Groot2 file loads");
    assert_eq!(strip_names(&imported.tree), tree);
    assert!(imported.warnings.is_empty());
    // Pre- and post-conditions are kept on their node; other reserved attributes are
    // reported, never silently dropped.
    let scripted = groot.replace(
        "name=\"Grasp\"",
        "name=\"Grasp\" _skipIf=\"done\" _description=\"picks\"",
    );
    let imported = xml::from_str(&scripted, &lib, &Origin::Code).expect("loads");
    let grasp = imported
        .tree
        .root()
        .preorder()
        .into_iter()
        .find(|n| n.name() == Some("Grasp"));
    let hooks: Vec<_> = grasp.expect("grasp").hooks().iter().collect();
    assert_eq!(hooks, [(&Hook::SkipIf, &"done".to_string())]);
    assert_eq!(imported.warnings.len(), 1);
    assert!(
        imported.warnings[0].contains("_description=\"picks\""),
        "{:?}",
        imported.warnings
    );
    // The format-agnostic import keeps them too (it used to drop them).
    let via_import = import(&scripted, &lib, Format::Xml, &Origin::Code).expect("loads");
    assert_eq!(via_import.warnings, imported.warnings);
    let from_string = import(
        &export(&tree, &lib, Format::StringForm),
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .expect("loads");
    assert!(from_string.warnings.is_empty());
}

fn strip_names(t: &BehaviorTree) -> BehaviorTree {
    let mut t = t.clone();
    for id in t
        .root()
        .preorder()
        .iter()
        .map(|n| n.id())
        .collect::<Vec<_>>()
    {
        t.set_name(id, None).expect("node exists");
    }
    t
}

#[test]
fn pictures_are_deterministic_and_escape_names() {
    let lib = NodeLibrary::study();
    let tree = tree_from_seed(3, 20);
    for format in [Format::Dot, Format::Svg] {
        assert_eq!(export(&tree, &lib, format), export(&tree, &lib, format));
    }
    let odd = import(
        r#"s( grasp "a \"quoted\" <odd> & name"! )"#,
        &lib,
        Format::StringForm,
        &Origin::Code,
    )
    .expect("parses")
    .tree;
    let svg = export(&odd, &lib, Format::Svg);
    assert!(svg.contains("&lt;odd&gt; &amp; name"), "{svg}");
    assert!(!svg.contains("<odd>"));
    let statuses = [Some(Status::Running), Some(Status::Failure)];
    let svg = bt_core::format::svg::to_string(&odd, &lib, Some(&statuses));
    assert!(svg.contains("stroke=\"#e0b000\"") && svg.contains("stroke=\"#d02c2c\""));
    let dot = bt_core::format::dot::to_string(&odd, &lib, Some(&statuses));
    assert!(
        dot.contains(r#"label="grasp \"a \\\"quoted\\\" <odd> & name\"!""#),
        "{dot}"
    );
}

/// The parsers refuse or warn alike and say where; messages quote at
/// most about 80 characters of a value.
#[test]
fn parsers_refuse_trailing_text_duplicates_and_includes() {
    let lib = NodeLibrary::study();
    let text = r#"s( f( grasped "red cube"? grasp "red cube"! ) )"#;
    let tree = import(text, &lib, Format::StringForm, &Origin::Code)
        .unwrap()
        .tree;
    let json = export(&tree, &lib, Format::Json);
    let xml = export(&tree, &lib, Format::Xml);
    let refused: Vec<(String, Format, &str)> = vec![
        (
            format!("{json} garbage"),
            Format::Json,
            "unexpected text after the JSON value",
        ),
        (
            json.replacen(
                r#""target_object""#,
                r#""target_object": {"object": "blue cube"}, "target_object""#,
                1,
            ),
            Format::Json,
            "\"target_object\" is given twice",
        ),
        (
            xml.replacen(
                "</root>",
                "<BehaviorTree ID=\"MainTree\"><AlwaysSuccess/></BehaviorTree></root>",
                1,
            ),
            Format::Xml,
            "a second <BehaviorTree> with ID \"MainTree\"",
        ),
        (
            xml.replacen(
                "<BehaviorTree",
                "<include path=\"other.xml\"/><BehaviorTree",
                1,
            ),
            Format::Xml,
            "<include> is not supported",
        ),
        (
            xml.replacen(
                "target_object=\"red cube\"",
                &format!(
                    "target_object=\"red cube\" bogus=\"{}\"",
                    "x".repeat(10_000_000)
                ),
                1,
            ),
            Format::Xml,
            "(10000000 characters)",
        ),
    ];
    for (input, format, needle) in refused {
        let e = import(&input, &lib, format, &Origin::Text("input".into()))
            .unwrap_err()
            .to_string();
        assert!(e.contains(needle), "{e} should mention {needle}");
        assert!(e.len() < 400, "a short message, got {} bytes", e.len());
    }
    // A byte-order mark is accepted by every reader.
    for (input, format) in [
        (&json, Format::Json),
        (&xml, Format::Xml),
        (&export(&tree, &lib, Format::StringForm), Format::StringForm),
    ] {
        let with_bom = format!("\u{feff}{input}");
        assert_eq!(
            import(&with_bom, &lib, format, &Origin::Code).unwrap().tree,
            tree.renumbered(),
            "{format:?}"
        );
    }
    // 1e308 is named as 1e308, not with 309 digits.
    let ty = ParamType::Float {
        lower: 0.0,
        upper: 1.0,
        step: 0.0,
        sigma: 0.1,
        default: 0.0,
    };
    let m = bt_core::validate::value_problem(&ty, &ParamValue::Float(1e308)).unwrap();
    assert_eq!(m, "1e308 lies outside [0, 1]");
}

/// BT.CPP 3 / Groot1 files read as their v4 equivalents, each conversion named; v4's own
/// files keep refusing v3's misspelt node.
#[test]
fn v3_files_read_as_v4_with_each_conversion_named() {
    let lib = NodeLibrary::study();
    let v3 = r#"<root main_tree_to_execute="Main">
  <BehaviorTree ID="Main">
    <SequenceStar>
      <RetryUntilSuccesful num_attempts="3">
        <Action ID="Grasp" target_object="red cube"/>
      </RetryUntilSuccesful>
      <Parallel success_threshold="1" failure_threshold="2">
        <Action ID="Grasp" target_object="blue cube"/>
        <Action ID="Grasp" target_object="red cube"/>
      </Parallel>
    </SequenceStar>
  </BehaviorTree>
</root>"#;
    let v4 = r#"<root BTCPP_format="4">
  <BehaviorTree ID="Main">
    <SequenceWithMemory>
      <RetryUntilSuccessful num_attempts="3">
        <Grasp target_object="red cube"/>
      </RetryUntilSuccessful>
      <Parallel success_count="1" failure_count="2">
        <Grasp target_object="blue cube"/>
        <Grasp target_object="red cube"/>
      </Parallel>
    </SequenceWithMemory>
  </BehaviorTree>
</root>"#;
    let old = xml::from_str(v3, &lib, &Origin::Text("v3.xml".into())).expect("a v3 file loads");
    let new = xml::from_str(v4, &lib, &Origin::Code).expect("its v4 form loads");
    assert_eq!(old.tree, new.tree);
    assert!(new.warnings.is_empty(), "{:?}", new.warnings);
    assert_eq!(
        old.warnings,
        [
            "line 3: BT.CPP 3's <SequenceStar> was read as v4's <SequenceWithMemory>",
            "line 4: BT.CPP 3's <RetryUntilSuccesful> was read as v4's <RetryUntilSuccessful>",
            "line 7: BT.CPP 3's Parallel success_threshold was read as v4's success_count",
            "line 7: BT.CPP 3's Parallel failure_threshold was read as v4's failure_count",
        ]
    );
    // Written back, it is v4 (what BT.CPP 4 and Groot2 load), and reads back unchanged.
    let written = export(&old.tree, &lib, Format::Xml);
    assert!(written.contains("BTCPP_format=\"4\"") && written.contains("<SequenceWithMemory"));
    assert!(
        !written.contains("Succesful") && !written.contains("threshold"),
        "{written}"
    );
    let back = xml::from_str(&written, &lib, &Origin::Code).expect("the v4 export loads");
    assert_eq!((back.tree, back.warnings.len()), (old.tree, 0));
    // The v3 spellings are v3's: a file that says it is v4 is held to v4's names.
    let misspelt = v4.replace("RetryUntilSuccessful", "RetryUntilSuccesful");
    let e = xml::from_str(&misspelt, &lib, &Origin::Code).unwrap_err();
    assert!(
        e.to_string().contains("unknown node <RetryUntilSuccesful>"),
        "{e}"
    );
}

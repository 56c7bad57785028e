//! BehaviorTree.CPP's scripting language: each case's outcome is what BT.CPP 4 (PyPI
//! `behaviortreepy` 0.1.4) gave for the same script, the blackboard printed as BT.CPP prints
//! it; `.ci/btcpp_check` compares random scripts against it as well.

#![allow(clippy::panic, clippy::unwrap_used, reason = "tests fail by panicking")]

use bt_core::blackboard::{Blackboard, Value};
use bt_core::script::{Script, ScriptEnums};

/// Runs `code` on an empty blackboard: `Ok` the entries as `key=value` in key order, `Err`
/// the message.
fn run(code: &str) -> Result<String, String> {
    let mut bb = Blackboard::new();
    let script = Script::parse(code).map_err(|e| format!("parse: {e}"))?;
    script.run(&mut bb).map_err(|e| format!("run: {e}"))?;
    let shown: Vec<String> = bb.entries().map(|(k, v)| format!("{k}={v}")).collect();
    Ok(shown.join(" "))
}

fn check(cases: &[(&str, &str)]) {
    for (code, expected) in cases {
        let got = run(code);
        match expected.strip_prefix("ERR ") {
            Some(needle) => {
                let message = got
                    .as_ref()
                    .err()
                    .unwrap_or_else(|| panic!("{code}: {got:?}"));
                assert!(
                    message.contains(needle),
                    "{code}: {message} lacks {needle:?}"
                );
            }
            None => assert_eq!(got.as_deref(), Ok(*expected), "{code}"),
        }
    }
}

#[test]
fn values_and_types_follow_btcpp() {
    check(&[
        ("a:=3; b:=a*2+1", "a=3 b=7.000000"),
        ("x := 2 == 3 ? 'x' : 'y'", "x=y"),
        ("d := 5/2", "d=2.500000"),
        ("e := 1 && 0", "e=0.000000"),
        ("g := 'ab' .. 3", "g=ab3"),
        ("h := 7; h += 1", "h=8"),
        ("i := 0x1F | 2", "i=31.000000"),
        ("a := 3; j := -a", "a=3 j=-3.000000"),
        ("k := true", "k=1"),
        ("m := '12'", "m=12"),
        ("n := 1 < 2 < 3", "n=1.000000"),
        ("x := 2.5; x = 3", "x=3.000000"),
        ("x := 'a' < 'b'", "x=1.000000"),
        ("x := '12' == 12", "x=1.000000"),
        ("x := !0", "x=1.000000"),
        ("x := !2.5", "x=0.000000"),
        ("x := 1/0", "x=inf"),
        ("x := -1/0", "x=-inf"),
        ("x := true ? 1 : 'a'", "x=1"),
        ("x := 'a'; x += 'b'", "x=ab"),
        ("x := 'a' + 'b'", "x=ab"),
        ("x := 'a' .. 'b' .. 1.5", "x=ab1.500000"),
        ("x := 1 + true", "x=2.000000"),
        ("x := 1 == 1.0000001", "x=1.000000"),
        ("x := 2 > 1 && 3 > 2 || 0", "x=1.000000"),
        ("x := 1.0", "x=1.000000"),
        ("x := 1e3", "x=1000.000000"),
        ("x := \"dq\"", "x=dq"),
        ("x := 9223372036854775807", "x=9223372036854775807"),
        ("x := ~5", "x=-6.000000"),
        ("x := ~2.5", "x=-3.000000"),
        ("x := 1 | 2 ^ 3 & 4", "x=3.000000"),
        ("x := 4 & 6 | 1", "x=5.000000"),
        ("x := 3 > 2 > 1", "x=1.000000"),
        ("x := 1 < 2 == 1", "x=0.000000"),
        ("x := 1 != 2 != 3", "x=1.000000"),
        ("x := (1 + 2) * 3", "x=9.000000"),
        ("x := 1 + 2 * 3 - 4 / 2", "x=5.000000"),
        ("x := 1; y := x == 1 ? 'one' : 'other'", "x=1 y=one"),
        ("x := 3; x = x * 2", "x=6"),
        ("x := true; x = false", "x=0"),
        ("x := 1; x := '12'", "x=12.000000"),
        ("x := 5; x = 2.0", "x=2"),
        ("x := 5; x = 'true'", "x=1.000000"),
        ("x := 1 ? 2 ? 3 : 4 : 5", "x=3"),
        ("x := (1 ? 2 : 3) ? 4 : 5", "x=4"),
        ("x := 0x1f + 0XA", "x=41.000000"),
        ("x := 1.5e+2", "x=150.000000"),
        ("x := 007", "x=7"),
        ("@x := 3", "x=3"),
        ("x := 3; y := @x", "x=3 y=3"),
        ("x := 'a' .. true", "x=a1"),
        ("x := --3", "x=3.000000"),
        ("x := 'ab' < 'b'", "x=1.000000"),
        ("x := 2.0 && 1", "x=1.000000"),
        ("x:=1;y:=x+1", "x=1 y=2.000000"),
        ("x := 5; x = '7'", "x=7.000000"),
        ("x := '12abc' == 12", "x=1.000000"),
        ("x := '12' ? 1 : 2", "x=1"),
        ("x := '0' ? 1 : 2", "x=2"),
        ("x := 0/0", "x=-nan"),
        ("x := ~(0/0)", "x=9223372036854775808.000000"),
    ]);
}

/// Where BT.CPP refuses, so do we (the messages are ours, naming the value and column).
#[test]
fn refusals_follow_btcpp() {
    check(&[
        ("x = 1", "ERR no entry \"x\""),
        (
            "x := 'abc'; x = 5",
            "ERR the integer 5 cannot be converted to the entry's type, string",
        ),
        ("x := 5; x = 'abc'", "ERR \"abc\" is not a number"),
        ("x := 5; x = 2.5", "ERR not an integer"),
        ("x := 'a'; x += 1", "ERR needs a number"),
        ("x := 1; x += 'b'", "ERR cannot be converted"),
        ("z := 3; z /= 2", "ERR not an integer"),
        ("x := 3 & 2.5", "ERR not integers"),
        ("x := 1 .. 2", "ERR needs a string"),
        ("x := y", "ERR no entry \"y\""),
        ("x := 5 % 2", "ERR column 8: unexpected character '%'"),
        ("x := .5", "ERR column 6"),
        ("x := 1 ? 2 : 3 ? 4 : 5", "ERR cannot be chained"),
        ("x := 99999999999999999999", "ERR out of range"),
        ("x := a.b", "ERR column 7"),
        ("x := 1;; y := 2", "ERR expected an operand"),
        ("x := 1;", "ERR found the end of the script"),
        ("   ", "ERR empty"),
        ("x := 'abc' == 5", "ERR not a number"),
        ("x := 'a' ? 1 : 2", "ERR not a number"),
        ("x := 'true' ? 1 : 2", "ERR not a number"),
        ("x := ~(1/0)", "ERR out of range"),
        ("x := 0 || 2", "ERR not true or false"),
        ("x := -'a'", "ERR cannot apply to a string"),
        ("x := 'a'; x -= 'b'", "ERR does not apply to strings"),
        ("x := 3 + 'a'", "ERR integer + string: not permitted"),
        ("x := 'a' == 'a' == 1", "ERR not a number"),
        ("x := 'open", "ERR not closed"),
        ("x := 1 +", "ERR expected an operand"),
    ]);
}

/// Where BT.CPP before 4.9 (the one in behaviortreepy 0.1.4) differs from 4.9 and later, we
/// follow 4.9: chains group from the left (it gave 11 for `10 - 2 - 3`), `&&` binds tighter
/// than `||` (it gave 0 for `1 || 0 && 0`), and arithmetic mixes with bitwise operators
/// (it refused `1 + 2 | 3`).
#[test]
fn where_btcpp_versions_differ_we_follow_4_9() {
    check(&[
        ("x := 10 - 2 - 3", "x=5.000000"),
        ("x := 8 / 2 / 2", "x=2.000000"),
        ("x := 2 - 3 + 4", "x=3.000000"),
        ("x := 1 || 0 && 0", "x=1.000000"),
        ("x := 1 + 2 | 3", "x=3.000000"),
    ]);
}

#[test]
fn a_failing_statement_keeps_what_the_earlier_ones_wrote() {
    let mut bb = Blackboard::new();
    let script = Script::parse("a := 1; b := a + 'x'; c := 3").unwrap();
    let e = script.run(&mut bb).unwrap_err();
    assert_eq!(e.column, 14, "{e}");
    assert_eq!(bb.entries().count(), 1);
    assert_eq!(bb.get("a"), Some(&Value::Int(1)));
}

#[test]
fn enums_read_as_numbers() {
    let enums: ScriptEnums = [("RED".to_string(), 1), ("BLUE".to_string(), 3)].into();
    let mut bb = Blackboard::new();
    let script =
        Script::parse("colour := BLUE; is_red := colour == RED; named := 'BLUE' == 3").unwrap();
    script.run_with(&mut bb, &enums).unwrap();
    let shown: Vec<String> = bb.entries().map(|(k, v)| format!("{k}={v}")).collect();
    assert_eq!(
        shown,
        ["colour=3.000000", "is_red=0.000000", "named=1.000000"]
    );
}

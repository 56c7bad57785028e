//! `param_vector::decode`: where a moved coordinate lands (rounded, snapped to a coarse grid,
//! or kept at the tree's own value).

use bt_core::param_vector::{Decoding, decode, encode, variables};
use bt_core::prelude::*;

/// The value variable `var` decodes to when the tree's point moves by `delta` there alone.
fn check(var: usize, delta: f64, expected: f64, why: &str) {
    let library = NodeLibrary::study();
    let text = r#"s( f( "red cube" in "bowl"? move to "bowl" (0.333, -0.4) -0.79! ) )"#;
    let tree = import(text, &library, Format::StringForm, &Origin::Code)
        .expect("the test tree")
        .tree;
    let vars = variables(&tree, &library);
    assert_eq!(vars.len(), 3, "offset x, offset y, angle");
    let mut x = encode(&tree, &vars);
    x[var] += delta;
    let how = Decoding {
        decimals: Some(2),
        snap_coarse: true,
    };
    let out = decode(&tree, &vars, &x, how, &library);
    let v = &vars[var];
    let got = v.lower + encode(&out, &vars)[var] * (v.upper - v.lower);
    assert!(
        (got - expected).abs() < 1e-9,
        "{why}: variable {var} moved by {delta} decodes to {got}, expected {expected}"
    );
    for other in (0..vars.len()).filter(|&i| i != var) {
        assert_eq!(
            encode(&out, &vars)[other],
            encode(&tree, &vars)[other],
            "{why}: variable {other} did not move"
        );
    }
}

#[test]
fn a_moved_value_rounds_snaps_or_keeps_the_trees_own() {
    // The angle's grid is 1.57 rad (coarse); the own -0.79 is off it. The offset's range is
    // [-1, 1] (the unit coordinate is half a metre per 0.5), rounded to 2 decimals; the own
    // 0.333 is off that grid.
    let cases: &[(usize, f64, f64, &str)] = &[
        (2, 0.01, -0.79, "a small move keeps the off-grid angle"),
        (2, 0.1, 0.0, "a larger move lands on the grid point nearest"),
        (2, -0.15, -1.57, "and so the other way"),
        (
            0,
            0.001,
            0.333,
            "a move smaller than the rounding keeps the own value",
        ),
        (0, 0.004, 0.34, "a move nearer a rounded value rounds"),
        (0, -0.05, 0.23, "a move of a tenth of a metre rounds"),
    ];
    for &(var, delta, expected, why) in cases {
        check(var, delta, expected, why);
    }
}

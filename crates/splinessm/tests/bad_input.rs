//! Every refused population file through the command line: exit code 1, one line
//! `error: ...` on stderr that names the shape (index and name) and the field, nothing on
//! stdout, and no output file.

mod common;

use common::{curve, points, splinessm, surface, write_text};
use serde_json::{json, Value};

/// A population file whose shape 1, named "b", is `shape` (after a good shape 0 "a" of the
/// same type).
fn second(shape: Value) -> String {
    let first = match shape["type"].as_str() {
        Some("surface") => surface("a"),
        Some("points") => points("a"),
        _ => curve("a"),
    };
    json!({ "shapes": [first, shape] }).to_string()
}

/// Shape 1 ("b") = a good shape of `kind` with `edit` applied.
fn edited(kind: fn(&str) -> Value, edit: impl FnOnce(&mut Value)) -> String {
    let mut shape = kind("b");
    edit(&mut shape);
    second(shape)
}

/// A curve shape 1 ("b") whose control point [1][0] is written as `token`.
fn with_token(token: &str) -> String {
    edited(curve, |c| c["control_points"][1][0] = json!("TOKEN")).replace("\"TOKEN\"", token)
}

/// A surface shape 1 ("b") with a bilinear-by-biquadratic reparam of these coefficients.
fn surface_reparam(coefficients: Value) -> String {
    edited(surface, |s| {
        s["reparam"] = json!({"degree": [1, 1], "knots": [[0, 0, 0.5, 1, 1], [0, 0, 1, 1]],
                              "coefficients": coefficients});
    })
}

/// `(case, file text, text that stderr must hold)`.
fn cases() -> Vec<(&'static str, String, String)> {
    let b = r#"shape 1 ("b"): field "#;
    let mut cases: Vec<(&'static str, String, String)> = vec![
        (
            "unparsable JSON",
            "{\"shapes\": [\n{\"type\": \"curve\", \"name\": \"a\"},\n{\"type\": \"curve\", \"name\": \"b\", \"knots\": [0, 0,, 1]}]}".into(),
            r#"shape 1 ("b"): field "knots": not valid JSON at line 3 column 47: expected value"#.into(),
        ),
        ("missing shapes", r#"{"shape": []}"#.into(), r#"unknown field "shape""#.into()),
        ("no shapes field", "{}".into(), r#"there is no field "shapes""#.into()),
        ("empty population", r#"{"shapes": []}"#.into(), "the population is empty".into()),
        (
            "missing knots",
            edited(curve, |c| drop(c.as_object_mut().unwrap().remove("knots"))),
            format!(r#"{b}"knots": missing"#),
        ),
        (
            "missing control points",
            edited(surface, |s| drop(s.as_object_mut().unwrap().remove("control_points"))),
            format!(r#"{b}"control_points": missing"#),
        ),
        (
            "missing points",
            edited(points, |p| drop(p.as_object_mut().unwrap().remove("points"))),
            format!(r#"{b}"points": missing"#),
        ),
        (
            "missing type",
            edited(curve, |c| drop(c.as_object_mut().unwrap().remove("type"))),
            format!(r#"{b}"type": missing"#),
        ),
        (
            "missing reparam coefficients",
            edited(curve, |c| c["reparam"] = json!({"degree": 1, "knots": [0, 0, 1, 1]})),
            format!(r#"{b}"reparam.coefficients": missing"#),
        ),
        (
            "unknown type",
            edited(curve, |c| c["type"] = json!("nurbs")),
            format!(r#"{b}"type": unknown shape type "nurbs""#),
        ),
        (
            "unknown field",
            edited(curve, |c| c["weights"] = json!([1, 1, 1, 1])),
            format!(r#"{b}"weights": unknown field"#),
        ),
        (
            "too few control points",
            edited(curve, |c| c["control_points"] = json!([[0, 0], [1, 1], [2, 0]])),
            format!(r#"{b}"knots": 7 knots do not fit 3 control points of degree 2"#),
        ),
        (
            "too many knots",
            edited(curve, |c| c["knots"] = json!([0, 0, 0, 0.25, 0.5, 1, 1, 1])),
            format!(r#"{b}"knots": 8 knots do not fit 4 control points of degree 2"#),
        ),
        (
            "surface v knots do not fit",
            edited(surface, |s| s["knots"][1] = json!([0, 0, 0, 0.5, 1, 1, 1])),
            format!(r#"{b}"knots[1]": 7 knots do not fit 3 control points of degree 2"#),
        ),
        (
            "decreasing knots",
            edited(curve, |c| c["knots"] = json!([0, 0, 0, 0.5, 0.25, 1, 1, 1])),
            format!(r#"{b}"knots": knots decrease at index 4: 0.5 is followed by 0.25"#),
        ),
        (
            "interior multiplicity",
            edited(curve, |c| {
                c["knots"] = json!([0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1]);
                c["control_points"] = json!([[0, 0], [1, 1], [2, 1], [3, 0], [4, 0], [5, 1]]);
            }),
            format!(r#"{b}"knots": knot 0.5 is repeated 3 times, more than 2 allowed"#),
        ),
        (
            "end multiplicity",
            edited(curve, |c| c["knots"] = json!([0, 0, 0, 0, 1, 1, 1])),
            format!(r#"{b}"knots": knot 0 is repeated 4 times, more than 3 allowed"#),
        ),
        (
            "degree 0",
            edited(curve, |c| c["degree"] = json!(0)),
            format!(r#"{b}"degree": degree must be a whole number of at least 1, got 0"#),
        ),
        (
            "negative degree",
            edited(curve, |c| c["degree"] = json!(-2)),
            format!(r#"{b}"degree": degree must be a whole number of at least 1, got -2"#),
        ),
        (
            "surface degree 0",
            edited(surface, |s| s["degree"] = json!([0, 2])),
            format!(r#"{b}"degree[0]": degree[0] must be a whole number of at least 1, got 0"#),
        ),
        (
            "ragged points",
            edited(points, |p| p["points"][2] = json!([1, 1, 1])),
            format!(r#"{b}"points": point 2 has 3 coordinates, but point 0 has 2"#),
        ),
        (
            "zero-dimension points",
            edited(points, |p| p["points"] = json!([[], []])),
            format!(r#"{b}"points": point 0 has no coordinates"#),
        ),
        (
            "ragged control points",
            edited(curve, |c| c["control_points"][3] = json!([3])),
            format!(r#"{b}"control_points": control point 3 has 1 coordinates, expected 2"#),
        ),
        (
            "ragged control net",
            edited(surface, |s| s["control_points"][1] = json!([[1, 0, 0]])),
            format!(r#"{b}"control_points": row 1 has 1 entries, but row 0 has 3"#),
        ),
        (
            "mixed types",
            json!({"shapes": [curve("a"), surface("b")]}).to_string(),
            r#"shape 1 ("b"): field "type": the shape is of type "surface", but shape 0 ("a") is of type "curve""#.into(),
        ),
        (
            "mixed dimensions",
            edited(curve, |c| c["control_points"] = json!([[0, 0, 1], [1, 2, 1], [2, 2, 1], [3, 0, 1]])),
            format!(r#"{b}"control_points": points of dimension 3, but shape 0 ("a") has dimension 2"#),
        ),
        (
            "grid does not fit",
            edited(points, |p| p["grid"] = json!([2, 3])),
            format!(r#"{b}"grid": grid 2 x 3 needs 6 points, but "points" has 4"#),
        ),
        (
            "reparam not increasing",
            edited(curve, |c| {
                c["reparam"] = json!({"degree": 1, "knots": [0, 0, 0.3, 0.6, 1, 1], "coefficients": [0, 0.6, 0.5, 1]});
            }),
            format!(r#"{b}"reparam.coefficients": coefficients must be strictly increasing (eq. 32)"#),
        ),
        (
            "reparam not onto [0, 1]",
            edited(curve, |c| {
                c["reparam"] = json!({"degree": 1, "knots": [0, 0, 0.5, 1, 1], "coefficients": [0, 0.5, 0.9]});
            }),
            format!(r#"{b}"reparam.coefficients": coefficients must start at 0 and end at 1"#),
        ),
        (
            "reparam knots decrease",
            edited(curve, |c| {
                c["reparam"] = json!({"degree": 1, "knots": [0, 0, 0.6, 0.4, 1, 1], "coefficients": [0, 0.3, 0.6, 1]});
            }),
            format!(r#"{b}"reparam.knots": knots decrease at index 3"#),
        ),
        (
            "surface reparam off the boundary",
            surface_reparam(json!([[[0, 0], [0, 1]], [[0.5, 0.2], [0.5, 1]], [[1, 0], [1, 1]]])),
            format!(r#"{b}"reparam.coefficients": boundary coefficient b[1][0] = (0.5, 0.2) must lie on its side"#),
        ),
        (
            "surface reparam folds over (det J < 0)",
            edited(surface, |s| {
                let mut c: Vec<Vec<[f64; 2]>> =
                    (0..3).map(|i| (0..3).map(|j| [i as f64 / 2.0, j as f64 / 2.0]).collect()).collect();
                c[1][1] = [1.9, 1.9];
                s["reparam"] = json!({"degree": [2, 2], "knots": [[0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1]],
                                      "coefficients": c});
            }),
            format!(r#"{b}"reparam.coefficients": the Jacobian determinant of R is not positive everywhere"#),
        ),
        (
            "shape is not an object",
            json!({"shapes": [curve("a"), [1, 2]]}).to_string(),
            "shape 1: must be a JSON object".into(),
        ),
    ];
    cases.push((
        "coordinate beyond the bound",
        with_token("-3e200"),
        format!(r#"{b}"control_points": control_points[1][0] is -3e200: coordinates must be at most 1e100 in magnitude"#),
    ));
    for token in ["NaN", "Infinity", "-Infinity", "1e999"] {
        cases.push((
            "non-finite number",
            with_token(token),
            format!(r#"{b}"control_points": {token} at control_points[1][0] (line 1 column "#),
        ));
    }
    cases
}

#[test]
fn every_bad_file_is_refused_with_shape_and_field() {
    let dir = tempfile::tempdir().unwrap();
    for (case, text, expected) in cases() {
        write_text(dir.path(), "bad.json", &text);
        for to_file in [true, false] {
            let mut cmd = splinessm(dir.path());
            cmd.args(["sample", "bad.json", "--count", "4"]);
            if to_file {
                cmd.args(["-o", "out.json"]);
            }
            let output = cmd.output().unwrap();
            let stderr = String::from_utf8_lossy(&output.stderr);
            assert_eq!(output.status.code(), Some(1), "{case}: {stderr}");
            assert!(output.stdout.is_empty(), "{case}: stdout not empty");
            assert!(stderr.starts_with("error: bad.json: "), "{case}: {stderr}");
            assert!(
                stderr.contains(&expected),
                "{case}:\n  {stderr}  lacks\n  {expected}"
            );
            assert_eq!(stderr.lines().count(), 1, "{case}: {stderr}");
            assert!(
                !dir.path().join("out.json").exists(),
                "{case}: output created"
            );
        }
    }
    // Nothing but the input is left: no temporary file either.
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1);
}

#[test]
fn not_utf8() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("bad.json"), b"{\"shapes\": [\xff]}").unwrap();
    splinessm(dir.path())
        .args(["sample", "bad.json", "-n", "3", "-o", "out.json"])
        .assert()
        .code(1)
        .stdout("")
        .stderr("error: bad.json: not UTF-8 text at line 1 column 13: JSON files must be UTF-8\n");
    assert!(!dir.path().join("out.json").exists());
}

//! Tests of reading and writing population files: every refused input with its message,
//! the `[0, 1]` mapping, and write -> read round trips.

use proptest::prelude::*;
use serde_json::{json, Value};
use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, KnotVector, SurfaceReparam};

use crate::*;

fn curve(name: &str) -> Value {
    json!({"type": "curve", "name": name, "degree": 2, "knots": [0, 0, 0, 0.5, 1, 1, 1],
           "control_points": [[0, 0], [1, 2], [2, 2], [3, 0]]})
}

fn surface(name: &str) -> Value {
    json!({"type": "surface", "name": name, "degree": [1, 2],
           "knots": [[0, 0, 1, 1], [0, 0, 0, 1, 1, 1]],
           "control_points": [[[0, 0, 0], [0, 1, 1], [0, 2, 0]], [[1, 0, 0], [1, 1, 2], [1, 2, 0]]]})
}

fn points(name: &str) -> Value {
    json!({"type": "points", "name": name, "points": [[0, 0], [1, 0], [1, 1], [0, 1]]})
}

fn file(shapes: &[Value]) -> String {
    json!({ "shapes": shapes }).to_string()
}

/// The message of the error that reading `text` gives.
fn error(text: &str) -> String {
    match parse_population(text) {
        Ok(p) => panic!("accepted: {p:?}"),
        Err(e) => e.to_string(),
    }
}

/// Population with shape 1 = `shape` after curve/surface/points shape 0 of the same type.
fn second(shape: Value) -> String {
    let first = match shape["type"].as_str() {
        Some("surface") => surface("first"),
        Some("points") => points("first"),
        _ => curve("first"),
    };
    file(&[first, shape])
}

#[test]
fn good_files_read() {
    let p = parse_population(&file(&[curve("a"), curve("b")])).unwrap();
    assert_eq!(
        (p.kind(), p.len(), p.dim(), p.name(1)),
        (ShapeKind::Curve, 2, 2, Some("b"))
    );
    let p = parse_population(&file(&[surface("s")])).unwrap();
    assert_eq!((p.kind(), p.len(), p.dim()), (ShapeKind::Surface, 1, 3));
    let p = parse_population(&file(&[points("p")])).unwrap();
    assert_eq!((p.kind(), p.dim()), (ShapeKind::Points, 2));
}

#[test]
fn the_briefs_example_message() {
    let mut shapes: Vec<Value> = (0..4).map(|i| curve(&format!("hand-0{}", i + 1))).collect();
    shapes[3]["knots"] = json!([0, 0, 0, 0.5, 0.25, 1, 1, 1]);
    shapes[3]["control_points"] = json!([[0, 0], [1, 2], [2, 2], [3, 0], [4, 0]]);
    assert_eq!(
        error(&file(&shapes)),
        r#"shape 3 ("hand-04"): field "knots": knots decrease at index 4: 0.5 is followed by 0.25"#
    );
}

#[test]
fn unparsable_json_reports_line_and_column() {
    let text = "{\"shapes\": [\n  {\"type\": \"curve\", \"name\": \"a\" \"degree\": 2}\n]}";
    assert_eq!(
        error(text),
        r#"shape 0 ("a"): not valid JSON at line 2 column 33: expected `,` or `}`"#
    );
    assert_eq!(
        error("{\"shapes\": [}"),
        "shape 0: not valid JSON at line 1 column 13: expected value"
    );
}

#[test]
fn missing_top_level_shapes() {
    let msg = error("{}");
    assert!(msg.contains("there is no field \"shapes\""), "{msg}");
    let msg = error("[1, 2]");
    assert!(
        msg.contains("must be a JSON object {\"shapes\": [...]}: found an array"),
        "{msg}"
    );
    let msg = error(r#"{"shapes": {}}"#);
    assert!(
        msg.contains("\"shapes\" must be an array, found an object"),
        "{msg}"
    );
    let msg = error(r#"{"shape": []}"#);
    assert!(msg.contains("unknown field \"shape\""), "{msg}");
}

#[test]
fn empty_population() {
    assert_eq!(
        error(r#"{"shapes": []}"#),
        "the population is empty: \"shapes\" has no entries"
    );
}

#[test]
fn missing_fields_name_shape_and_field() {
    let cases = [
        (
            "knots",
            curve("a"),
            r#"shape 1 ("a"): field "knots": missing (a curve needs "degree", "knots" and "control_points")"#,
        ),
        (
            "degree",
            curve("a"),
            r#"shape 1 ("a"): field "degree": missing"#,
        ),
        (
            "control_points",
            surface("s"),
            r#"shape 1 ("s"): field "control_points": missing (a surface needs"#,
        ),
        (
            "points",
            points("p"),
            r#"shape 1 ("p"): field "points": missing (a point set needs "points")"#,
        ),
        (
            "type",
            curve("t"),
            r#"shape 1 ("t"): field "type": missing (every shape needs "type""#,
        ),
    ];
    for (field, mut shape, expected) in cases {
        shape.as_object_mut().unwrap().remove(field);
        let msg = error(&second(shape));
        assert!(msg.starts_with(expected), "{msg}");
    }
    let mut c = curve("r");
    c["reparam"] = json!({"degree": 1, "knots": [0, 0, 1, 1]});
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("r"): field "reparam.coefficients": missing (a reparam needs "degree", "knots" and "coefficients")"#
    );
}

#[test]
fn unknown_fields_and_types() {
    let mut c = curve("a");
    c["type"] = json!("spline");
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("a"): field "type": unknown shape type "spline" (expected "curve", "surface" or "points")"#
    );
    let mut c = curve("a");
    c["weights"] = json!([1, 1, 1, 1]);
    let msg = error(&second(c));
    assert!(
        msg.starts_with(r#"shape 1 ("a"): field "weights": unknown field (a curve has "type""#),
        "{msg}"
    );
    let msg = error(&file(&[json!([1, 2])]));
    assert_eq!(
        msg,
        "shape 0: must be a JSON object with a \"type\", found an array of 2 entries"
    );
    let mut c = curve("a");
    c["name"] = json!(7);
    assert_eq!(
        error(&file(&[c])),
        r#"shape 0: field "name": name must be a string, found a number (7)"#
    );
}

#[test]
fn wrong_json_types_name_the_element() {
    let mut c = curve("a");
    c["control_points"] = json!([[0, 0], [1, "2"], [2, 2], [3, 0]]);
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("a"): field "control_points": control_points[1][1] must be a number, found a string ("2")"#
    );
    let mut s = surface("s");
    s["knots"] = json!([0, 0, 1, 1]);
    let msg = error(&second(s));
    assert!(
        msg.starts_with(r#"shape 1 ("s"): field "knots": knots must be an array of two entries"#),
        "{msg}"
    );
}

#[test]
fn wrong_counts() {
    let mut c = curve("a");
    c["control_points"] = json!([[0, 0], [1, 2], [2, 2]]);
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("a"): field "knots": 7 knots do not fit 3 control points of degree 2: expected 6 knots (control points + degree + 1)"#
    );
    let mut s = surface("s");
    s["knots"][1] = json!([0, 0, 0, 0.5, 1, 1, 1]);
    let msg = error(&second(s));
    assert!(
        msg.starts_with(r#"shape 1 ("s"): field "knots[1]": 7 knots do not fit 3 control points"#),
        "{msg}"
    );
    let mut s = surface("s");
    s["control_points"][1] = json!([[1, 0, 0], [1, 1, 2]]);
    assert_eq!(
        error(&second(s)),
        r#"shape 1 ("s"): field "control_points": row 1 has 2 entries, but row 0 has 3: the net must be rectangular"#
    );
    let mut s = surface("s");
    s["control_points"][1][2] = json!([1, 2]);
    assert_eq!(
        error(&second(s)),
        r#"shape 1 ("s"): field "control_points": control point [1][2] has 2 coordinates, but control point [0][0] has 3"#
    );
    let mut c = curve("a");
    c["control_points"] = json!([[0, 0], [1, 2, 3], [2, 2], [3, 0]]);
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("a"): field "control_points": control point 1 has 3 coordinates, expected 2"#
    );
}

#[test]
fn non_finite_numbers_name_shape_and_field() {
    for token in ["NaN", "Infinity", "-Infinity", "1e999"] {
        let mut c = curve("bad");
        c["control_points"][2][1] = json!("HERE");
        let text = second(c).replace("\"HERE\"", token);
        let msg = error(&text);
        let expected = format!(
            r#"shape 1 ("bad"): field "control_points": {token} at control_points[2][1] (line 1 column "#
        );
        assert!(msg.starts_with(&expected), "{msg}");
        assert!(msg.ends_with("is not a finite number (NaN and Infinity are not JSON numbers)"));
    }
    // The name may come after the bad number.
    let text = r#"{"shapes": [{"type": "curve", "knots": [0, 0, NaN, 1, 1], "name": "late"}]}"#;
    assert!(error(text).starts_with(r#"shape 0 ("late"): field "knots": NaN at knots[2]"#));
    let text = r#"{"shapes": [{"type": "curve", "reparam": {"coefficients": [0, Infinity]}}]}"#;
    assert!(
        error(text).starts_with(r#"shape 0: field "reparam": Infinity at reparam.coefficients[1]"#)
    );
}

#[test]
fn decreasing_knots_and_multiplicity() {
    let mut c = curve("a");
    c["knots"] = json!([0, 0, 0, 0.5, 0.5, 0.5, 1, 1, 1]);
    c["control_points"] = json!([[0, 0], [1, 2], [2, 2], [3, 0], [4, 0], [5, 0]]);
    assert_eq!(
        error(&second(c)),
        r#"shape 1 ("a"): field "knots": knot 0.5 is repeated 3 times, more than 2 allowed for an interior (degree) knot"#
    );
    let mut c = curve("a");
    c["knots"] = json!([0, 0, 0, 0, 1, 1, 1]);
    let msg = error(&second(c));
    assert!(
        msg.starts_with(r#"shape 1 ("a"): field "knots": knot 0 is repeated 4 times"#),
        "{msg}"
    );
    let mut c = curve("a");
    c["knots"] = json!([0, 0, 0.2, 0.5, 1, 1, 1]);
    let msg = error(&second(c));
    assert!(
        msg.starts_with(r#"shape 1 ("a"): field "knots": knots are not clamped"#),
        "{msg}"
    );
}

#[test]
fn degree_zero_negative_or_too_high() {
    for (degree, shown) in [(json!(0), "0"), (json!(-1), "-1"), (json!(1.5), "1.5")] {
        let mut c = curve("a");
        c["degree"] = degree;
        assert_eq!(
            error(&second(c)),
            format!(
                r#"shape 1 ("a"): field "degree": degree must be a whole number of at least 1, got {shown}"#
            )
        );
    }
    let mut s = surface("s");
    s["degree"] = json!([1, 0]);
    let msg = error(&second(s));
    assert!(
        msg.starts_with(r#"shape 1 ("s"): field "degree[1]": degree[1] must be a whole"#),
        "{msg}"
    );
    let mut c = curve("a");
    c["degree"] = json!(u64::MAX);
    let msg = error(&second(c));
    assert!(
        msg.starts_with(
            r#"shape 1 ("a"): field "knots": 7 knots are too few for degree 18446744073709551615"#
        ),
        "{msg}"
    );
    let mut c = curve("a");
    c["degree"] = json!(3);
    let msg = error(&second(c));
    assert!(
        msg.starts_with(r#"shape 1 ("a"): field "knots": 7 knots are too few for degree 3"#),
        "{msg}"
    );
}

#[test]
fn ragged_and_zero_dimension_points() {
    let mut p = points("p");
    p["points"] = json!([[0, 0], [1, 0], [1, 1, 1]]);
    assert_eq!(
        error(&second(p)),
        r#"shape 1 ("p"): field "points": point 2 has 3 coordinates, but point 0 has 2"#
    );
    let mut p = points("p");
    p["points"] = json!([[], []]);
    assert_eq!(
        error(&file(&[p])),
        r#"shape 0 ("p"): field "points": point 0 has no coordinates: points need dimension 1 or more"#
    );
    let mut p = points("p");
    p["points"] = json!([]);
    assert_eq!(
        error(&file(&[p])),
        r#"shape 0 ("p"): field "points": no points: a shape needs at least one"#
    );
    let mut c = curve("c");
    c["control_points"] = json!([[], [], [], []]);
    let msg = error(&file(&[c]));
    assert!(
        msg.starts_with(r#"shape 0 ("c"): field "control_points": control points: "#),
        "{msg}"
    );
}

#[test]
fn mixed_types_and_dimensions() {
    let shapes = [curve("a"), curve("b"), surface("c"), points("d")];
    assert_eq!(
        error(&file(&shapes)),
        r#"shape 2 ("c"): field "type": the shape is of type "surface", but shape 0 ("a") is of type "curve": a population holds shapes of one type"#
    );
    let mut c = curve("b");
    c["control_points"] = json!([[0, 0, 0], [1, 2, 0], [2, 2, 0], [3, 0, 0]]);
    assert_eq!(
        error(&file(&[curve("a"), c])),
        r#"shape 1 ("b"): field "control_points": points of dimension 3, but shape 0 ("a") has dimension 2: a population holds shapes of one dimension"#
    );
    let mut p = points("q");
    p["points"] = json!([[0], [1]]);
    let msg = error(&file(&[points("p"), p]));
    assert!(
        msg.starts_with(
            r#"shape 1 ("q"): field "points": points of dimension 1, but shape 0 ("p")"#
        ),
        "{msg}"
    );
}

#[test]
fn grid_must_match_the_points() {
    let mut p = points("p");
    p["grid"] = json!([3, 2]);
    assert_eq!(
        error(&second(p)),
        r#"shape 1 ("p"): field "grid": grid 3 x 2 needs 6 points, but "points" has 4"#
    );
    let mut p = points("p");
    p["grid"] = json!([2, -2]);
    let msg = error(&second(p));
    assert!(
        msg.starts_with(r#"shape 1 ("p"): field "grid[1]": grid[1] must be a whole number"#),
        "{msg}"
    );
    let mut p = points("p");
    p["grid"] = json!([2, 2]);
    let population = parse_population(&file(&[p])).unwrap();
    let Population::Points(s) = population else {
        panic!()
    };
    assert_eq!(s[0].grid, Some((2, 2)));
}

#[test]
fn curve_reparam_must_be_increasing_and_onto() {
    let with = |coefficients: Value| {
        let mut c = curve("r");
        c["reparam"] =
            json!({"degree": 2, "knots": [0, 0, 0, 1, 1, 1], "coefficients": coefficients});
        error(&second(c))
    };
    assert_eq!(
        with(json!([0, 0.7, 0.6])),
        r#"shape 1 ("r"): field "reparam.coefficients": coefficients must start at 0 and end at 1 so that R maps [0, 1] onto [0, 1]; got b_0 = 0, b_n = 0.6"#
    );
    assert_eq!(
        with(json!([0, 0, 1])),
        r#"shape 1 ("r"): field "reparam.coefficients": coefficients must be strictly increasing (eq. 32): b_0 = 0 is followed by b_1 = 0"#
    );
    let msg = with(json!([0, 0.5, 0.7, 1]));
    assert!(
        msg.starts_with(
            r#"shape 1 ("r"): field "reparam.knots": 6 knots do not fit 4 control points"#
        ),
        "{msg}"
    );
    let mut c = curve("r");
    c["reparam"] =
        json!({"degree": 1, "knots": [0, 0, 0.5, 0.4, 1, 1], "coefficients": [0, 0.2, 0.6, 1]});
    let msg = error(&second(c));
    assert!(
        msg.starts_with(r#"shape 1 ("r"): field "reparam.knots": knots decrease at index 3"#),
        "{msg}"
    );
}

#[test]
fn surface_reparam_boundary_and_jacobian() {
    let with = |coefficients: Value| {
        let mut s = surface("r");
        s["reparam"] = json!({"degree": [1, 1], "knots": [[0, 0, 0.5, 1, 1], [0, 0, 1, 1]],
                              "coefficients": coefficients});
        error(&second(s))
    };
    let msg = with(json!([
        [[0, 0], [0, 1]],
        [[0.5, 0.1], [0.5, 1]],
        [[1, 0], [1, 1]]
    ]));
    assert!(
        msg.starts_with(r#"shape 1 ("r"): field "reparam.coefficients": boundary coefficient b[1][0] = (0.5, 0.1) must lie on its side"#),
        "{msg}"
    );
    let msg = with(json!([
        [[0, 0], [0, 1]],
        [[0.5, 0], [1.5, 1]],
        [[1, 0], [1, 1]]
    ]));
    assert_eq!(
        msg,
        r#"shape 1 ("r"): field "reparam.coefficients": boundary coefficient b[2][1] = (1, 1) must lie on its side of the unit square (bu must strictly increase along a v = 0 or v = 1 side)"#
    );
    let msg = with(json!([
        [[0, 0], [0, 1]],
        [[0.5, 0], [0.5, 1]],
        [[1, 0], [1, 1], [1, 1]]
    ]));
    assert_eq!(
        msg,
        r#"shape 1 ("r"): field "reparam.coefficients": row 2 has 3 entries, but row 0 has 2: the net must be rectangular"#
    );
    let msg = with(json!([
        [[0, 0], [0, 1]],
        [[0.5, 0], [0.5]],
        [[1, 0], [1, 1]]
    ]));
    assert!(
        msg.contains("reparam.coefficients[1][1] must be a pair [bu, bv], found 1 numbers"),
        "{msg}"
    );
}

#[test]
fn surface_reparam_with_negative_jacobian_is_refused() {
    // Interior coefficient of a biquadratic map dragged across the square's diagonal.
    let mut s = surface("fold");
    let mut c: Vec<Vec<[f64; 2]>> = (0..3)
        .map(|i| (0..3).map(|j| [i as f64 / 2.0, j as f64 / 2.0]).collect())
        .collect();
    c[1][1] = [1.9, 1.9];
    s["reparam"] = json!({"degree": [2, 2], "knots": [[0, 0, 0, 1, 1, 1], [0, 0, 0, 1, 1, 1]],
                          "coefficients": c});
    let msg = error(&second(s));
    assert!(
        msg.starts_with(r#"shape 1 ("fold"): field "reparam.coefficients": the Jacobian determinant of R is not positive everywhere (eq. 34)"#),
        "{msg}"
    );
}

#[test]
fn knots_are_mapped_onto_the_unit_interval() {
    let mut c = curve("a");
    c["knots"] = json!([2, 2, 2, 3, 4, 4, 4]);
    let population = parse_population(&file(&[c])).unwrap();
    let Population::Curves(shapes) = &population else {
        panic!()
    };
    assert_eq!(
        shapes[0].curve.knots().knots(),
        &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]
    );
    // The geometry is that of the [0, 1] original.
    let original = parse_population(&file(&[curve("a")])).unwrap();
    assert_eq!(population, original);
    let written = write_population(&population).unwrap();
    assert!(
        written.contains(r#""knots":[0.0,0.0,0.0,0.5,1.0,1.0,1.0]"#),
        "{written}"
    );
}

#[test]
fn knots_broken_by_the_mapping_are_refused_not_repaired() {
    // b - a overflows to infinity: every interior knot would land on 0.
    let mut c = curve("huge");
    c["degree"] = json!(1);
    c["knots"] = json!([-1e308, -1e308, 0, 1e308, 1e308]);
    c["control_points"] = json!([[0, 0], [1, 1], [2, 0]]);
    let msg = error(&file(&[c]));
    assert!(
        msg.starts_with(r#"shape 0 ("huge"): field "knots": mapping the knots from ["#),
        "{msg}"
    );
    assert!(msg.ends_with("onto [0, 1] breaks them: knot 0 is repeated 3 times, more than 2 allowed for an end (degree + 1) knot"), "{msg}");
}

#[test]
fn in_memory_populations_are_validated_before_writing() {
    assert!(matches!(
        write_population(&Population::Curves(vec![])),
        Err(PopulationError::Empty)
    ));
    let knots = KnotVector::try_new(1, vec![0.0, 0.0, 2.0, 2.0]).unwrap();
    let line = BSplineCurve::try_new(knots, &[vec![0.0, 0.0], vec![1.0, 1.0]]).unwrap();
    let raw = Population::Curves(vec![CurveShape {
        name: None,
        curve: line.clone(),
        reparam: None,
    }]);
    assert_eq!(
        write_population(&raw).unwrap_err().to_string(),
        r#"shape 0: field "knots": knots span [0, 2], not [0, 1] (map them with splinessm_io::unit_knots)"#
    );
    let mapped = CurveShape::new(None, line, None).unwrap();
    assert_eq!(mapped.point(0.5), vec![0.5, 0.5]);
    let bad = Population::Points(vec![PointShape {
        name: Some("n".into()),
        points: vec![vec![0.0, f64::NAN]],
        grid: None,
    }]);
    assert_eq!(
        write_population(&bad).unwrap_err().to_string(),
        r#"shape 0 ("n"): field "points": points[0][1] is not a finite number (NaN)"#
    );
}

#[test]
fn round_trip_with_reparameterizations_and_grids() {
    let mut c = curve("with R");
    c["reparam"] =
        json!({"degree": 2, "knots": [0, 0, 0, 0.3, 1, 1, 1], "coefficients": [0, 0.1, 0.75, 1]});
    let text = file(&[c, curve("plain")]);
    let population = parse_population(&text).unwrap();
    assert_eq!(
        parse_population(&write_population(&population).unwrap()).unwrap(),
        population
    );

    let mut s = surface("with R");
    let reparam = SurfaceReparam::identity((2, 1), (4, 3)).unwrap();
    s["reparam"] = json!({"degree": [2, 1],
        "knots": [reparam.knots_u().knots(), reparam.knots_v().knots()],
        "coefficients": reparam.coefficients()});
    let population = parse_population(&file(&[s, surface("plain")])).unwrap();
    let Population::Surfaces(shapes) = &population else {
        panic!()
    };
    assert_eq!(shapes[0].reparam.as_ref(), Some(&reparam));
    assert_eq!(
        parse_population(&write_population(&population).unwrap()).unwrap(),
        population
    );

    let mut p = points("grid");
    p["grid"] = json!([2, 2]);
    let population = parse_population(&file(&[p, points("free")])).unwrap();
    assert_eq!(
        parse_population(&write_population(&population).unwrap()).unwrap(),
        population
    );
}

#[test]
fn writer_output_layout() {
    let population = parse_population(&file(&[points("a"), points("b")])).unwrap();
    let text = write_population(&population).unwrap();
    assert_eq!(
        text,
        "{\"shapes\": [\n  {\"type\":\"points\",\"name\":\"a\",\"points\":[[0.0,0.0],[1.0,0.0],[1.0,1.0],[0.0,1.0]]},\n  {\"type\":\"points\",\"name\":\"b\",\"points\":[[0.0,0.0],[1.0,0.0],[1.0,1.0],[0.0,1.0]]}\n]}\n"
    );
}

#[test]
fn not_utf8_and_missing_file() {
    let dir = std::env::temp_dir().join(format!("splinessm-io-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("latin1.json");
    std::fs::write(&path, b"{\"shapes\": [\n {\"name\": \"\xe9\"}]}").unwrap();
    assert_eq!(
        read_population(&path).unwrap_err().to_string(),
        "not UTF-8 text at line 2 column 12: JSON files must be UTF-8"
    );
    let missing = dir.join("missing.json");
    let msg = read_population(&missing).unwrap_err().to_string();
    assert!(
        msg.starts_with(&format!("cannot read {}: ", missing.display())),
        "{msg}"
    );
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn example_files_in_the_docs_read() {
    let docs = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../docs/examples");
    for name in ["curves.json", "surface.json"] {
        let population = read_population(docs.join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(population.validate().is_ok());
    }
}

/// Curves with random knots on a random range and random control points.
fn random_curve() -> impl Strategy<Value = (f64, f64, Vec<f64>, Vec<Vec<f64>>)> {
    (1usize..4, 0usize..5, -1e3..1e3f64, 1e-3..1e3f64).prop_flat_map(|(p, n_inner, a, len)| {
        (
            Just(a),
            Just(a + len),
            proptest::collection::vec(0.0..1.0f64, n_inner).prop_map(move |mut x| {
                x.sort_by(f64::total_cmp);
                let mut k = vec![0.0; p + 1];
                k.extend(x.into_iter().map(|t| t.clamp(1e-6, 1.0 - 1e-6)));
                k.extend(std::iter::repeat_n(1.0, p + 1));
                k
            }),
            proptest::collection::vec(proptest::collection::vec(-1e6..1e6f64, 3), p + 1 + n_inner),
        )
    })
}

proptest! {
    #[test]
    fn write_then_read_is_the_identity((a, b, unit, control) in random_curve()) {
        // unit has 2 (p + 1) + n_inner knots, control p + 1 + n_inner points.
        let degree = unit.len() - control.len() - 1;
        let knots: Vec<f64> = unit.iter().map(|t| a + t * (b - a)).collect();
        let shape = json!({"type": "curve", "degree": degree, "knots": knots, "control_points": control});
        let population = match parse_population(&file(&[shape])) {
            Ok(p) => p,
            // Rounding may merge two close knots: then the file is refused, not repaired.
            Err(e) => { prop_assert!(e.to_string().contains("field \"knots\"")); return Ok(()); }
        };
        let again = parse_population(&write_population(&population).unwrap()).unwrap();
        prop_assert_eq!(&again, &population);
        let Population::Curves(s) = &population else { unreachable!() };
        let original = BSplineCurve::try_new(KnotVector::try_new(degree, knots).unwrap(), &control).unwrap();
        for t in [0.0, 0.3, 0.71, 1.0] {
            let (x, y) = (s[0].point(t), original.point(a + t * (b - a)));
            for (x, y) in x.iter().zip(&y) {
                prop_assert!((x - y).abs() <= 1e-9 * (1.0 + y.abs()), "{} vs {}", x, y);
            }
        }
    }
}

#[test]
fn surface_shapes_evaluate_through_their_reparameterization() {
    let ku = KnotVector::try_new(1, vec![0.0, 0.0, 1.0, 1.0]).unwrap();
    let net = vec![
        vec![vec![0.0, 0.0], vec![0.0, 1.0]],
        vec![vec![1.0, 0.0], vec![1.0, 1.0]],
    ];
    let surface = BSplineSurface::try_new(ku.clone(), ku, &net).unwrap();
    let k = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 1.0, 1.0]).unwrap();
    let c: Vec<Vec<[f64; 2]>> = vec![
        vec![[0.0, 0.0], [0.0, 0.25], [0.0, 1.0]],
        vec![[0.25, 0.0], [0.25, 0.25], [0.25, 1.0]],
        vec![[1.0, 0.0], [1.0, 0.25], [1.0, 1.0]],
    ];
    let reparam = SurfaceReparam::try_new(k.clone(), k, &c).unwrap();
    let shape = SurfaceShape::new(None, surface, Some(reparam.clone())).unwrap();
    let [a, b] = reparam.eval(0.5, 0.5);
    assert_eq!(shape.point(0.5, 0.5), shape.surface.point(a, b));
    let r = CurveReparam::identity(2, 4).unwrap();
    assert!((r.eval(0.3) - 0.3).abs() < 1e-15);
}

/// The real data sets shipped in `data/` (hands: 40 point sets; worms: 200 cubic curves).
#[test]
fn shipped_data_sets_read() {
    let data = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../data");
    let hands = read_population(data.join("hands/hands.points.json")).unwrap();
    assert_eq!(
        (hands.kind(), hands.len(), hands.dim()),
        (ShapeKind::Points, 40, 2)
    );
    assert_eq!(hands.name(3), Some("hand-04"));
    let worms = read_population(data.join("worms/worms-200.bspline.json")).unwrap();
    assert_eq!(
        (worms.kind(), worms.len(), worms.dim()),
        (ShapeKind::Curve, 200, 2)
    );
    let again = parse_population(&write_population(&worms).unwrap()).unwrap();
    assert_eq!(again, worms);
}

/// The 6376 worms (4.4 MB) are read in pieces in parallel, into the population that one
/// parse of the whole document gives.
#[test]
fn the_worms_read_in_parallel_are_the_worms_read_whole() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/worms/worms-6376.bspline.json");
    let text = std::fs::read_to_string(path).unwrap();
    let fast = crate::parallel::population(&text).expect("a valid file takes the parallel road");
    let whole = population_from_json(&serde_json::from_str(&text).unwrap()).unwrap();
    assert_eq!(fast.len(), 6376);
    assert_eq!(fast, whole);
    assert_eq!(parse_population(&text).unwrap(), whole);
}

#[test]
fn duplicate_keys_are_refused_naming_the_shape_and_the_key() {
    let good = curve("a").to_string();
    let twice = r#"{"type": "curve", "name": "b", "degree": 2, "degree": 1,
        "knots": [0, 0, 0, 1, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]]}"#;
    let text = format!(r#"{{"shapes": [{good}, {twice}]}}"#);
    assert_eq!(
        error(&text),
        r#"shape 1 ("b"): field "degree": given twice (a JSON object holds each key once: remove one of them)"#
    );
    let reparam = r#"{"type": "curve", "name": "c", "degree": 2,
        "knots": [0, 0, 0, 1, 1, 1], "control_points": [[0, 0], [1, 1], [2, 0]],
        "reparam": {"degree": 1, "knots": [0, 0, 1, 1], "coefficients": [0, 1], "knots": [0, 0, 1, 1]}}"#;
    let text = format!(r#"{{"shapes": [{reparam}]}}"#);
    assert!(
        error(&text).starts_with(r#"shape 0 ("c"): field "reparam.knots": given twice"#),
        "{}",
        error(&text)
    );
    let top = format!(r#"{{"shapes": [{good}], "shapes": [{good}]}}"#);
    assert!(
        error(&top).contains(r#""shapes" is given twice"#),
        "{}",
        error(&top)
    );
}

//! Closed curves in the population file: read, written back equal, and every bad input
//! refused with the shape and the field named.

use serde_json::{json, Value};
use splinessm_io::{parse_population, population_from_json, write_population, Population};

fn closed(name: &str) -> Value {
    json!({"type": "curve", "name": name, "closed": true, "degree": 2,
        "knots": [0, 0.25, 0.5, 0.75, 1],
        "control_points": [[1, 0], [0, 1], [-1, 0], [0, -1]]})
}

fn open(name: &str) -> Value {
    json!({"type": "curve", "name": name, "degree": 1,
        "knots": [0, 0, 1, 1], "control_points": [[0, 0], [1, 1]]})
}

fn err(shapes: Vec<Value>) -> String {
    population_from_json(&json!({ "shapes": shapes }))
        .unwrap_err()
        .to_string()
}

fn with(mut v: Value, key: &str, value: Value) -> Value {
    v[key] = value;
    v
}

#[test]
fn a_closed_population_reads_and_writes_back_equal() {
    let mut b = closed("b");
    b["reparam"] = json!({"degree": 2, "knots": [0, 0.3, 0.6, 1],
        "coefficients": [0.01, -0.01, 0.0], "shift": 0.25});
    let text = json!({"shapes": [closed("a"), b]}).to_string();
    let pop = parse_population(&text).unwrap();
    let Population::Closed(shapes) = &pop else {
        panic!("not closed: {pop:?}")
    };
    assert!(pop.is_closed());
    assert_eq!((pop.len(), pop.dim(), pop.kind().as_str()), (2, 2, "curve"));
    // C(u + 1) = C(u); the reparameterized shape is C(R(u) mod 1).
    let (p, q) = (shapes[0].point(0.1), shapes[0].point(1.1));
    assert!((p[0] - q[0]).abs() < 1e-15 && (p[1] - q[1]).abs() < 1e-15);
    let r = shapes[1].reparam.as_ref().unwrap();
    assert_eq!(r.shift(), 0.25);
    let (a, b) = (shapes[1].point(0.4), shapes[1].curve.point(r.eval(0.4)));
    assert_eq!(a, b);
    let written = write_population(&pop).unwrap();
    assert!(written.contains("\"closed\":true") && written.contains("\"shift\":0.25"));
    assert_eq!(parse_population(&written).unwrap(), pop);
    // "closed": false is an open curve, and is not written.
    let pop =
        parse_population(&json!({"shapes": [with(open("o"), "closed", json!(false))]}).to_string())
            .unwrap();
    assert!(matches!(pop, Population::Curves(_)));
    assert!(!write_population(&pop).unwrap().contains("closed"));
}

#[test]
fn open_and_closed_curves_do_not_mix() {
    assert_eq!(
        err(vec![closed("a"), open("b")]),
        "shape 1 (\"b\"): field \"closed\": the curve is open, but shape 0 (\"a\") is closed: a \
         population holds open curves or closed curves, not both"
    );
    assert_eq!(
        err(vec![open("a"), closed("b")]),
        "shape 1 (\"b\"): field \"closed\": the curve is closed, but shape 0 (\"a\") is open: a \
         population holds open curves or closed curves, not both"
    );
    assert!(err(vec![with(closed("a"), "closed", json!("yes"))])
        .starts_with("shape 0 (\"a\"): field \"closed\""));
}

#[test]
fn bad_closed_curves_name_the_shape_and_the_field() {
    let cases = [
        (
            with(closed("c"), "control_points", json!([[1, 0], [0, 1]])),
            "shape 0 (\"c\"): field \"control_points\": 2 control points are too few for a closed curve of degree 2: it needs at least 3",
        ),
        (
            with(closed("c"), "control_points", json!([[1, 0], [0, 1], [-1, 0]])),
            "shape 0 (\"c\"): field \"control_points\": 3 control points do not fit 5 knots of one period: a closed curve has as many control points as knot intervals (4)",
        ),
        (
            with(closed("c"), "knots", json!([0, 0.5, 0.25, 0.75, 1])),
            "shape 0 (\"c\"): field \"knots\": knots decrease at index 2: 0.5 is followed by 0.25",
        ),
        (
            with(closed("c"), "knots", json!([0, 0.25, 0.5, 0.75, 2])),
            "shape 0 (\"c\"): field \"knots\": the knots of one period run from 0 to 1, got 0 ... 2",
        ),
        (
            with(closed("c"), "knots", json!([0, 0, 0.5, 0.75, 1])),
            "shape 0 (\"c\"): field \"knots\": the period's start 0 (the same knot as 1) must be a simple knot: 0 = t_0 < t_1 and t_(n-1) < t_n = 1",
        ),
    ];
    for (shape, message) in cases {
        assert_eq!(err(vec![shape]), message);
    }
    let reparam = |r: Value| with(closed("c"), "reparam", r);
    let base =
        json!({"degree": 2, "knots": [0, 0.3, 0.6, 1], "coefficients": [0, 0, 0], "shift": 0.1});
    // JSON has no NaN: a shift that is not a finite number is one that is not a number.
    let e = err(vec![reparam(with(base.clone(), "shift", json!("nan")))]);
    assert!(
        e.starts_with("shape 0 (\"c\"): field \"reparam.shift\""),
        "{e}"
    );
    let e = err(vec![reparam(with(
        base.clone(),
        "coefficients",
        json!([0.5, -0.5, 0.0]),
    ))]);
    assert!(
        e.starts_with("shape 0 (\"c\"): field \"reparam.coefficients\": R is not increasing: R' has the Bernstein coefficient"),
        "{e}"
    );
    let e = err(vec![reparam(with(
        base.clone(),
        "knots",
        json!([0, 0.6, 0.3, 1]),
    ))]);
    assert!(
        e.starts_with("shape 0 (\"c\"): field \"reparam.knots\": knots decrease"),
        "{e}"
    );
    let mut no_shift = base.clone();
    no_shift.as_object_mut().unwrap().remove("shift");
    let e = err(vec![reparam(no_shift)]);
    assert!(
        e.starts_with("shape 0 (\"c\"): field \"reparam.shift\""),
        "{e}"
    );
    let e = err(vec![reparam(with(base, "coefficients", json!([0, 0])))]);
    assert!(
        e.starts_with("shape 0 (\"c\"): field \"reparam.coefficients\""),
        "{e}"
    );
}

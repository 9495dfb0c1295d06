//! Typed reading of `serde_json` values: numbers, arrays of numbers, point lists and nets,
//! whole numbers. Each function names the place (`at`, e.g. `control_points`) in its error
//! and, for a bad element, the element (`control_points[3][1]`).

use serde_json::Value;

use crate::error::ShapeProblem;

/// A short description of what `value` is, for "expected X, found Y" messages.
pub(crate) fn describe(value: &Value) -> String {
    match value {
        Value::Null => "null".to_owned(),
        Value::Bool(b) => format!("a boolean ({b})"),
        Value::Number(n) => format!("a number ({n})"),
        Value::String(s) if s.chars().count() <= 40 => format!("a string ({s:?})"),
        Value::String(_) => "a string".to_owned(),
        Value::Array(a) => format!("an array of {} entries", a.len()),
        Value::Object(_) => "an object".to_owned(),
    }
}

/// The error "`at` must be `expected`, found ...".
pub(crate) fn wrong(at: impl Into<String>, expected: &'static str, found: &Value) -> ShapeProblem {
    ShapeProblem::WrongType {
        at: at.into(),
        expected,
        found: describe(found),
    }
}

/// `value` as an array.
pub(crate) fn array<'a>(
    value: &'a Value,
    at: &str,
    expected: &'static str,
) -> Result<&'a [Value], ShapeProblem> {
    value
        .as_array()
        .map(Vec::as_slice)
        .ok_or_else(|| wrong(at, expected, value))
}

/// `value` as an array of numbers.
pub(crate) fn numbers(value: &Value, at: &str) -> Result<Vec<f64>, ShapeProblem> {
    numbers_at(value, || at.to_owned())
}

/// [`numbers`] with the place written only for an error (`at` of a point is built from its
/// index, and there are many points).
fn numbers_at(value: &Value, at: impl Fn() -> String) -> Result<Vec<f64>, ShapeProblem> {
    let Some(entries) = value.as_array() else {
        return Err(wrong(at(), "an array of numbers", value));
    };
    let mut out = Vec::with_capacity(entries.len());
    for (i, x) in entries.iter().enumerate() {
        match x.as_f64() {
            Some(x) => out.push(x),
            None => return Err(wrong(format!("{}[{i}]", at()), "a number", x)),
        }
    }
    Ok(out)
}

/// `value` as an array of points, each an array of numbers (any lengths: the caller checks
/// that they agree), every coordinate at most [`crate::MAX_COORDINATE`] in magnitude.
pub(crate) fn points(value: &Value, at: &str) -> Result<Vec<Vec<f64>>, ShapeProblem> {
    array(value, at, "an array of points [x, y, ...]")?
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let point = numbers_at(p, || format!("{at}[{i}]"))?;
            match point.iter().position(|x| x.abs() > crate::MAX_COORDINATE) {
                Some(c) => Err(ShapeProblem::TooLarge {
                    at: format!("{at}[{i}][{c}]"),
                    value: point[c],
                }),
                None => Ok(point),
            }
        })
        .collect()
}

/// `value` as a net: an array of rows, each an array of points.
pub(crate) fn net(value: &Value, at: &str) -> Result<Vec<Vec<Vec<f64>>>, ShapeProblem> {
    array(value, at, "an array of rows of points")?
        .iter()
        .enumerate()
        .map(|(i, row)| points(row, &format!("{at}[{i}]")))
        .collect()
}

/// `value` as an array of exactly two entries (the u and v parts of a surface's field).
pub(crate) fn pair<'a>(value: &'a Value, at: &str) -> Result<[&'a Value; 2], ShapeProblem> {
    match value.as_array().map(Vec::as_slice) {
        Some([u, v]) => Ok([u, v]),
        _ => Err(wrong(at, "an array of two entries [u part, v part]", value)),
    }
}

/// `value` as a whole number `>= 0` (an integer, or a float with no fractional part).
pub(crate) fn whole(value: &Value) -> Option<usize> {
    if let Some(n) = value.as_u64() {
        return usize::try_from(n).ok();
    }
    let x = value.as_f64()?;
    // Below 2^53 every whole float is exact, so nothing is rounded.
    (x >= 0.0 && x.fract() == 0.0 && x < 9_007_199_254_740_992.0).then_some(x as usize)
}

/// `value` as a degree: a whole number `>= 1`.
pub(crate) fn degree(value: &Value, at: &str) -> Result<usize, ShapeProblem> {
    match whole(value) {
        Some(d) if d >= 1 => Ok(d),
        _ => Err(ShapeProblem::Degree {
            at: at.to_owned(),
            value: value.to_string(),
        }),
    }
}

/// Checks that every row of `net` has as many entries as row 0.
pub(crate) fn check_rows<T>(net: &[Vec<T>]) -> Result<(), ShapeProblem> {
    let expected = net.first().map_or(0, Vec::len);
    match net.iter().position(|row| row.len() != expected) {
        Some(row) => Err(ShapeProblem::RaggedRow {
            row,
            len: net[row].len(),
            expected,
        }),
        None => Ok(()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use serde_json::json;

    #[test]
    fn whole_numbers_accept_integral_floats_only() {
        assert_eq!(whole(&json!(3)), Some(3));
        assert_eq!(whole(&json!(3.0)), Some(3));
        assert_eq!(whole(&json!(3.5)), None);
        assert_eq!(whole(&json!(-1)), None);
        assert_eq!(whole(&json!("3")), None);
    }

    #[test]
    fn coordinates_beyond_the_bound_are_named() {
        assert!(points(&json!([[1e100, -1e100]]), "points").is_ok());
        let err = points(&json!([[1, 2], [3, -2e100]]), "control_points").unwrap_err();
        assert_eq!(
            err.to_string(),
            "control_points[1][1] is -2e100: coordinates must be at most 1e100 in magnitude (larger ones overflow the products of the covariance)"
        );
    }

    #[test]
    fn bad_element_is_named_by_its_path() {
        let err = points(&json!([[1, 2], [3, "x"]]), "points").unwrap_err();
        assert_eq!(
            err.to_string(),
            "points[1][1] must be a number, found a string (\"x\")"
        );
    }

    #[test]
    fn degree_refuses_zero_negative_and_fractions() {
        for v in [json!(0), json!(-2), json!(1.5), json!("2")] {
            assert!(matches!(
                degree(&v, "degree"),
                Err(ShapeProblem::Degree { .. })
            ));
        }
        assert_eq!(degree(&json!(2), "degree"), Ok(2));
    }
}

//! The point data of a fit, checked once: at least one point, all of one dimension of at
//! least 1, every coordinate finite. Nothing is repaired.

use crate::error::FitError;

/// Checks `points` and returns their dimension.
///
/// # Errors
/// [`FitError::Empty`], [`FitError::Ragged`] or [`FitError::NotFinite`], naming the point.
pub(crate) fn check_points(points: &[Vec<f64>]) -> Result<usize, FitError> {
    let Some(first) = points.first() else {
        return Err(FitError::Empty("the point set is empty"));
    };
    let dim = first.len();
    if dim == 0 {
        return Err(FitError::Empty("point 0 has no coordinates"));
    }
    for (index, p) in points.iter().enumerate() {
        if p.len() != dim {
            return Err(FitError::Ragged {
                index,
                len: p.len(),
                expected: dim,
            });
        }
        if let Some(coordinate) = p.iter().position(|x| !x.is_finite()) {
            return Err(FitError::NotFinite {
                index,
                coordinate,
                value: p[coordinate],
            });
        }
    }
    Ok(dim)
}

/// The Euclidean distance `|a - b|`.
pub(crate) fn distance(a: &[f64], b: &[f64]) -> f64 {
    // Summed on the differences divided by the largest, so that a chord of 1e-200 (whose
    // square underflows) or of 1e200 (whose square overflows) keeps its length: two points
    // are at distance 0 only when they are equal.
    let top = a
        .iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
    if top == 0.0 || !top.is_finite() {
        return top;
    }
    a.iter()
        .zip(b)
        .map(|(x, y)| ((x - y) / top).powi(2))
        .sum::<f64>()
        .sqrt()
        * top
}

#[cfg(test)]
mod tests {
    #[test]
    fn distances_neither_underflow_nor_overflow() {
        for s in [1e-300, 1e-200, 1.0, 1e150, 1e300] {
            let d = super::distance(&[0.0, 0.0], &[3.0 * s, 4.0 * s]);
            assert!((d / (5.0 * s) - 1.0).abs() < 1e-15, "{s:e}: {d:e}");
        }
        assert_eq!(super::distance(&[1.0, 2.0], &[1.0, 2.0]), 0.0);
    }
}

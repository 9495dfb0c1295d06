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
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y) * (x - y))
        .sum::<f64>()
        .sqrt()
}

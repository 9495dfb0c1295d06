//! A common basis for a population (Sec. 3 of the paper needs one): shapes of one
//! population may differ in degree and knots; elevating all to the highest degree and
//! refining all to the union of their knots (with the highest multiplicity of each value)
//! writes every shape, unchanged, in one B-spline basis. The covariance of eq. 10 is then a
//! quadratic form in the control points.

use crate::curve::BSplineCurve;
use crate::error::GeometryError;
use crate::knot::KnotVector;
use crate::surface::{BSplineSurface, Direction};

/// Knots that `have` lacks to contain `target` (both non-decreasing), each as often as missing.
fn missing(have: &[f64], target: &[f64]) -> Vec<f64> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < target.len() {
        let x = target[i];
        let need = target[i..].iter().take_while(|&&v| v == x).count();
        let got = have.iter().filter(|&&v| v == x).count();
        out.extend(std::iter::repeat_n(x, need.saturating_sub(got)));
        i += need;
    }
    out
}

/// The union knot vector of one degree: every value with its highest multiplicity.
fn union(vectors: &[&KnotVector]) -> Vec<f64> {
    let mut values: Vec<f64> = vectors.iter().flat_map(|k| k.breakpoints()).collect();
    values.sort_by(f64::total_cmp);
    values.dedup();
    let mut out = Vec::new();
    for x in values {
        let m = vectors.iter().map(|k| k.multiplicity(x)).max().unwrap_or(0);
        out.extend(std::iter::repeat_n(x, m));
    }
    out
}

/// Writes every curve in one basis: the highest degree and the union of the knots.
/// Every returned curve has the same knot vector; each traces the same points as before.
///
/// ```
/// use splinessm_geometry::{common_basis_curves, BSplineCurve, KnotVector};
/// let line = BSplineCurve::try_new(KnotVector::uniform(1, 2).unwrap(), &[vec![0.0], vec![1.0]]).unwrap();
/// let quad = BSplineCurve::try_new(KnotVector::uniform(2, 4).unwrap(), &[vec![0.0], vec![1.0], vec![0.0], vec![1.0]]).unwrap();
/// let both = common_basis_curves(&[line.clone(), quad.clone()]).unwrap();
/// assert_eq!(both[0].knots(), both[1].knots());
/// assert_eq!(both[0].knots().knots(), &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
/// for (old, new) in [line, quad].iter().zip(&both) {
///     assert!((old.point(0.3)[0] - new.point(0.3)[0]).abs() < 1e-15);
/// }
/// ```
///
/// # Errors
/// [`GeometryError::OutsideDomain`] when the curves do not share one parameter domain.
pub fn common_basis_curves(curves: &[BSplineCurve]) -> Result<Vec<BSplineCurve>, GeometryError> {
    let Some(first) = curves.first() else {
        return Ok(Vec::new());
    };
    let domain = first.knots().domain();
    for c in curves {
        let (a, b) = c.knots().domain();
        if (a, b) != domain {
            return Err(GeometryError::OutsideDomain {
                value: if a != domain.0 { a } else { b },
                start: domain.0,
                end: domain.1,
            });
        }
    }
    // Curves on one knot vector are their own common basis: what the elevation and the
    // refinement below would return, copies of them, without the work.
    if curves_share_basis(curves) {
        return Ok(curves.to_vec());
    }
    let p = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
    let elevated: Vec<BSplineCurve> = curves.iter().map(|c| c.elevate(p - c.degree())).collect();
    let target = union(&elevated.iter().map(BSplineCurve::knots).collect::<Vec<_>>());
    elevated
        .iter()
        .map(|c| c.refine(&missing(c.knots().knots(), &target)))
        .collect()
}

/// Whether the curves are on one knot vector (one degree and the same knots): then they are
/// their own common basis, and [`common_basis_curves`] returns copies of them.
///
/// ```
/// use splinessm_geometry::{common_basis_curves, curves_share_basis, BSplineCurve, KnotVector};
/// let line = |k: KnotVector| BSplineCurve::try_new(k, &[vec![0.0], vec![1.0]]).unwrap();
/// let (a, b) = (line(KnotVector::uniform(1, 2).unwrap()), line(KnotVector::uniform(1, 2).unwrap()));
/// assert!(curves_share_basis(&[a.clone(), b.clone()]));
/// assert_eq!(common_basis_curves(&[a.clone(), b.clone()]).unwrap(), vec![a.clone(), b]);
/// let quad = BSplineCurve::try_new(KnotVector::uniform(2, 3).unwrap(), &[vec![0.0], vec![1.0], vec![2.0]]).unwrap();
/// assert!(!curves_share_basis(&[a, quad]));
/// ```
pub fn curves_share_basis(curves: &[BSplineCurve]) -> bool {
    curves
        .first()
        .is_none_or(|first| curves.iter().all(|c| c.knots() == first.knots()))
}

/// Writes every surface in one basis (per direction, as [`common_basis_curves`]).
///
/// # Errors
/// [`GeometryError::OutsideDomain`] when the surfaces do not share one parameter domain.
pub fn common_basis_surfaces(
    surfaces: &[BSplineSurface],
) -> Result<Vec<BSplineSurface>, GeometryError> {
    let Some(first) = surfaces.first() else {
        return Ok(Vec::new());
    };
    let (du, dv) = (first.knots_u().domain(), first.knots_v().domain());
    for s in surfaces {
        for (got, want) in [(s.knots_u().domain(), du), (s.knots_v().domain(), dv)] {
            if got != want {
                return Err(GeometryError::OutsideDomain {
                    value: if got.0 != want.0 { got.0 } else { got.1 },
                    start: want.0,
                    end: want.1,
                });
            }
        }
    }
    // As for curves: surfaces on one pair of knot vectors are their own common basis.
    if surfaces
        .iter()
        .all(|s| s.knots_u() == first.knots_u() && s.knots_v() == first.knots_v())
    {
        return Ok(surfaces.to_vec());
    }
    let p = surfaces.iter().map(|s| s.degree().0).max().unwrap_or(1);
    let q = surfaces.iter().map(|s| s.degree().1).max().unwrap_or(1);
    let elevated: Vec<BSplineSurface> = surfaces
        .iter()
        .map(|s| {
            s.elevate(Direction::U, p - s.degree().0)
                .elevate(Direction::V, q - s.degree().1)
        })
        .collect();
    let tu = union(
        &elevated
            .iter()
            .map(BSplineSurface::knots_u)
            .collect::<Vec<_>>(),
    );
    let tv = union(
        &elevated
            .iter()
            .map(BSplineSurface::knots_v)
            .collect::<Vec<_>>(),
    );
    elevated
        .iter()
        .map(|s| {
            s.refine(Direction::U, &missing(s.knots_u().knots(), &tu))?
                .refine(Direction::V, &missing(s.knots_v().knots(), &tv))
        })
        .collect()
}

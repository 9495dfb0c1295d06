//! Procrustes motions of reparameterized shapes of any family, from their samples.
//!
//! The alignment of [`crate::align`] minimizes `int |s R S_i(R_i(u)) + t - Sbar(u)|^2 du`.
//! On a Gauss rule of `p d + 1` points per span of the union of the shapes' breakpoints
//! mapped back through `R_i^{-1}` and the reparameterizations' knots (eq. 45; `p` the
//! shapes' degree, `d` the reparameterizations'), every `S_i(R_i(u))` is one polynomial
//! of degree at most `p d` per span, so the rule integrates every product of two shapes
//! exactly: the Procrustes problem of the samples `S_i(R_i(u_g))` weighted by the rule's
//! weights ([`Metric::weighted`]) is the continuous one, with no composition into a common
//! basis of degree `p d` (which on forty optimized outlines holds thousands of control
//! points per shape). The motion of each shape applies to the control points of `S_i`
//! (`R_i` acts on the parameter, the motion on the points), as in
//! [`crate::model::curve_motions`].

use crate::align::{align, AlignOptions, Metric, Similarity};
use crate::closed::ClosedFamily;
use crate::error::CovarianceError;
use crate::family::{CurveFamily, Integration, Needs, ShapeFamily};
use splinessm_geometry::quadrature::MAX_GAUSS_COUNT;
use splinessm_geometry::{BSplineCurve, ClosedCurve, ClosedReparam, CurveReparam};

/// The Gauss count per span that integrates products of shapes of degree `p` under
/// reparameterizations of degree `d` exactly: `p d + 1` (capped at [`MAX_GAUSS_COUNT`]).
pub fn exact_count(p: usize, d: usize) -> usize {
    p.saturating_mul(d.max(1))
        .saturating_add(1)
        .min(MAX_GAUSS_COUNT)
}

/// The Procrustes motions of the shapes `S_i(R_i(u))` of `family` under `reparams`, from
/// their samples on the family's Gauss rule of `points` per span (exact with
/// [`exact_count`]), and the iterations done.
///
/// # Errors
/// [`CovarianceError`] from the rule or the alignment.
pub fn sampled_motions<F: ShapeFamily>(
    family: &F,
    reparams: &[Option<&F::Reparam>],
    points: usize,
    options: &AlignOptions,
) -> Result<(Vec<Similarity>, usize), CovarianceError> {
    let rule = family.rule(Integration::Gauss(points), reparams)?;
    let weights = family.rule_weights(&rule);
    let samples: Vec<Vec<f64>> = (0..family.n_shapes())
        .map(|i| {
            let jet = family.sample(
                i,
                reparams.get(i).copied().flatten(),
                &rule,
                Needs::default(),
            );
            F::values(&jet).to_vec()
        })
        .collect();
    let out = align(&samples, family.dim(), &Metric::weighted(weights), options)?;
    Ok((out.transforms, out.iterations))
}

/// [`sampled_motions`] of open curves under their reparameterizations, on the exact rule
/// ([`exact_count`] of the largest degrees).
///
/// # Errors
/// As [`sampled_motions`].
pub fn curve_motions(
    curves: &[BSplineCurve],
    reparams: &[Option<CurveReparam>],
    options: &AlignOptions,
) -> Result<(Vec<Similarity>, usize), CovarianceError> {
    let family = CurveFamily::new(curves.to_vec())?;
    let reparams: Vec<_> = reparams.iter().map(Option::as_ref).collect();
    let p = curves.iter().map(BSplineCurve::degree).max().unwrap_or(1);
    let d = reparams
        .iter()
        .flatten()
        .map(|r| r.degree())
        .max()
        .unwrap_or(1);
    sampled_motions(&family, &reparams, exact_count(p, d), options)
}

/// [`sampled_motions`] of closed curves under their periodic reparameterizations, on the
/// exact rule.
///
/// # Errors
/// As [`sampled_motions`].
pub fn closed_motions(
    curves: &[ClosedCurve],
    reparams: &[Option<ClosedReparam>],
    options: &AlignOptions,
) -> Result<(Vec<Similarity>, usize), CovarianceError> {
    let family = ClosedFamily::new(curves.to_vec())?;
    let reparams: Vec<_> = reparams.iter().map(Option::as_ref).collect();
    let p = curves.iter().map(ClosedCurve::degree).max().unwrap_or(1);
    let d = reparams
        .iter()
        .flatten()
        .map(|r| r.degree())
        .max()
        .unwrap_or(1);
    sampled_motions(&family, &reparams, exact_count(p, d), options)
}

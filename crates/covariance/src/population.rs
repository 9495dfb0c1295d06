//! The populations the covariance is computed for, checked once: at least two shapes, one
//! dimension, and (for points) one number of landmarks.

use splinessm_geometry::{BSplineCurve, BSplineSurface, CurveReparam, SurfaceReparam};

use crate::error::CovarianceError;

/// A population of B-spline curves, each with an optional reparameterization `R_i`
/// (the shape is then `S_i(R_i(u))`, eq. 35-37).
#[derive(Debug, Clone)]
pub struct CurvePopulation {
    curves: Vec<BSplineCurve>,
    reparams: Vec<Option<CurveReparam>>,
}

impl CurvePopulation {
    /// Checks and wraps curves; `reparams` is empty or has one entry per curve.
    ///
    /// # Errors
    /// [`CovarianceError`] for fewer than two curves, mixed dimensions, a reparam count
    /// that does not match, knot domains that differ ([`CovarianceError::Domain`]: a
    /// population integrates over its shapes' common knot domain), or reparameterized
    /// curves off the unit domain ([`CovarianceError::ReparamDomain`]).
    pub fn try_new(
        curves: Vec<BSplineCurve>,
        reparams: Vec<Option<CurveReparam>>,
    ) -> Result<Self, CovarianceError> {
        if curves.len() < 2 {
            return Err(CovarianceError::TooFewShapes(curves.len()));
        }
        let dim = curves[0].dim();
        if let Some(i) = curves.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: curves[i].dim(),
                expected: dim,
            });
        }
        let reparams = if reparams.is_empty() {
            vec![None; curves.len()]
        } else {
            reparams
        };
        if reparams.len() != curves.len() {
            return Err(CovarianceError::ReparamCount {
                reparams: reparams.len(),
                shapes: curves.len(),
            });
        }
        let domain = crate::family::curve_domain(&curves)?;
        if domain != (0.0, 1.0) && reparams.iter().any(Option::is_some) {
            return Err(CovarianceError::ReparamDomain(format!(
                "[{}, {}]",
                domain.0, domain.1
            )));
        }
        Ok(Self { curves, reparams })
    }

    /// The curves.
    pub fn curves(&self) -> &[BSplineCurve] {
        &self.curves
    }

    /// The reparameterizations (one `Option` per curve).
    pub fn reparams(&self) -> &[Option<CurveReparam>] {
        &self.reparams
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.curves.len()
    }

    /// Always false (a population has at least two shapes).
    pub fn is_empty(&self) -> bool {
        self.curves.is_empty()
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.curves[0].dim()
    }

    /// Whether any shape has a reparameterization.
    pub fn is_reparameterized(&self) -> bool {
        self.reparams.iter().any(Option::is_some)
    }

    /// The same curves with the reparameterizations replaced.
    pub fn with_reparams(
        &self,
        reparams: Vec<Option<CurveReparam>>,
    ) -> Result<Self, CovarianceError> {
        Self::try_new(self.curves.clone(), reparams)
    }
}

/// A population of tensor-product B-spline surfaces with optional reparameterizations.
#[derive(Debug, Clone)]
pub struct SurfacePopulation {
    surfaces: Vec<BSplineSurface>,
    reparams: Vec<Option<SurfaceReparam>>,
}

impl SurfacePopulation {
    /// Checks and wraps surfaces; `reparams` is empty or has one entry per surface.
    ///
    /// # Errors
    /// As [`CurvePopulation::try_new`].
    pub fn try_new(
        surfaces: Vec<BSplineSurface>,
        reparams: Vec<Option<SurfaceReparam>>,
    ) -> Result<Self, CovarianceError> {
        if surfaces.len() < 2 {
            return Err(CovarianceError::TooFewShapes(surfaces.len()));
        }
        let dim = surfaces[0].dim();
        if let Some(i) = surfaces.iter().position(|c| c.dim() != dim) {
            return Err(CovarianceError::MixedDimensions {
                shape: i,
                dim: surfaces[i].dim(),
                expected: dim,
            });
        }
        let reparams = if reparams.is_empty() {
            vec![None; surfaces.len()]
        } else {
            reparams
        };
        if reparams.len() != surfaces.len() {
            return Err(CovarianceError::ReparamCount {
                reparams: reparams.len(),
                shapes: surfaces.len(),
            });
        }
        let ((a, b), (c, d)) = crate::family::surface_domain(&surfaces)?;
        if ((a, b), (c, d)) != ((0.0, 1.0), (0.0, 1.0)) && reparams.iter().any(Option::is_some) {
            return Err(CovarianceError::ReparamDomain(format!(
                "[{a}, {b}] x [{c}, {d}]"
            )));
        }
        Ok(Self { surfaces, reparams })
    }

    /// The surfaces.
    pub fn surfaces(&self) -> &[BSplineSurface] {
        &self.surfaces
    }

    /// The reparameterizations.
    pub fn reparams(&self) -> &[Option<SurfaceReparam>] {
        &self.reparams
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.surfaces.len()
    }

    /// Always false (a population has at least two shapes).
    pub fn is_empty(&self) -> bool {
        self.surfaces.is_empty()
    }

    /// Spatial dimension.
    pub fn dim(&self) -> usize {
        self.surfaces[0].dim()
    }

    /// Whether any shape has a reparameterization.
    pub fn is_reparameterized(&self) -> bool {
        self.reparams.iter().any(Option::is_some)
    }
}

/// A population of landmark sets: every shape has the same number of points, which
/// correspond by index; optionally they are an `nu x nv` grid of a surface (u-major).
#[derive(Debug, Clone)]
pub struct PointPopulation {
    dim: usize,
    n_points: usize,
    grid: Option<(usize, usize)>,
    shapes: Vec<Vec<f64>>,
}

impl PointPopulation {
    /// Checks and wraps landmark sets (each flat, point after point).
    ///
    /// # Errors
    /// [`CovarianceError`] for fewer than two shapes, a shape whose length is not
    /// `n_points * dim`, or a grid that does not have `n_points` points.
    pub fn try_new(
        dim: usize,
        shapes: Vec<Vec<f64>>,
        grid: Option<(usize, usize)>,
    ) -> Result<Self, CovarianceError> {
        if shapes.len() < 2 {
            return Err(CovarianceError::TooFewShapes(shapes.len()));
        }
        let len = shapes[0].len();
        if dim == 0 || len == 0 || !len.is_multiple_of(dim) {
            return Err(CovarianceError::PointCount {
                shape: 0,
                points: len / dim.max(1),
                expected: 0,
            });
        }
        let n_points = len / dim;
        if let Some(i) = shapes.iter().position(|s| s.len() != len) {
            return Err(CovarianceError::PointCount {
                shape: i,
                points: shapes[i].len() / dim,
                expected: n_points,
            });
        }
        if let Some((nu, nv)) = grid {
            if nu * nv != n_points || nu < 2 || nv < 2 {
                return Err(CovarianceError::Grid {
                    nu,
                    nv,
                    points: n_points,
                });
            }
        }
        Ok(Self {
            dim,
            n_points,
            grid,
            shapes,
        })
    }

    /// Coordinates per point.
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// Landmarks per shape.
    pub fn n_points(&self) -> usize {
        self.n_points
    }

    /// The grid size, for surface landmarks.
    pub fn grid(&self) -> Option<(usize, usize)> {
        self.grid
    }

    /// The shapes, flat.
    pub fn shapes(&self) -> &[Vec<f64>] {
        &self.shapes
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Always false (a population has at least two shapes).
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }
}

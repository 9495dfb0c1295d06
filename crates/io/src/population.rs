//! The population: shapes of one type and one dimension, as the file holds them.
//!
//! A population is curves, surfaces or point sets, never a mix, all in one spatial
//! dimension. Curves and surfaces live on the unit parameter domain `[0, 1]` (`[0, 1]^2`),
//! and so do their reparameterizations `R` (eq. 31-34 of the paper): a shape is sampled as
//! `S(R(u))`.

use splinessm_geometry::{
    BSplineCurve, BSplineSurface, CurveReparam, KnotError, KnotVector, SurfaceReparam,
};

use crate::closed::ClosedShape;
use crate::error::{PopulationError, ShapeId, ShapeKind, ShapeProblem};

/// One curve of a population, with its optional reparameterization `R` (eq. 31).
#[derive(Debug, Clone, PartialEq)]
pub struct CurveShape {
    /// The shape's `"name"`, if any.
    pub name: Option<String>,
    /// The curve `S`; its knots span `[0, 1]`.
    pub curve: BSplineCurve,
    /// `R`, if the shape has one: then the shape is `S(R(u))`.
    pub reparam: Option<CurveReparam>,
}

impl CurveShape {
    /// A shape from a curve on any parameter range: its knots (and those of `reparam`) are
    /// mapped affinely onto `[0, 1]` (see [`unit_knots`]); the geometry is unchanged.
    ///
    /// # Errors
    /// [`ShapeProblem::UnitDomain`] or [`ShapeProblem::Reparam`] when the mapped knots are
    /// no longer valid (distinct knots merged by rounding).
    pub fn new(
        name: Option<String>,
        curve: BSplineCurve,
        reparam: Option<CurveReparam>,
    ) -> Result<Self, ShapeProblem> {
        let knots = unit_knots(curve.knots())?;
        let curve = BSplineCurve::from_flat(knots, curve.dim(), curve.control_flat().to_vec())?;
        let reparam = match reparam {
            Some(r) => Some(CurveReparam::try_new(
                unit_knots(r.knots())?,
                r.coefficients().to_vec(),
            )?),
            None => None,
        };
        Ok(Self {
            name,
            curve,
            reparam,
        })
    }

    /// Spatial dimension of the curve.
    pub fn dim(&self) -> usize {
        self.curve.dim()
    }

    /// The point `S(R(u))` (`S(u)` without a reparameterization), `u` in `[0, 1]`.
    pub fn point(&self, u: f64) -> Vec<f64> {
        let t = self.reparam.as_ref().map_or(u, |r| r.eval(u));
        self.curve.point(t)
    }
}

/// One surface of a population, with its optional reparameterization `R` (eq. 33).
#[derive(Debug, Clone, PartialEq)]
pub struct SurfaceShape {
    /// The shape's `"name"`, if any.
    pub name: Option<String>,
    /// The surface `S`; both knot vectors span `[0, 1]`.
    pub surface: BSplineSurface,
    /// `R`, if the shape has one: then the shape is `S(R(u, v))`.
    pub reparam: Option<SurfaceReparam>,
}

impl SurfaceShape {
    /// A shape from a surface on any parameter ranges: its knots (and those of `reparam`)
    /// are mapped affinely onto `[0, 1]` (see [`unit_knots`]); the geometry is unchanged.
    ///
    /// # Errors
    /// As [`CurveShape::new`].
    pub fn new(
        name: Option<String>,
        surface: BSplineSurface,
        reparam: Option<SurfaceReparam>,
    ) -> Result<Self, ShapeProblem> {
        let (nu, nv) = surface.n_control();
        let surface = BSplineSurface::from_flat(
            unit_knots(surface.knots_u())?,
            unit_knots(surface.knots_v())?,
            surface.dim(),
            nu,
            nv,
            surface.control_flat().to_vec(),
        )?;
        let reparam = match reparam {
            Some(r) => Some(SurfaceReparam::try_new(
                unit_knots(r.knots_u())?,
                unit_knots(r.knots_v())?,
                &r.coefficients(),
            )?),
            None => None,
        };
        Ok(Self {
            name,
            surface,
            reparam,
        })
    }

    /// Spatial dimension of the surface.
    pub fn dim(&self) -> usize {
        self.surface.dim()
    }

    /// The point `S(R(u, v))` (`S(u, v)` without a reparameterization), `u, v` in `[0, 1]`.
    pub fn point(&self, u: f64, v: f64) -> Vec<f64> {
        let [a, b] = self.reparam.as_ref().map_or([u, v], |r| r.eval(u, v));
        self.surface.point(a, b)
    }
}

/// One point set of a population: landmarks, or samples of a surface on a grid.
#[derive(Debug, Clone, PartialEq)]
pub struct PointShape {
    /// The shape's `"name"`, if any.
    pub name: Option<String>,
    /// The points, each of [`PointShape::dim`] coordinates.
    pub points: Vec<Vec<f64>>,
    /// `Some((nu, nv))` when the points are a grid on a surface, u-major: point
    /// `i * nv + j` belongs to `(u_i, v_j)`.
    pub grid: Option<(usize, usize)>,
}

impl PointShape {
    /// Number of coordinates of a point (that of the first point; 0 when there is none).
    pub fn dim(&self) -> usize {
        self.points.first().map_or(0, Vec::len)
    }

    /// Number of points.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there are no points (never so in a valid population).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// Checks the invariants: at least one point, all of one dimension of at least 1,
    /// finite coordinates, and a grid, if any, with `nu * nv` equal to the number of points.
    ///
    /// # Errors
    /// The field that is wrong (`"points"` or `"grid"`) and what is wrong with it.
    pub fn check(&self) -> Result<(), (&'static str, ShapeProblem)> {
        check_points(&self.points).map_err(|p| ("points", p))?;
        if let Some((nu, nv)) = self.grid {
            if nu.checked_mul(nv) != Some(self.points.len()) {
                let len = self.points.len();
                return Err(("grid", ShapeProblem::Grid { nu, nv, len }));
            }
        }
        Ok(())
    }
}

/// Checks that `points` is non-empty, of one dimension `>= 1`, finite and within
/// [`crate::MAX_COORDINATE`].
fn check_points(points: &[Vec<f64>]) -> Result<(), ShapeProblem> {
    let what = "point";
    let Some(first) = points.first() else {
        return Err(ShapeProblem::Empty("no points: a shape needs at least one"));
    };
    if first.is_empty() {
        return Err(ShapeProblem::ZeroDimension { what });
    }
    for (i, p) in points.iter().enumerate() {
        if p.len() != first.len() {
            return Err(ShapeProblem::Ragged {
                what,
                at: i.to_string(),
                len: p.len(),
                first: "0",
                expected: first.len(),
            });
        }
        if let Some(c) = p.iter().position(|x| !x.is_finite()) {
            return Err(ShapeProblem::NotFinite {
                at: format!("points[{i}][{c}]"),
                value: p[c],
            });
        }
        if let Some(c) = p.iter().position(|x| x.abs() > crate::MAX_COORDINATE) {
            return Err(ShapeProblem::TooLarge {
                at: format!("points[{i}][{c}]"),
                value: p[c],
            });
        }
    }
    Ok(())
}

/// Refuses a control point coordinate beyond [`crate::MAX_COORDINATE`] in magnitude, as the
/// reader does, so that nothing is written that cannot be read back; `nv` is the row length
/// of a surface net (the position reads `control_points[i][j][c]`).
fn check_magnitude(flat: &[f64], dim: usize, nv: Option<usize>) -> Result<(), ShapeProblem> {
    match flat
        .iter()
        .position(|x| x.is_nan() || x.abs() > crate::MAX_COORDINATE)
    {
        None => Ok(()),
        Some(k) => {
            let (point, c) = (k / dim, k % dim);
            let at = match nv {
                Some(nv) => format!("control_points[{}][{}][{c}]", point / nv, point % nv),
                None => format!("control_points[{point}][{c}]"),
            };
            Err(ShapeProblem::TooLarge { at, value: flat[k] })
        }
    }
}

/// The same knots mapped affinely onto `[0, 1]` ([`KnotVector::to_unit_domain`]), checked
/// again: the basis functions are composed with the same affine map, so a shape keeps its
/// geometry and only its parameter is rescaled.
///
/// ```
/// use splinessm_geometry::KnotVector;
/// let knots = KnotVector::try_new(2, vec![-1.0, -1.0, -1.0, 0.0, 3.0, 3.0, 3.0]).unwrap();
/// let unit = splinessm_io::unit_knots(&knots).unwrap();
/// assert_eq!(unit.knots(), &[0.0, 0.0, 0.0, 0.25, 1.0, 1.0, 1.0]);
/// assert_eq!(unit.degree(), 2);
/// ```
///
/// # Errors
/// [`ShapeProblem::UnitDomain`] in the rare case where rounding merges two distinct knots.
pub fn unit_knots(knots: &KnotVector) -> Result<KnotVector, ShapeProblem> {
    let (start, end) = knots.domain();
    if (start, end) == (0.0, 1.0) {
        return Ok(knots.clone());
    }
    let mapped = knots.to_unit_domain();
    KnotVector::try_new(knots.degree(), mapped.knots().to_vec())
        .map_err(|source: KnotError| ShapeProblem::UnitDomain { start, end, source })
}

/// A population of shapes of one type.
///
/// Built by [`crate::parse_population`] / [`crate::read_population`], which guarantee what
/// [`Population::validate`] checks, or in memory (then call `validate` before relying on
/// it; [`crate::write_population`] does).
#[derive(Debug, Clone, PartialEq)]
pub enum Population {
    /// B-spline curves.
    Curves(Vec<CurveShape>),
    /// Closed (periodic) B-spline curves: `"type": "curve"` with `"closed": true`.
    Closed(Vec<ClosedShape>),
    /// B-spline surfaces.
    Surfaces(Vec<SurfaceShape>),
    /// Point sets.
    Points(Vec<PointShape>),
}

impl Population {
    /// The type of its shapes.
    pub fn kind(&self) -> ShapeKind {
        match self {
            Population::Curves(_) | Population::Closed(_) => ShapeKind::Curve,
            Population::Surfaces(_) => ShapeKind::Surface,
            Population::Points(_) => ShapeKind::Points,
        }
    }

    /// Number of shapes.
    pub fn len(&self) -> usize {
        match self {
            Population::Curves(s) => s.len(),
            Population::Closed(s) => s.len(),
            Population::Surfaces(s) => s.len(),
            Population::Points(s) => s.len(),
        }
    }

    /// Whether there are no shapes (never so in a valid population).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Whether the shapes are closed curves.
    pub fn is_closed(&self) -> bool {
        matches!(self, Population::Closed(_))
    }

    /// The spatial dimension of the shapes (that of the first; 0 when there is none).
    pub fn dim(&self) -> usize {
        match self {
            Population::Curves(s) => s.first().map_or(0, CurveShape::dim),
            Population::Closed(s) => s.first().map_or(0, ClosedShape::dim),
            Population::Surfaces(s) => s.first().map_or(0, SurfaceShape::dim),
            Population::Points(s) => s.first().map_or(0, PointShape::dim),
        }
    }

    /// The name of shape `index`, if it exists and has one.
    pub fn name(&self, index: usize) -> Option<&str> {
        match self {
            Population::Curves(s) => s.get(index)?.name.as_deref(),
            Population::Closed(s) => s.get(index)?.name.as_deref(),
            Population::Surfaces(s) => s.get(index)?.name.as_deref(),
            Population::Points(s) => s.get(index)?.name.as_deref(),
        }
    }

    /// Checks what the types do not: at least one shape; one spatial dimension; curve,
    /// surface and reparameterization knots on `[0, 1]`; point sets as
    /// [`PointShape::check`] asks.
    ///
    /// # Errors
    /// The first violation, naming the shape and the field.
    pub fn validate(&self) -> Result<(), PopulationError> {
        if self.is_empty() {
            return Err(PopulationError::Empty);
        }
        let mut dims = DimensionCheck::default();
        let id = |index: usize| ShapeId::new(index, self.name(index));
        let field = |index: usize, field: &str, problem| PopulationError::Field {
            shape: id(index),
            field: field.to_owned(),
            problem: Box::new(problem),
        };
        match self {
            Population::Curves(shapes) => {
                for (i, s) in shapes.iter().enumerate() {
                    check_unit(s.curve.knots()).map_err(|p| field(i, "knots", p))?;
                    if let Some(r) = &s.reparam {
                        check_unit(r.knots()).map_err(|p| field(i, "reparam.knots", p))?;
                    }
                    dims.check(id(i), "control_points", s.dim())?;
                    check_magnitude(s.curve.control_flat(), s.dim(), None)
                        .map_err(|p| field(i, "control_points", p))?;
                }
            }
            Population::Closed(shapes) => {
                // Periodic knots are on [0, 1] by construction.
                for (i, s) in shapes.iter().enumerate() {
                    dims.check(id(i), "control_points", s.dim())?;
                }
            }
            Population::Surfaces(shapes) => {
                for (i, s) in shapes.iter().enumerate() {
                    check_unit(s.surface.knots_u()).map_err(|p| field(i, "knots[0]", p))?;
                    check_unit(s.surface.knots_v()).map_err(|p| field(i, "knots[1]", p))?;
                    if let Some(r) = &s.reparam {
                        check_unit(r.knots_u()).map_err(|p| field(i, "reparam.knots[0]", p))?;
                        check_unit(r.knots_v()).map_err(|p| field(i, "reparam.knots[1]", p))?;
                    }
                    dims.check(id(i), "control_points", s.dim())?;
                    let nv = s.surface.n_control().1;
                    check_magnitude(s.surface.control_flat(), s.dim(), Some(nv))
                        .map_err(|p| field(i, "control_points", p))?;
                }
            }
            Population::Points(shapes) => {
                for (i, s) in shapes.iter().enumerate() {
                    s.check().map_err(|(f, p)| field(i, f, p))?;
                    dims.check(id(i), "points", s.dim())?;
                }
            }
        }
        Ok(())
    }
}

/// Refuses knots whose domain is not exactly `[0, 1]`.
fn check_unit(knots: &KnotVector) -> Result<(), ShapeProblem> {
    match knots.domain() {
        (0.0, 1.0) => Ok(()),
        (start, end) => Err(ShapeProblem::NotUnitDomain { start, end }),
    }
}

/// Remembers the first shape's dimension and refuses shapes of another one.
#[derive(Default)]
pub(crate) struct DimensionCheck {
    first: Option<(ShapeId, usize)>,
}

impl DimensionCheck {
    /// Accepts the first shape's dimension; afterwards, refuses any other.
    pub(crate) fn check(
        &mut self,
        shape: ShapeId,
        field: &'static str,
        dim: usize,
    ) -> Result<(), PopulationError> {
        match &self.first {
            None => {
                self.first = Some((shape, dim));
                Ok(())
            }
            Some((_, expected)) if *expected == dim => Ok(()),
            Some((first, expected)) => Err(PopulationError::MixedDimensions {
                shape,
                field,
                found: dim,
                first: first.clone(),
                expected: *expected,
            }),
        }
    }
}

//! A model's frame for new shapes: each shape moved onto the model's mean, so that a shape
//! that arrives in its own pose is measured as the shapes the model was built from were.
//!
//! A model built with alignment measures shapes in the frame of generalized Procrustes:
//! every shape was moved (rotation and translation, and scale with `--scale`) onto the
//! mean, in the metric of the integrated squared distance. A new shape is moved the same
//! way, by one ordinary Procrustes fit onto the model's mean in that metric
//! ([`splinessm_covariance::align::fit_onto`]); with scale, onto the mean brought to size
//! 1, the size that generalized Procrustes gives its reference. A closed outline also gets
//! the mean's orientation and the start point that fits the mean best
//! ([`splinessm_covariance::closed_start`]). So a moved, turned (and, with scale, resized)
//! copy of a shape of the model gets that shape's scores.

use splinessm_covariance::align::{fit_onto, size, Metric, Similarity};
use splinessm_covariance::closed_start::started_onto;
use splinessm_covariance::common_closed_basis;
use splinessm_covariance::mass::{mass_band, mass_matrix};
use splinessm_covariance::model::ModelGeometry;
use splinessm_geometry::{
    common_basis_curves, common_basis_surfaces, compose_curve, compose_surface, BSplineCurve,
    BSplineSurface, ClosedCurve,
};

use crate::error::{Error, Result};
use crate::model::ShapeModel;
use crate::population::{
    check, ClosedShape, CurveShape, PointShape, Population, ShapeId, SurfaceShape,
};

/// How [`ShapeModel::project_with`] takes the shapes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ProjectOptions {
    /// Move each shape into the model's frame first ([`ShapeModel::to_frame`]): rigidly
    /// onto the model's mean, with scale where the model was aligned with scale, and for a
    /// closed outline with the mean's orientation and the best start point. Off by
    /// default: the shapes are taken as they are.
    pub align: bool,
}

impl ShapeModel {
    /// The scores of `population` on the model as [`ShapeModel::project`] gives them,
    /// after moving each shape into the model's frame where `options.align` says so.
    ///
    /// ```
    /// use splinessm::{AlignOptions, ModelOptions, ProjectOptions, ShapeModel};
    /// let pop = splinessm::example("line-bump", None)?;
    /// let options = ModelOptions { align: Some(AlignOptions::default()), ..Default::default() };
    /// let model = ShapeModel::fit(&pop, &options)?;
    /// // The shapes as given, in their own poses, get the model's scores back.
    /// let scores = model.project_with(&pop, &ProjectOptions { align: true })?;
    /// for (a, b) in scores.scores.iter().zip(&model.scores) {
    ///     assert!(a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-8));
    /// }
    /// # Ok::<(), splinessm::Error>(())
    /// ```
    ///
    /// # Errors
    /// As [`ShapeModel::project`] and [`ShapeModel::to_frame`].
    pub fn project_with(
        &self,
        population: &Population,
        options: &ProjectOptions,
    ) -> Result<crate::Scores> {
        if options.align {
            self.project(&self.to_frame(population)?)
        } else {
            self.project(population)
        }
    }

    /// Each shape of `population` moved onto the model's mean (see the module docs):
    /// rotation and translation, scale where the model was aligned with scale
    /// ([`crate::Provenance::scaled`]); a closed outline is reversed to the mean's
    /// orientation where it runs the other way and, where it has no reparameterization and
    /// the model's outlines had their starts chosen (by the alignment,
    /// [`crate::Provenance::free_start`], or by the optimizer), started at the point that
    /// fits the mean best. Reparameterized shapes are moved through their exact composition `S_i(R_i)`
    /// and keep their `R_i`; names are kept.
    ///
    /// # Errors
    /// [`Error::Invalid`] naming the shape for a shape of another kind or dimension than
    /// the model's, landmarks that do not match the model's, or a reparameterized closed
    /// outline (whose start is its `R_i`'s); [`Error::Population`] for a population that is
    /// not valid.
    pub fn to_frame(&self, population: &Population) -> Result<Population> {
        self.to_frame_sized(population, self.provenance.scaled, true)
    }

    /// [`ShapeModel::to_frame`] with or without scale, onto the mean at size 1 (`unit`,
    /// generalized Procrustes' reference) or at its own size.
    fn to_frame_sized(
        &self,
        population: &Population,
        scale: bool,
        unit: bool,
    ) -> Result<Population> {
        check(population)?;
        let target = Target { scale, unit };
        let wrong_kind = || {
            Error::Invalid(format!(
                "the model is of {}s, but the population holds {}s",
                self.kind_name(),
                population.kind().as_str()
            ))
        };
        let at = |i: usize, name: &Option<String>, e: Error| {
            Error::Invalid(format!("{}: {e}", ShapeId::new(i, name.as_deref())))
        };
        Ok(match (&self.geometry, population) {
            (ModelGeometry::Curves { mean, .. }, Population::Curves(shapes)) => Population::Curves(
                shapes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| {
                        let plain = match &s.reparam {
                            None => s.curve.clone(),
                            Some(r) => compose_curve(&s.curve, r)
                                .map_err(|e| at(i, &s.name, Error::Invalid(e.to_string())))?,
                        };
                        let m =
                            curve_motion(&plain, mean, target).map_err(|e| at(i, &s.name, e))?;
                        let curve = BSplineCurve::from_flat(
                            s.curve.knots().clone(),
                            s.curve.dim(),
                            m.apply(s.curve.control_flat()),
                        )?;
                        Ok(CurveShape::new(s.name.clone(), curve, s.reparam.clone())?)
                    })
                    .collect::<Result<_>>()?,
            ),
            (ModelGeometry::Surfaces { mean, .. }, Population::Surfaces(shapes)) => {
                Population::Surfaces(
                    shapes
                        .iter()
                        .enumerate()
                        .map(|(i, s)| {
                            let plain = match &s.reparam {
                                None => s.surface.clone(),
                                Some(r) => compose_surface(&s.surface, r)
                                    .map_err(|e| at(i, &s.name, Error::Invalid(e.to_string())))?,
                            };
                            let m = surface_motion(&plain, mean, target)
                                .map_err(|e| at(i, &s.name, e))?;
                            let f = &s.surface;
                            let (nu, nv) = f.n_control();
                            let surface = BSplineSurface::from_flat(
                                f.knots_u().clone(),
                                f.knots_v().clone(),
                                f.dim(),
                                nu,
                                nv,
                                m.apply(f.control_flat()),
                            )?;
                            Ok(SurfaceShape::new(
                                s.name.clone(),
                                surface,
                                s.reparam.clone(),
                            )?)
                        })
                        .collect::<Result<_>>()?,
                )
            }
            (ModelGeometry::Closed { mean, .. }, Population::Closed(shapes)) => {
                Population::Closed(
                    shapes
                        .iter()
                        .enumerate()
                        .map(|(i, s)| {
                            // A reparameterized outline as its composition, read from the
                            // model's origin.
                            let origin = self.provenance.closed_origin.unwrap_or(0.0);
                            let plain =
                                closed_at(&s.curve, s.reparam.as_ref(), origin, mean.degree())
                                    .map_err(|e| at(i, &s.name, e))?;
                            // A plain outline starts wherever it was traced: where the
                            // model's outlines have chosen starts (aligned with free starts,
                            // or optimized), it is started at its best point; an
                            // outline with R_i starts where R_i says.
                            let search = s.reparam.is_none()
                                && (self.provenance.free_start
                                    || self.provenance.closed_origin.is_some());
                            let curve = closed_into_frame(&plain, mean, target, search)
                                .map_err(|e| at(i, &s.name, e))?;
                            // Read from the model's origin, the outline is given back
                            // as the curve it is there, started at -origin: projected
                            // again it is read where it lies now.
                            let reparam = match origin {
                                0.0 => None,
                                o => Some(
                                    splinessm_geometry::ClosedReparam::shifted(1, 2, -o)
                                        .map_err(|e| Error::Invalid(e.to_string()))?,
                                ),
                            };
                            Ok(ClosedShape {
                                name: s.name.clone(),
                                curve,
                                reparam,
                            })
                        })
                        .collect::<Result<_>>()?,
                )
            }
            (ModelGeometry::Points { dim, mean, .. }, Population::Points(sets)) => {
                let n = mean.len() / dim;
                Population::Points(
                    sets.iter()
                        .enumerate()
                        .map(|(i, s)| {
                            if s.points.len() != n || s.dim() != *dim {
                                return Err(Error::Invalid(format!(
                                    "{}: field \"points\": {} landmarks of dimension {}, but \
                                     the model has {n} of dimension {dim}: landmarks \
                                     correspond one to one",
                                    ShapeId::new(i, s.name.as_deref()),
                                    s.points.len(),
                                    s.dim()
                                )));
                            }
                            let flat = s.points.concat();
                            let metric = Metric::landmarks(n);
                            let m = motion_onto(&flat, mean, *dim, &metric, target)?;
                            Ok(PointShape {
                                name: s.name.clone(),
                                points: m.apply(&flat).chunks(*dim).map(<[f64]>::to_vec).collect(),
                                grid: s.grid,
                            })
                        })
                        .collect::<Result<_>>()?,
                )
            }
            _ => return Err(wrong_kind()),
        })
    }
}

/// `population` aligned onto the first shape of `reference` (a shape file's, taken as it
/// is: it does not move), rigidly, and with scale where `scale` says so: the model's frame
/// of [`ShapeModel::to_frame`] with that shape as the mean (closed outlines also take its
/// orientation and their best start point). Names are kept.
///
/// ```
/// let pop = splinessm::example("line-bump", None)?;
/// let onto = splinessm::align_onto(&pop, &pop, false)?;
/// assert_eq!(onto.len(), 4);
/// # Ok::<(), splinessm::Error>(())
/// ```
///
/// # Errors
/// As [`ShapeModel::to_frame`]; [`Error::Invalid`] for an empty reference or one of
/// another kind.
pub fn align_onto(
    population: &Population,
    reference: &Population,
    scale: bool,
) -> Result<Population> {
    check(reference)?;
    let geometry = match reference {
        Population::Curves(c) => ModelGeometry::Curves {
            mean: match &c[0].reparam {
                None => c[0].curve.clone(),
                Some(r) => compose_curve(&c[0].curve, r)
                    .map_err(|e| Error::Invalid(format!("the reference shape: {e}")))?,
            },
            modes: Vec::new(),
        },
        Population::Surfaces(c) => ModelGeometry::Surfaces {
            mean: match &c[0].reparam {
                None => c[0].surface.clone(),
                Some(r) => compose_surface(&c[0].surface, r)
                    .map_err(|e| Error::Invalid(format!("the reference shape: {e}")))?,
            },
            modes: Vec::new(),
        },
        Population::Closed(c) => {
            if c[0].reparam.is_some() {
                return Err(Error::Invalid(
                    "the reference shape is a reparameterized closed outline: give it \
                     without its reparameterization"
                        .into(),
                ));
            }
            ModelGeometry::Closed {
                mean: c[0].curve.clone(),
                modes: Vec::new(),
            }
        }
        Population::Points(p) => ModelGeometry::Points {
            dim: p[0].dim(),
            grid: p[0].grid,
            mean: p[0].points.concat(),
            modes: Vec::new(),
        },
    };
    let provenance = crate::Provenance {
        formulation: "I".into(),
        method: if matches!(reference, Population::Points(_)) {
            "discrete".into()
        } else {
            "analytic".into()
        },
        points: None,
        quadrature_error_estimate: None,
        quadrature_tolerance: None,
        warnings: Vec::new(),
        n_shapes: 1,
        aligned: true,
        align_iterations: None,
        scaled: false,
        closed_origin: None,
        free_start: true,
        splinessm_version: env!("CARGO_PKG_VERSION").into(),
    };
    let frame = ShapeModel::from_parts(provenance, Vec::new(), Vec::new(), Vec::new(), geometry);
    // The reference as it is: no size-1 target, its own size.
    frame.to_frame_sized(population, scale, false)
}

/// A population of closed outlines of which some are reparameterized, as the plain closed
/// outlines `F_i(v) = C_i(R_i(v + o))` read from one origin `o` where no piece of any
/// outline ends ([`splinessm_geometry::compose_closed`]), all of the degree `p d` of the
/// compositions (a plain outline is composed with the shift `R(u) = u` of degree `d`,
/// which raises its degree exactly), and `o`; `(None, None)` for any other population.
///
/// # Errors
/// [`Error::Invalid`] naming the shape whose composition fails, or whose degree the
/// compositions' is no multiple of.
pub(crate) fn closed_composed(
    population: &Population,
) -> Result<(Option<Population>, Option<f64>)> {
    let Population::Closed(shapes) = population else {
        return Ok((None, None));
    };
    let Some(first) = shapes.iter().position(|s| s.reparam.is_some()) else {
        return Ok((None, None));
    };
    let degree = composed_degree(&shapes[first].curve, shapes[first].reparam.as_ref());
    let mut breaks = Vec::new();
    for (i, s) in shapes.iter().enumerate() {
        let r = lift(&s.curve, s.reparam.as_ref(), degree)
            .map_err(|e| at_shape(i, s.name.as_deref(), e))?;
        breaks.extend(splinessm_geometry::closed_composed_breaks(
            &s.curve,
            r.as_ref()
                .unwrap_or_else(|| s.reparam.as_ref().expect("a lift or a reparameterization")),
        ));
    }
    let origin = splinessm_geometry::closed_origin(&breaks);
    Ok((
        Some(Population::Closed(
            shapes
                .iter()
                .enumerate()
                .map(|(i, s)| {
                    Ok(ClosedShape {
                        name: s.name.clone(),
                        curve: closed_at(&s.curve, s.reparam.as_ref(), origin, degree)
                            .map_err(|e| at_shape(i, s.name.as_deref(), e))?,
                        reparam: None,
                    })
                })
                .collect::<Result<_>>()?,
        )),
        Some(origin),
    ))
}

/// The degree of `C(R)`: `p d`, `p` without `R`.
fn composed_degree(
    curve: &ClosedCurve,
    reparam: Option<&splinessm_geometry::ClosedReparam>,
) -> usize {
    curve.degree() * reparam.map_or(1, |r| r.degree())
}

/// Where `C` (with `R`, if it only shifts) must be composed to reach `degree`: the shift
/// `R(u) = u + sigma` of degree `degree / p` (`None` where `R` gets there itself or no
/// change of degree is needed).
///
/// # Errors
/// [`Error::Invalid`] for a degree that no composition reaches.
fn lift(
    curve: &ClosedCurve,
    reparam: Option<&splinessm_geometry::ClosedReparam>,
    degree: usize,
) -> Result<Option<splinessm_geometry::ClosedReparam>> {
    let p = curve.degree();
    let shift_only = reparam.is_none_or(|r| r.coefficients().iter().all(|c| *c == 0.0));
    if !shift_only {
        if composed_degree(curve, reparam) != degree {
            return Err(Error::Invalid(format!(
                "field \"reparameterization\": C(R) has degree {}, but the model's outlines \
                 have degree {degree}: outlines of one model need one degree and \
                 reparameterizations of one degree",
                composed_degree(curve, reparam)
            )));
        }
        return Ok(None);
    }
    if !degree.is_multiple_of(p) {
        return Err(Error::Invalid(format!(
            "field \"degree\": an outline of degree {p} cannot be written with the model's \
             degree {degree}"
        )));
    }
    let d = degree / p;
    let sigma = reparam.map_or(0.0, |r| r.shift());
    Ok(Some(
        splinessm_geometry::ClosedReparam::shifted(d, d + 1, sigma)
            .map_err(|e| Error::Invalid(e.to_string()))?,
    ))
}

/// `C(R(v + origin))` (`C(v + origin)` without `R`) as a plain closed curve of `degree`,
/// exactly: a shift alone keeps the curve's degree where that is `degree` (the curve
/// started elsewhere), and is composed to reach it otherwise.
///
/// # Errors
/// [`Error::Invalid`] for a composition that fails or a degree it cannot reach.
pub(crate) fn closed_at(
    curve: &ClosedCurve,
    reparam: Option<&splinessm_geometry::ClosedReparam>,
    origin: f64,
    degree: usize,
) -> Result<ClosedCurve> {
    let shift_only = reparam.is_none_or(|r| r.coefficients().iter().all(|c| *c == 0.0));
    if shift_only && curve.degree() == degree {
        let s = (origin + reparam.map_or(0.0, |r| r.shift())).rem_euclid(1.0);
        return if s == 0.0 || s >= 1.0 {
            Ok(curve.clone())
        } else {
            curve
                .shifted(s)
                .map_err(|e| Error::Invalid(format!("field \"knots\": {e}")))
        };
    }
    let lifted = lift(curve, reparam, degree)?;
    let r = lifted
        .as_ref()
        .or(reparam)
        .expect("a lift or a reparameterization");
    splinessm_geometry::compose_closed(curve, r, origin)
        .map_err(|e| Error::Invalid(format!("field \"reparameterization\": {e}")))
}

fn at_shape(i: usize, name: Option<&str>, e: Error) -> Error {
    Error::Invalid(format!("{}: {e}", ShapeId::new(i, name)))
}

/// How a shape is fitted onto the frame's mean.
#[derive(Debug, Clone, Copy)]
struct Target {
    /// With scale.
    scale: bool,
    /// Onto the mean brought to size 1 (generalized Procrustes' reference), not at its
    /// own size.
    unit: bool,
}

/// The motion of `shape` onto `target` in `metric`; with scale onto the target brought
/// to size 1 (generalized Procrustes' reference).
fn motion_onto(
    shape: &[f64],
    onto: &[f64],
    dim: usize,
    metric: &Metric,
    how: Target,
) -> Result<Similarity> {
    let mut target = onto.to_vec();
    let scale = how.scale;
    if scale && how.unit {
        let s = size(&target, dim, metric);
        if s > 0.0 {
            target.iter_mut().for_each(|x| *x /= s);
        }
    }
    Ok(fit_onto(shape, &target, dim, metric, scale)?)
}

/// The motion of a curve onto the model's mean, on their common basis.
fn curve_motion(curve: &BSplineCurve, mean: &BSplineCurve, scale: Target) -> Result<Similarity> {
    if curve.dim() != mean.dim() {
        return Err(dimension(curve.dim(), mean.dim()));
    }
    let pair = common_basis_curves(&[mean.clone(), curve.clone()]).map_err(|e| {
        Error::Invalid(format!(
            "field \"knots\": {e}: a shape is moved onto the model's mean on their common \
             parameter domain"
        ))
    })?;
    let metric = Metric::band(mass_band(pair[0].knots()));
    motion_onto(
        pair[1].control_flat(),
        pair[0].control_flat(),
        mean.dim(),
        &metric,
        scale,
    )
}

/// The motion of a surface onto the model's mean, on their common basis.
fn surface_motion(
    surface: &BSplineSurface,
    mean: &BSplineSurface,
    scale: Target,
) -> Result<Similarity> {
    if surface.dim() != mean.dim() {
        return Err(dimension(surface.dim(), mean.dim()));
    }
    let pair = common_basis_surfaces(&[mean.clone(), surface.clone()]).map_err(|e| {
        Error::Invalid(format!(
            "field \"knots\": {e}: a shape is moved onto the model's mean on their common \
             parameter domain"
        ))
    })?;
    let metric = Metric::surface(
        mass_matrix(pair[0].knots_u())?,
        mass_matrix(pair[0].knots_v())?,
    );
    motion_onto(
        pair[1].control_flat(),
        pair[0].control_flat(),
        mean.dim(),
        &metric,
        scale,
    )
}

/// A closed outline in the frame of a model whose mean is `mean`: the mean's orientation,
/// the start that fits the mean best, then the motion onto it.
fn closed_into_frame(
    curve: &ClosedCurve,
    mean: &ClosedCurve,
    scale: Target,
    free_start: bool,
) -> Result<ClosedCurve> {
    if curve.dim() != mean.dim() {
        return Err(dimension(curve.dim(), mean.dim()));
    }
    let mut curve = curve.clone();
    if let (Some(a), Some(b)) = (curve.signed_area(), mean.signed_area()) {
        if a * b < 0.0 {
            curve = curve.reversed();
        }
    }
    let curve = if free_start {
        started_onto(&curve, mean)?
    } else {
        curve
    };
    let pair = common_closed_basis(&[mean.clone(), curve.clone()])?;
    let metric = Metric::band(mass_band(pair[0].to_open().knots()));
    let m = motion_onto(
        pair[1].to_open().control_flat(),
        pair[0].to_open().control_flat(),
        mean.dim(),
        &metric,
        scale,
    )?;
    ClosedCurve::from_flat(
        curve.knots().clone(),
        curve.dim(),
        m.apply(curve.control_flat()),
    )
    .map_err(|e| Error::Invalid(e.to_string()))
}

fn dimension(dim: usize, model: usize) -> Error {
    Error::Invalid(format!(
        "field \"control_points\": points of dimension {dim}, but the model's shapes have \
         dimension {model}"
    ))
}

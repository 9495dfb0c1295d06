//! Generalized Procrustes alignment of a population, written out as a population.

pub use splinessm_covariance::align::{AlignOptions, Reference, Similarity};
use splinessm_covariance::model::{align_curves, align_points, align_surfaces, surface_motions};
use splinessm_covariance::sampled_align::{closed_motions, curve_motions};
use splinessm_geometry::{BSplineCurve, BSplineSurface, ClosedCurve};

use crate::error::{Error, Result};
use crate::population::{shapes, CurveShape, PointShape, Population, Shapes, SurfaceShape};

/// The population after Procrustes alignment (rotation and translation, and scale with
/// `options.scale`), minimizing the integrated squared distance between the continuous
/// shapes (the mass-matrix metric of their common basis; the plain landmark distance for
/// points). `options.reference` chooses generalized Procrustes to the iterated mean
/// ([`Reference::Mean`], the default) or one fit of every shape onto the first
/// ([`Reference::First`]). Curves and surfaces come back on their common basis, with their
/// names; the first shape fixes the orientation (it is only translated, and scaled with
/// `options.scale` and the mean as reference), so aligning an aligned population leaves
/// it as it is.
///
/// Closed outlines are first brought to one orientation ([`AlignOptions::orientation`])
/// and, with [`AlignOptions::free_start`] (the default), each outline's start point is
/// chosen with its rotation, so that the alignment does not depend on where each outline
/// starts: the outline started at `s_i` is `C_i(u + s_i)`, exactly
/// ([`splinessm_covariance::closed_start`]).
///
/// Reparameterized shapes are aligned through the samples of `S_i(R_i(u))` on a Gauss
/// rule exact for their products (`p d + 1` points per span of the inverse-mapped breaks,
/// eq. 45; [`splinessm_covariance::sampled_align`]; surfaces through their exact
/// composition, eq. 38-41), and each motion is applied to the control points of `S_i`,
/// which moves `S_i(R_i(u))` by it (`R_i` acts on the parameter, the motion on the
/// points). Such shapes come back on their own knots with their reparameterizations kept;
/// a reparameterized closed outline keeps the start its `R_i` gives it.
///
/// # Errors
/// [`Error::Covariance`] from the composition (a surface whose `S_i(R_i)` is no
/// tensor-product B-spline), the orientation (outlines of both orientations under
/// [`splinessm_covariance::closed_start::Orientation::Keep`]) or the alignment.
///
/// ```
/// use splinessm::{align, AlignOptions};
/// let pop = splinessm::example("line-bump", None)?;
/// let aligned = align(&pop, &AlignOptions::default())?;
/// assert_eq!(aligned.len(), pop.len());
/// assert_eq!(aligned.name(0), pop.name(0));
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn align(population: &Population, options: &AlignOptions) -> Result<Population> {
    Ok(align_counted(population, options)?.0)
}

/// [`align`] with the number of Procrustes iterations.
pub fn align_counted(
    population: &Population,
    options: &AlignOptions,
) -> Result<(Population, usize)> {
    let report = align_report(population, options)?;
    Ok((report.population, report.iterations))
}

/// A population after [`align_report`], with what the alignment did.
#[derive(Debug, Clone)]
pub struct Alignment {
    /// The aligned population.
    pub population: Population,
    /// Procrustes iterations done.
    pub iterations: usize,
    /// The closed outlines reversed to the population's orientation
    /// ([`AlignOptions::orientation`]).
    pub reversed: Vec<usize>,
}

impl Alignment {
    /// What the user should be told of the alignment besides the shapes (outlines
    /// reversed), one line each.
    pub fn notes(&self) -> Vec<String> {
        reversal_note(&self.population, &self.reversed)
            .into_iter()
            .collect()
    }
}

/// The note that names the closed outlines reversed to one orientation, if any.
pub(crate) fn reversal_note(population: &Population, reversed: &[usize]) -> Option<String> {
    if reversed.is_empty() {
        return None;
    }
    let shown: Vec<String> = reversed
        .iter()
        .take(5)
        .map(|&i| crate::population::ShapeId::new(i, population.name(i)).to_string())
        .collect();
    let more = reversed.len().saturating_sub(5);
    Some(format!(
        "{} of {} closed outlines ran the other way round and were reversed to the others' \
         orientation ({}{}); --orientation keep refuses mixed orientations instead",
        reversed.len(),
        population.len(),
        shown.join(", "),
        if more > 0 {
            format!(" and {more} more")
        } else {
            String::new()
        }
    ))
}

/// [`align`] with the number of Procrustes iterations and the outlines reversed.
///
/// Coordinates far from 1 in magnitude (below `1e-50` or above `1e50`) are aligned on the
/// population scaled by a power of two, which is exact, and scaled back: the squared
/// distances of shapes of size 1e-200 underflow float64, and their alignment came back as
/// zeros. With scale and the mean as reference the result does not depend on the input's
/// size (the mean is brought to size 1), and it is not scaled back.
///
/// # Errors
/// As [`align`].
pub fn align_report(population: &Population, options: &AlignOptions) -> Result<Alignment> {
    crate::population::check(population)?;
    let top = crate::population::largest_coordinate(population);
    let (aligned, iterations, reversed) = if top > 0.0 && !(1e-50..=1e50).contains(&top) {
        let e = top.log2().round() as i32;
        let down = scaled(population, 2f64.powi(-e))?;
        let (aligned, iterations, reversed) = align_unscaled(&down, options)?;
        if options.scale && options.reference == Reference::Mean {
            (aligned, iterations, reversed)
        } else {
            (scaled(&aligned, 2f64.powi(e))?, iterations, reversed)
        }
    } else {
        align_unscaled(population, options)?
    };
    Ok(Alignment {
        population: aligned,
        iterations,
        reversed,
    })
}

/// `population` with every coordinate multiplied by `factor` (a power of two: exact).
fn scaled(population: &Population, factor: f64) -> Result<Population> {
    let times = |src: &[f64], dst: &mut [f64]| {
        dst.iter_mut().zip(src).for_each(|(d, s)| *d = s * factor);
    };
    Ok(match population {
        Population::Curves(c) => Population::Curves(
            c.iter()
                .map(|s| {
                    let curve = s.curve.map_control(s.curve.dim(), times)?;
                    Ok(CurveShape::new(s.name.clone(), curve, s.reparam.clone())?)
                })
                .collect::<Result<_>>()?,
        ),
        Population::Surfaces(c) => Population::Surfaces(
            c.iter()
                .map(|s| {
                    let f = &s.surface;
                    let (nu, nv) = f.n_control();
                    let control = f.control_flat().iter().map(|x| x * factor).collect();
                    let surface = splinessm_geometry::BSplineSurface::from_flat(
                        f.knots_u().clone(),
                        f.knots_v().clone(),
                        f.dim(),
                        nu,
                        nv,
                        control,
                    )?;
                    Ok(SurfaceShape::new(
                        s.name.clone(),
                        surface,
                        s.reparam.clone(),
                    )?)
                })
                .collect::<Result<_>>()?,
        ),
        Population::Closed(c) => Population::Closed(
            c.iter()
                .map(|s| {
                    let control = s.curve.control_flat().iter().map(|x| x * factor).collect();
                    let curve = splinessm_geometry::ClosedCurve::from_flat(
                        s.curve.knots().clone(),
                        s.curve.dim(),
                        control,
                    )
                    .map_err(|e| Error::Invalid(e.to_string()))?;
                    Ok(crate::population::ClosedShape {
                        name: s.name.clone(),
                        curve,
                        reparam: s.reparam.clone(),
                    })
                })
                .collect::<Result<_>>()?,
        ),
        Population::Points(p) => Population::Points(
            p.iter()
                .map(|s| PointShape {
                    name: s.name.clone(),
                    points: s
                        .points
                        .iter()
                        .map(|q| q.iter().map(|x| x * factor).collect())
                        .collect(),
                    grid: s.grid,
                })
                .collect(),
        ),
    })
}

/// [`align_report`] without the scaling: the population, the iterations and the closed
/// outlines reversed.
fn align_unscaled(
    population: &Population,
    options: &AlignOptions,
) -> Result<(Population, usize, Vec<usize>)> {
    let names = crate::population::names(population);
    let shapes = shapes(population)?;
    Ok(match shapes {
        Shapes::Curves(p) if p.is_reparameterized() => {
            let (motions, iterations) = curve_motions(p.curves(), p.reparams(), options)?;
            let shapes = p
                .curves()
                .iter()
                .zip(p.reparams())
                .zip(motions.iter().zip(names))
                .map(|((c, r), (m, name))| {
                    let moved = BSplineCurve::from_flat(
                        c.knots().clone(),
                        c.dim(),
                        m.apply(c.control_flat()),
                    )?;
                    Ok(CurveShape::new(name, moved, r.clone())?)
                })
                .collect::<Result<_>>()?;
            (Population::Curves(shapes), iterations, Vec::new())
        }
        Shapes::Surfaces(p) if p.is_reparameterized() => {
            let (motions, iterations) = surface_motions(&p, options)?;
            let shapes = p
                .surfaces()
                .iter()
                .zip(p.reparams())
                .zip(motions.iter().zip(names))
                .map(|((s, r), (m, name))| {
                    let (nu, nv) = s.n_control();
                    let moved = BSplineSurface::from_flat(
                        s.knots_u().clone(),
                        s.knots_v().clone(),
                        s.dim(),
                        nu,
                        nv,
                        m.apply(s.control_flat()),
                    )?;
                    Ok(SurfaceShape::new(name, moved, r.clone())?)
                })
                .collect::<Result<_>>()?;
            (Population::Surfaces(shapes), iterations, Vec::new())
        }
        Shapes::Curves(p) => {
            let (curves, iterations) = align_curves(p.curves().to_vec(), options)?;
            let shapes = curves
                .into_iter()
                .zip(names)
                .map(|(c, name)| CurveShape::new(name, c, None))
                .collect::<Result<_, _>>()?;
            (Population::Curves(shapes), iterations, Vec::new())
        }
        Shapes::Closed(p) if p.is_reparameterized() => {
            // The starts are the reparameterizations' (their shifts): only the motions.
            let (motions, iterations) = closed_motions(p.curves(), p.reparams(), options)?;
            let shapes = p
                .curves()
                .iter()
                .zip(p.reparams())
                .zip(motions.iter().zip(names))
                .map(|((c, r), (m, name))| {
                    let curve = ClosedCurve::from_flat(
                        c.knots().clone(),
                        c.dim(),
                        m.apply(c.control_flat()),
                    )
                    .map_err(|e| Error::Invalid(e.to_string()))?;
                    Ok(crate::population::ClosedShape {
                        name,
                        curve,
                        reparam: r.clone(),
                    })
                })
                .collect::<Result<_>>()?;
            (Population::Closed(shapes), iterations, Vec::new())
        }
        Shapes::Closed(p) => {
            let aligned = splinessm_covariance::align_closed(p.curves().to_vec(), options)?;
            let shapes = aligned
                .curves
                .into_iter()
                .zip(names)
                .map(|(curve, name)| crate::population::ClosedShape {
                    name,
                    curve,
                    reparam: None,
                })
                .collect();
            (
                Population::Closed(shapes),
                aligned.iterations,
                aligned.reversed,
            )
        }
        Shapes::Surfaces(p) => {
            let (surfaces, iterations) = align_surfaces(p.surfaces().to_vec(), options)?;
            let shapes = surfaces
                .into_iter()
                .zip(names)
                .map(|(s, name)| SurfaceShape::new(name, s, None))
                .collect::<Result<_, _>>()?;
            (Population::Surfaces(shapes), iterations, Vec::new())
        }
        Shapes::Points(p) => {
            let (aligned, iterations) = align_points(&p, options)?;
            let dim = aligned.dim();
            let shapes = aligned
                .shapes()
                .iter()
                .zip(names)
                .map(|(s, name)| PointShape {
                    name,
                    points: s.chunks(dim).map(<[f64]>::to_vec).collect(),
                    grid: aligned.grid(),
                })
                .collect();
            (Population::Points(shapes), iterations, Vec::new())
        }
    })
}

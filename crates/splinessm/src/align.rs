//! Generalized Procrustes alignment of a population, written out as a population.

pub use splinessm_covariance::align::AlignOptions;
use splinessm_covariance::model::{align_curves, align_points, align_surfaces};

use crate::error::{Error, Result};
use crate::population::{shapes, CurveShape, PointShape, Population, Shapes, SurfaceShape};

/// The population after generalized Procrustes alignment (rotation and translation, and
/// scale with `options.scale`), minimizing the integrated squared distance between the
/// continuous shapes (the mass-matrix metric of their common basis; the plain landmark
/// distance for points). Curves and surfaces come back on their common basis, with their
/// names; the first shape fixes the orientation (it is only translated, and scaled with
/// `options.scale`), so aligning an aligned population leaves it as it is.
///
/// # Errors
/// [`Error::Invalid`] for reparameterized shapes (align their samples instead);
/// [`Error::Covariance`] from the alignment.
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
    let names = crate::population::names(population);
    let shapes = shapes(population)?;
    Ok(match shapes {
        Shapes::Curves(p) => {
            if p.is_reparameterized() {
                return Err(reparameterized());
            }
            let (curves, iterations) = align_curves(p.curves().to_vec(), options)?;
            let shapes = curves
                .into_iter()
                .zip(names)
                .map(|(c, name)| CurveShape::new(name, c, None))
                .collect::<Result<_, _>>()?;
            (Population::Curves(shapes), iterations)
        }
        Shapes::Closed(p) => {
            if p.is_reparameterized() {
                return Err(reparameterized());
            }
            let (curves, iterations) =
                splinessm_covariance::align_closed(p.curves().to_vec(), options)?;
            let shapes = curves
                .into_iter()
                .zip(names)
                .map(|(curve, name)| crate::population::ClosedShape {
                    name,
                    curve,
                    reparam: None,
                })
                .collect();
            (Population::Closed(shapes), iterations)
        }
        Shapes::Surfaces(p) => {
            if p.is_reparameterized() {
                return Err(reparameterized());
            }
            let (surfaces, iterations) = align_surfaces(p.surfaces().to_vec(), options)?;
            let shapes = surfaces
                .into_iter()
                .zip(names)
                .map(|(s, name)| SurfaceShape::new(name, s, None))
                .collect::<Result<_, _>>()?;
            (Population::Surfaces(shapes), iterations)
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
            (Population::Points(shapes), iterations)
        }
    })
}

fn reparameterized() -> Error {
    Error::Invalid(
        "alignment of reparameterized shapes is not supported: align their samples".into(),
    )
}

//! The paper's example populations as populations of the facade, named as the command line
//! names them.

use splinessm_paper::{line_bump, plane_bump, quarter_circle_points_population};
pub use splinessm_paper::{ExampleName, SamplingScheme};

use crate::error::{Error, Result};
use crate::population::{CurveShape, PointShape, Population, SurfaceShape};

/// The example population `name`: the quarter circles of eq. 49 sampled by `scheme` with
/// `count` points each (default 16), the line-bump curves of Fig. 9 or the plane-bump
/// surfaces of Fig. 6 (`count` shapes, default 4). Shapes are named `arc-1-angle`,
/// `line-bump-1`, `plane-bump-1`, ...
///
/// # Errors
/// [`Error::Example`] for a count the example cannot take.
///
/// ```
/// use splinessm::{example_population, ExampleName, SamplingScheme};
/// let pop = example_population(ExampleName::PlaneBump, Some(3), SamplingScheme::Angle)?;
/// assert_eq!(pop.len(), 3);
/// assert_eq!(pop.dim(), 3);
/// # Ok::<(), splinessm::Error>(())
/// ```
pub fn example_population(
    name: ExampleName,
    count: Option<usize>,
    scheme: SamplingScheme,
) -> Result<Population> {
    Ok(match name {
        ExampleName::QuarterCircles => {
            let sets = quarter_circle_points_population(scheme, count.unwrap_or(16))?;
            Population::Points(
                sets.shapes
                    .iter()
                    .enumerate()
                    .map(|(i, s)| PointShape {
                        name: Some(format!("arc-{}-{}", i + 1, scheme.name())),
                        points: s.chunks(sets.dim).map(<[f64]>::to_vec).collect(),
                        grid: None,
                    })
                    .collect(),
            )
        }
        ExampleName::LineBump => Population::Curves(
            line_bump(count.unwrap_or(4))?
                .into_iter()
                .enumerate()
                .map(|(i, c)| CurveShape::new(Some(format!("line-bump-{}", i + 1)), c, None))
                .collect::<Result<_, _>>()?,
        ),
        ExampleName::PlaneBump => Population::Surfaces(
            plane_bump(count.unwrap_or(4))?
                .into_iter()
                .enumerate()
                .map(|(i, s)| SurfaceShape::new(Some(format!("plane-bump-{}", i + 1)), s, None))
                .collect::<Result<_, _>>()?,
        ),
    })
}

/// [`example_population`] by name (`quarter-circles`, `line-bump`, `plane-bump`), the
/// quarter circles sampled by angle.
pub(crate) fn example(name: &str, count: Option<usize>) -> Result<Population> {
    let name: ExampleName = name.parse().map_err(Error::Example)?;
    example_population(name, count, SamplingScheme::Angle)
}

//! Writing a population file: the format that [`crate::parse_population`] reads, one shape
//! per line, numbers with full round-trip precision (shortest representation that reads
//! back to the same `f64`).

use std::io::Write;

use serde::Serialize;

use crate::closed::ClosedShape;
use crate::error::PopulationError;
use crate::population::{CurveShape, PointShape, Population, SurfaceShape};

/// One shape as written, `"type"` first.
#[derive(Serialize)]
#[serde(tag = "type", rename_all = "lowercase")]
enum ShapeOut<'a> {
    Curve {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<&'a str>,
        #[serde(skip_serializing_if = "std::ops::Not::not")]
        closed: bool,
        degree: usize,
        knots: &'a [f64],
        control_points: Vec<&'a [f64]>,
        #[serde(skip_serializing_if = "Option::is_none")]
        reparam: Option<CurveReparamOut<'a>>,
    },
    Surface {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<&'a str>,
        degree: [usize; 2],
        knots: [&'a [f64]; 2],
        control_points: Vec<Vec<&'a [f64]>>,
        #[serde(skip_serializing_if = "Option::is_none")]
        reparam: Option<SurfaceReparamOut<'a>>,
    },
    Points {
        #[serde(skip_serializing_if = "Option::is_none")]
        name: Option<&'a str>,
        points: &'a [Vec<f64>],
        #[serde(skip_serializing_if = "Option::is_none")]
        grid: Option<[usize; 2]>,
    },
}

#[derive(Serialize)]
struct CurveReparamOut<'a> {
    degree: usize,
    knots: &'a [f64],
    coefficients: &'a [f64],
    #[serde(skip_serializing_if = "Option::is_none")]
    shift: Option<f64>,
}

#[derive(Serialize)]
struct SurfaceReparamOut<'a> {
    degree: [usize; 2],
    knots: [&'a [f64]; 2],
    coefficients: Vec<Vec<[f64; 2]>>,
}

impl<'a> ShapeOut<'a> {
    fn curve(s: &'a CurveShape) -> Self {
        let c = &s.curve;
        ShapeOut::Curve {
            name: s.name.as_deref(),
            closed: false,
            degree: c.degree(),
            knots: c.knots().knots(),
            control_points: (0..c.n_control()).map(|i| c.control_point(i)).collect(),
            reparam: s.reparam.as_ref().map(|r| CurveReparamOut {
                degree: r.degree(),
                knots: r.knots().knots(),
                coefficients: r.coefficients(),
                shift: None,
            }),
        }
    }

    fn closed(s: &'a ClosedShape) -> Self {
        let c = &s.curve;
        ShapeOut::Curve {
            name: s.name.as_deref(),
            closed: true,
            degree: c.degree(),
            knots: c.knots().knots(),
            control_points: c.control_flat().chunks(c.dim()).collect(),
            reparam: s.reparam.as_ref().map(|r| CurveReparamOut {
                degree: r.degree(),
                knots: r.knots().knots(),
                coefficients: r.coefficients(),
                shift: Some(r.shift()),
            }),
        }
    }

    fn surface(s: &'a SurfaceShape) -> Self {
        let f = &s.surface;
        let (nu, nv) = f.n_control();
        ShapeOut::Surface {
            name: s.name.as_deref(),
            degree: [f.degree().0, f.degree().1],
            knots: [f.knots_u().knots(), f.knots_v().knots()],
            control_points: (0..nu)
                .map(|i| (0..nv).map(|j| f.control_point(i, j)).collect())
                .collect(),
            reparam: s.reparam.as_ref().map(|r| SurfaceReparamOut {
                degree: [r.knots_u().degree(), r.knots_v().degree()],
                knots: [r.knots_u().knots(), r.knots_v().knots()],
                coefficients: r.coefficients(),
            }),
        }
    }

    fn points(s: &'a PointShape) -> Self {
        ShapeOut::Points {
            name: s.name.as_deref(),
            points: &s.points,
            grid: s.grid.map(|(nu, nv)| [nu, nv]),
        }
    }
}

/// Writes `population` to `out` as a population file, after [`Population::validate`], so
/// that what is written reads back (to the same population).
///
/// Layout: `{"shapes": [` then one shape per line, compact, then `]}`.
///
/// ```
/// use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector};
/// use splinessm_io::{read_population, write_population_to, CurveShape, Population};
/// // A quadratic on [0, 2] with a reparameterization: its knots are mapped onto [0, 1].
/// let knots = KnotVector::try_new(2, vec![0.0, 0.0, 0.0, 1.0, 2.0, 2.0, 2.0]).unwrap();
/// let pts = [vec![0.0, 0.0], vec![1.0, 2.0], vec![2.0, 2.0], vec![3.0, 0.0]];
/// let curve = BSplineCurve::try_new(knots, &pts).unwrap();
/// let r = CurveReparam::try_new(KnotVector::uniform(2, 3).unwrap(), vec![0.0, 0.25, 1.0]).unwrap();
/// let shape = CurveShape::new(Some("arch".into()), curve.clone(), Some(r)).unwrap();
/// assert_eq!(shape.curve.knots().knots(), &[0.0, 0.0, 0.0, 0.5, 1.0, 1.0, 1.0]);
/// // S(R(1/2)) = S(3/8) on [0, 1], which is S(3/4) on the curve's own [0, 2].
/// let (a, b) = (shape.point(0.5), curve.point(0.75));
/// assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
///
/// let population = Population::Curves(vec![shape]);
/// let dir = tempfile::tempdir().unwrap();
/// let path = dir.path().join("population.json");
/// write_population_to(std::fs::File::create(&path).unwrap(), &population).unwrap();
/// assert_eq!(read_population(&path).unwrap(), population);
/// // An empty population is not valid and is not written.
/// assert!(write_population_to(Vec::new(), &Population::Curves(vec![])).is_err());
/// ```
///
/// # Errors
/// The validation error, or [`PopulationError::Write`] when `out` fails.
pub fn write_population_to<W: Write>(
    mut out: W,
    population: &Population,
) -> Result<(), PopulationError> {
    population.validate()?;
    let shapes: Vec<ShapeOut<'_>> = match population {
        Population::Curves(s) => s.iter().map(ShapeOut::curve).collect(),
        Population::Closed(s) => s.iter().map(ShapeOut::closed).collect(),
        Population::Surfaces(s) => s.iter().map(ShapeOut::surface).collect(),
        Population::Points(s) => s.iter().map(ShapeOut::points).collect(),
    };
    let io = PopulationError::Write;
    out.write_all(b"{\"shapes\": [\n").map_err(io)?;
    for (i, shape) in shapes.iter().enumerate() {
        out.write_all(b"  ").map_err(io)?;
        // Every value is finite (validated), so serialization cannot fail but on I/O.
        serde_json::to_writer(&mut out, shape).map_err(|e| io(e.into()))?;
        let end: &[u8] = if i + 1 < shapes.len() { b",\n" } else { b"\n" };
        out.write_all(end).map_err(io)?;
    }
    out.write_all(b"]}\n").map_err(io)?;
    out.flush().map_err(io)
}

/// The population file of `population` as a string (see [`write_population_to`]).
///
/// # Errors
/// The validation error of [`Population::validate`].
pub fn write_population(population: &Population) -> Result<String, PopulationError> {
    let mut out = Vec::new();
    write_population_to(&mut out, population)?;
    // serde_json writes UTF-8 only.
    Ok(String::from_utf8(out).expect("serde_json writes UTF-8"))
}

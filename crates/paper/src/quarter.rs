//! The four quarter circles of the paper's eq. 49 (Fig. 3(a)) and the three point sampling
//! schemes of Fig. 3(b)-(e).
//!
//! With `θ = π u / 2`, `u ∈ [0, 1]`:
//!
//! | arc | `S_i(u)` | centre | from | to |
//! |---|---|---|---|---|
//! | 1 | `[sin θ, cos θ]` | `(0, 0)` | `(0, 1)` | `(1, 0)` |
//! | 2 | `[1 − cos θ, sin θ]` | `(1, 0)` | `(0, 0)` | `(1, 1)` |
//! | 3 | `[1 − cos θ, 1 − sin θ]` | `(1, 1)` | `(0, 1)` | `(1, 0)` |
//! | 4 | `[sin θ, 1 − cos θ]` | `(0, 1)` | `(0, 0)` | `(1, 1)` |
//!
//! Every arc runs from `x = 0` to `x = 1` as `u` grows, and the mean shape of the four is
//! the segment `y = 1/2`, `x = (1 + sin θ − cos θ) / 2`.

use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, SQRT_2};
use std::fmt;
use std::str::FromStr;

use splinessm_geometry::{BSplineCurve, KnotVector};

use crate::ExampleError;

/// An exact parametric shape `u ↦ S(u)` (or its derivative `dS/du`) on `[0, 1]`.
pub type PlaneCurveFn = fn(f64) -> [f64; 2];

fn arc1(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [t.sin(), t.cos()]
}
fn arc2(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [1.0 - t.cos(), t.sin()]
}
fn arc3(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [1.0 - t.cos(), 1.0 - t.sin()]
}
fn arc4(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [t.sin(), 1.0 - t.cos()]
}
fn darc1(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [FRAC_PI_2 * t.cos(), -FRAC_PI_2 * t.sin()]
}
fn darc2(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [FRAC_PI_2 * t.sin(), FRAC_PI_2 * t.cos()]
}
fn darc3(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [FRAC_PI_2 * t.sin(), -FRAC_PI_2 * t.cos()]
}
fn darc4(u: f64) -> [f64; 2] {
    let t = FRAC_PI_2 * u;
    [FRAC_PI_2 * t.cos(), FRAC_PI_2 * t.sin()]
}

/// The four quarter circles `S_1, ..., S_4` of eq. 49 as exact functions of `u ∈ [0, 1]`
/// (Fig. 3(a)), for evaluation without fitting or sampling error.
///
/// ```
/// let s = splinessm_paper::quarter_circle_functions();
/// assert_eq!(s[0](0.0), [0.0, 1.0]);
/// let end = s[1](1.0);
/// assert!((end[0] - 1.0).abs() < 1e-15 && (end[1] - 1.0).abs() < 1e-15);
/// ```
pub fn quarter_circle_functions() -> [PlaneCurveFn; 4] {
    [arc1, arc2, arc3, arc4]
}

/// The derivatives `dS_i/du` of the four quarter circles of eq. 49 (each of length `π/2`:
/// the arcs have unit radius and `θ = π u / 2`). Formulation II's Jacobian (eq. 13) is the
/// length of their mean.
pub fn quarter_circle_derivatives() -> [PlaneCurveFn; 4] {
    [darc1, darc2, darc3, darc4]
}

/// The arcs whose `x` coordinate is `sin θ` (arcs 1 and 4); the others have `1 − cos θ`.
const X_IS_SIN: [bool; 4] = [true, false, false, true];

/// How points are placed on each quarter circle (Fig. 3(b)-(e)). Every scheme places
/// `n` points from the arc's start (`u = 0`) to its end (`u = 1`), ends included, in the
/// direction of increasing `u`; point `j` of every arc is landmark `j` of the population.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum SamplingScheme {
    /// Uniform in the span angle `θ = π u / 2` (Fig. 3(c)): `u_j = j / (n − 1)`. On a circle
    /// this is uniform in arc length, and the same `u_j` on every arc.
    Angle,
    /// Uniform along the (global) `x` axis (Fig. 3(d)): `x_j = j / (n − 1)`, and the point of
    /// the arc with that `x`, i.e. `θ_j = asin x_j` on arcs 1 and 4 (`x = sin θ`) and
    /// `θ_j = acos(1 − x_j)` on arcs 2 and 3 (`x = 1 − cos θ`). The arcs get *different*
    /// parameters `u_j`, so this scheme changes the correspondence between the shapes.
    X,
    /// Uniform along each arc's chord (Fig. 3(e)): the point of the arc whose *orthogonal*
    /// projection onto the chord from the arc's start to its end lies at the fraction
    /// `t_j = j / (n − 1)` of the chord, i.e. `(1 + sin θ − cos θ) / 2 = t_j`, so
    /// `θ_j = π/4 + asin((2 t_j − 1) / √2)` on every arc. This is the reading that
    /// reproduces the paper's Fig. 3(f)-(g) (0.1200 for both discrete forms): it samples
    /// the mean shape uniformly in arc length.
    Chord,
    /// Uniform along each arc's chord, projected *radially* from the arc's centre onto the
    /// arc: `θ_j = atan(t_j / (1 − t_j))`. Not the paper's scheme (its plain discrete form
    /// converges to 0.1477, not Fig. 3(f)'s 0.1200); kept to document that reading.
    ChordRadial,
}

impl SamplingScheme {
    /// The three schemes of the paper's Fig. 3, in its order (angle, x, chord).
    pub const PAPER: [SamplingScheme; 3] = [Self::Angle, Self::X, Self::Chord];

    /// Every scheme, the paper's three first.
    pub const ALL: [SamplingScheme; 4] = [Self::Angle, Self::X, Self::Chord, Self::ChordRadial];

    /// The command-line name: `"angle"`, `"x"`, `"chord"` or `"chord-radial"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Angle => "angle",
            Self::X => "x",
            Self::Chord => "chord",
            Self::ChordRadial => "chord-radial",
        }
    }

    /// The parameter `u` of the point at fraction `t ∈ [0, 1]` of the scheme's sampled
    /// coordinate on arc `arc` (0-based, 0..4).
    fn parameter(self, arc: usize, t: f64) -> f64 {
        if t <= 0.0 {
            return 0.0;
        }
        if t >= 1.0 {
            return 1.0;
        }
        let theta = match self {
            Self::Angle => return t,
            Self::X => {
                if X_IS_SIN[arc] {
                    t.asin()
                } else {
                    (1.0 - t).acos()
                }
            }
            Self::Chord => FRAC_PI_4 + ((2.0 * t - 1.0) / SQRT_2).asin(),
            Self::ChordRadial => t.atan2(1.0 - t),
        };
        (theta / FRAC_PI_2).clamp(0.0, 1.0)
    }
}

impl fmt::Display for SamplingScheme {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for SamplingScheme {
    type Err = ExampleError;

    /// Parses a [`SamplingScheme::name`] (case-insensitive; `"theta"` and `"arc-length"`
    /// are taken for `angle`).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        match s.to_ascii_lowercase().as_str() {
            "angle" | "theta" | "arc-length" => Ok(Self::Angle),
            "x" => Ok(Self::X),
            "chord" => Ok(Self::Chord),
            "chord-radial" => Ok(Self::ChordRadial),
            _ => Err(ExampleError::UnknownScheme(s.to_string())),
        }
    }
}

/// The parameters `u_j` (`j = 0..n`) at which scheme `scheme` samples each of the four
/// arcs of eq. 49: `result[i][j]` is the parameter of landmark `j` on arc `i + 1`.
///
/// ```
/// use splinessm_paper::{quarter_circle_parameters, ExampleError, SamplingScheme};
/// // Uniform in angle: the same parameters on every arc.
/// let angle = quarter_circle_parameters(SamplingScheme::Angle, 5).unwrap();
/// assert!(angle.iter().all(|u| u == &vec![0.0, 0.25, 0.5, 0.75, 1.0]));
/// // Uniform in x: x = sin(pi u / 2) = 1/2 at u = 1/3 on arc 1.
/// let x = quarter_circle_parameters(SamplingScheme::X, 3).unwrap();
/// assert!((x[0][1] - 1.0 / 3.0).abs() < 1e-15);
/// assert_eq!(quarter_circle_parameters(SamplingScheme::Chord, 1), Err(ExampleError::TooFewPoints(1)));
/// ```
///
/// # Errors
/// [`ExampleError::TooFewPoints`] for `n_points < 2`.
pub fn quarter_circle_parameters(
    scheme: SamplingScheme,
    n_points: usize,
) -> Result<[Vec<f64>; 4], ExampleError> {
    if n_points < 2 {
        return Err(ExampleError::TooFewPoints(n_points));
    }
    crate::check_size(n_points, 4 * 2, "points per arc")?;
    let last = (n_points - 1) as f64;
    Ok(std::array::from_fn(|arc| {
        (0..n_points)
            .map(|j| scheme.parameter(arc, j as f64 / last))
            .collect()
    }))
}

/// The four quarter circles of eq. 49, each sampled with `n_points` landmarks by `scheme`
/// (Fig. 3(c)-(e) show `n_points = 16`): `result[i][j]` is landmark `j` of arc `i + 1`.
///
/// ```
/// use splinessm_paper::{quarter_circles, SamplingScheme};
/// let arcs = quarter_circles(SamplingScheme::X, 5).unwrap();
/// assert_eq!(arcs.len(), 4);
/// // Uniform in x: x_j = j / 4 on every arc.
/// assert!((arcs[2][1][0] - 0.25).abs() < 1e-15);
/// ```
///
/// # Errors
/// [`ExampleError::TooFewPoints`] for `n_points < 2`.
pub fn quarter_circles(
    scheme: SamplingScheme,
    n_points: usize,
) -> Result<Vec<Vec<[f64; 2]>>, ExampleError> {
    let params = quarter_circle_parameters(scheme, n_points)?;
    let f = quarter_circle_functions();
    Ok(params
        .iter()
        .zip(f)
        .map(|(us, s)| us.iter().map(|&u| s(u)).collect())
        .collect())
}

/// Landmark sets of a population, each flat, point after point: the layout of
/// `splinessm_covariance::PointPopulation::try_new(dim, shapes, None)` and of a points
/// population file.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSets {
    /// Coordinates per point.
    pub dim: usize,
    /// One flat vector of `n_points * dim` coordinates per shape.
    pub shapes: Vec<Vec<f64>>,
}

impl PointSets {
    /// Number of shapes.
    pub fn len(&self) -> usize {
        self.shapes.len()
    }

    /// Whether there are no shapes.
    pub fn is_empty(&self) -> bool {
        self.shapes.is_empty()
    }

    /// Landmarks per shape.
    pub fn n_points(&self) -> usize {
        self.shapes.first().map_or(0, |s| s.len() / self.dim.max(1))
    }

    /// The landmarks of shape `i` as one vector per point.
    pub fn points(&self, i: usize) -> Vec<Vec<f64>> {
        self.shapes[i]
            .chunks(self.dim)
            .map(<[f64]>::to_vec)
            .collect()
    }
}

/// [`quarter_circles`] as a points population (`dim = 2`, one flat vector per arc), ready
/// for `PointPopulation::try_new(2, shapes, None)` and the discrete covariance forms of
/// Fig. 3(f) (eq. 7a) and 3(g) (eq. 28-29).
///
/// # Errors
/// [`ExampleError::TooFewPoints`] for `n_points < 2`.
pub fn quarter_circle_points_population(
    scheme: SamplingScheme,
    n_points: usize,
) -> Result<PointSets, ExampleError> {
    let arcs = quarter_circles(scheme, n_points)?;
    Ok(PointSets {
        dim: 2,
        shapes: arcs
            .into_iter()
            .map(|a| a.into_iter().flatten().collect())
            .collect(),
    })
}

/// The cubic Bezier arm length `k = 4 (√2 − 1) / 3` of the classic approximation of a
/// quarter circle of unit radius (radial error at most 2.73e-4).
pub const CUBIC_ARC_ARM: f64 = 4.0 * (SQRT_2 - 1.0) / 3.0;

/// The four quarter circles of eq. 49 as B-spline curves: each the single-span cubic Bezier
/// with the arc's end points and end tangents and arm length [`CUBIC_ARC_ARM`] (the classic
/// non-rational approximation; the paper notes that an exact circle needs a rational
/// B-spline). Their parameter is close to, but not exactly, proportional to the angle.
///
/// ```
/// let curves = splinessm_paper::quarter_circle_curves();
/// assert_eq!(curves.len(), 4);
/// assert_eq!((curves[0].degree(), curves[0].n_control()), (3, 4));
/// // Each stays within 2.73e-4 of its unit circle about the arc's centre.
/// let centres = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
/// for (curve, c) in curves.iter().zip(centres) {
///     for k in 0..=32 {
///         let p = curve.point(k as f64 / 32.0);
///         let r = (p[0] - c[0]).hypot(p[1] - c[1]);
///         assert!((r - 1.0).abs() <= 2.73e-4, "radius {r}");
///     }
/// }
/// // Arc 2 runs from (0, 0) to (1, 1), the ends of the exact arc.
/// let (a, b) = (curves[1].point(0.0), curves[1].point(1.0));
/// assert!(a[0].abs() < 1e-15 && a[1].abs() < 1e-15);
/// assert!((b[0] - 1.0).abs() < 1e-15 && (b[1] - 1.0).abs() < 1e-15);
/// ```
pub fn quarter_circle_curves() -> Vec<BSplineCurve> {
    let knots =
        KnotVector::try_new(3, vec![0.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0, 1.0]).expect("Bezier knots");
    quarter_circle_functions()
        .iter()
        .zip(quarter_circle_derivatives())
        .map(|(s, ds)| {
            let (a, b) = (s(0.0), s(1.0));
            // dS/dθ = (2/π) dS/du is the unit tangent on a unit circle.
            let (ta, tb) = (ds(0.0), ds(1.0));
            let k = CUBIC_ARC_ARM / FRAC_PI_2;
            let pts = vec![
                a.to_vec(),
                vec![a[0] + k * ta[0], a[1] + k * ta[1]],
                vec![b[0] - k * tb[0], b[1] - k * tb[1]],
                b.to_vec(),
            ];
            BSplineCurve::try_new(knots.clone(), &pts).expect("a valid cubic Bezier")
        })
        .collect()
}

//! Elastic starts for the correspondence of open curves: every shape is registered onto a
//! reference shape of the population by dynamic programming, the warps are composed so
//! that the first shape keeps its parameterization, and written on the optimizer's
//! reparameterization knots.
//!
//! The description length (eq. 47a) has many local minima when features lie far apart along
//! the shapes (a bump near the start of one curve and near the end of another): a local
//! optimizer started at the identity stops in the nearest. An elastic registration finds
//! the globally best warp of one curve onto another for a cost that matches features
//! wherever they lie, and the optimizer can start from it
//! ([`crate::optimize_curves_from`]), as the global search does ([`crate::search`]).
//!
//! # The registration
//!
//! Two costs ([`ElasticCost`]) of a warp `gamma` of shape `i` onto the reference `r`:
//!
//! - the square-root velocity functions `q(t) = S'(t) / sqrt(|S'(t)|)` (Srivastava et al.,
//!   *Shape analysis of elastic curves in Euclidean spaces*, IEEE TPAMI 2011; the road of
//!   fdasrsf): `int |q_r(u) - q_i(gamma(u)) sqrt(gamma'(u))|^2 du`;
//! - the unit tangents `T = S' / |S'|` against the arc length of both shapes:
//!   `int |T_r(u) - T_i(gamma(u))|^2 (|S_r'(u)| + |S_i'(gamma(u))| gamma'(u)) du`.
//!
//! Either is minimized over increasing piecewise-linear `gamma` with `gamma(0) = 0`,
//! `gamma(1) = 1` and vertices on a [`GRID`] x [`GRID`] grid of the domain, by dynamic
//! programming. A piece steps by `(da, db)` grid cells, `da, db` coprime in `1..=MAX_STEP`,
//! or one cell in one direction and up to [`MAX_STEEP`] in the other (on the coarse grid
//! of the reference's choice, 3 and 8). Each piece's cost is the mid-point sum at
//! `2 max(da, db)` points, with the functions interpolated linearly from tables at
//! `TABLE_PER_CELL` points per grid cell. The grid is coarse for a registration (32 cells
//! against fdasrsf's hundreds): the start only has to put each feature in the right valley
//! of the description length, which the optimizer then descends; on the far-apart
//! line-bump family, 64 cells brought as many members within 1 % of the best found, at
//! eight times the cost.
//!
//! # The reference
//!
//! The reference is the central shape of the population for the same cost: the shape
//! whose worst registration of another onto it costs least, on a coarse grid
//! ([`COARSE_GRID`] cells; at most [`REFERENCE_CANDIDATES`] evenly spaced shapes are tried,
//! each against at most [`REFERENCE_SAMPLE`] others). A shape whose feature is cut by an
//! end of the curve (a bump that starts at the first point) registers badly onto a shape
//! whose feature is cut by the other end, and well onto one whose feature lies inside:
//! registering everything onto the first shape fails where that one is such a shape. The
//! worst registration, not the sum (the medoid): a reference onto which one shape
//! registers badly leaves that shape's feature unmatched however well the others fit. On
//! the far-apart line-bump family (members 0 to 29) the medoid left the bump centres 0.7
//! apart in the start on three members (15, 18 and 21; on member 18 five of the seven
//! bumps lie near the start of the line and two near its end, and the medoid is one of
//! the five); the central shape puts them within 0.04 on all thirty.
//!
//! With `gamma_i` the warp of shape `i` onto the reference (`u` of the reference to the
//! parameter of shape `i`), the start is `R_i = gamma_i o gamma_0^{-1}`: the identity for
//! the first shape, and for the others the correspondence the reference induces.
//!
//! # On the optimizer's knots
//!
//! `R_i` is written as the reparameterization whose coefficients are its values at the
//! Greville abscissae of the optimizer's knots, `b_k = R_i(xi_k)` (Schoenberg's
//! variation-diminishing spline): increasing because `R_i` is, with `b_0 = 0` and
//! `b_n = 1`, and within `O(h^2)` of `R_i` where it is smooth.

use rayon::prelude::*;
use splinessm_geometry::{BSplineCurve, CurveReparam, KnotVector, ReparamError};

/// Grid cells per direction of the registration.
pub const GRID: usize = 32;

/// The largest step in both directions of one piece of the warp, in grid cells.
pub const MAX_STEP: usize = 6;

/// The largest step in one direction of a piece that steps one cell in the other (slopes
/// from `1 / MAX_STEEP` to `MAX_STEEP`): a feature at the start of one shape and near the
/// end of another needs a steep warp.
pub const MAX_STEEP: usize = 16;

/// Grid cells per direction when the reference is chosen.
pub const COARSE_GRID: usize = 16;

/// The most shapes tried as the reference (evenly spaced through the population).
pub const REFERENCE_CANDIDATES: usize = 8;

/// The most shapes each candidate reference is registered against (evenly spaced through
/// a larger population), so that the choice costs at most
/// `REFERENCE_CANDIDATES x REFERENCE_SAMPLE` coarse registrations.
pub const REFERENCE_SAMPLE: usize = 64;

/// The grid of one registration: cells per direction and the pieces' largest steps.
#[derive(Debug, Clone, Copy)]
struct Grid {
    cells: usize,
    max_step: usize,
    max_steep: usize,
}

impl Grid {
    /// Points of the function tables.
    fn table_points(self) -> usize {
        self.cells * TABLE_PER_CELL
    }
}

/// The registration's grid.
const FINE: Grid = Grid {
    cells: GRID,
    max_step: MAX_STEP,
    max_steep: MAX_STEEP,
};

/// The grid of the reference's choice.
const COARSE: Grid = Grid {
    cells: COARSE_GRID,
    max_step: 3,
    max_steep: 8,
};

/// What the registration compares.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ElasticCost {
    /// The square-root velocity functions, `int |q_r - (q_i o gamma) sqrt(gamma')|^2`: a
    /// distance between the shapes that also charges stretching.
    SquareRootVelocity,
    /// The unit tangents against arc length, `int |T_r - T_i o gamma|^2 (|S_r'| +
    /// |S_i' o gamma| gamma') du`: matches turning features and lets straight parts
    /// stretch freely.
    Tangent,
}

/// Points of the `q` table per grid cell.
const TABLE_PER_CELL: usize = 8;

/// The square-root velocity function of `curve` at `n + 1` evenly spaced parameters of
/// its domain, flat (`dim` numbers per point).
fn srvf_table(curve: &BSplineCurve, n: usize) -> Vec<f64> {
    let (a, b) = curve.knots().domain();
    let dim = curve.dim();
    let mut out = Vec::with_capacity((n + 1) * dim);
    for j in 0..=n {
        let u = a + (b - a) * j as f64 / n as f64;
        let d = &curve.derivatives(u, 1)[1];
        let speed = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        let scale = if speed > 0.0 {
            // The velocity per unit of the normalized parameter in [0, 1].
            ((b - a) / speed).sqrt()
        } else {
            0.0
        };
        out.extend(d.iter().map(|x| x * scale));
    }
    out
}

/// The unit tangent and the speed (per unit of the normalized parameter) of `curve` at
/// `n + 1` evenly spaced parameters, flat (`dim + 1` numbers per point).
fn tangent_table(curve: &BSplineCurve, n: usize) -> Vec<f64> {
    let (a, b) = curve.knots().domain();
    let mut out = Vec::new();
    for j in 0..=n {
        let u = a + (b - a) * j as f64 / n as f64;
        let d = &curve.derivatives(u, 1)[1];
        let speed = d.iter().map(|x| x * x).sum::<f64>().sqrt();
        out.extend(d.iter().map(|x| if speed > 0.0 { x / speed } else { 0.0 }));
        out.push(speed * (b - a));
    }
    out
}

/// `q` at `t` in `[0, 1]`, interpolated linearly from a table of `n + 1` points.
#[inline]
fn lookup(table: &[f64], dim: usize, n: usize, t: f64, out: &mut [f64]) {
    let x = (t * n as f64).clamp(0.0, n as f64);
    let j = (x.floor() as usize).min(n - 1);
    let f = x - j as f64;
    for (c, o) in out.iter_mut().enumerate() {
        *o = (1.0 - f) * table[j * dim + c] + f * table[(j + 1) * dim + c];
    }
}

/// The steps `(da, db)` of the warp's pieces: coprime pairs in `1..=max_step`, then one
/// cell against up to `max_steep`.
fn steps(grid: Grid) -> Vec<(usize, usize)> {
    fn gcd(a: usize, b: usize) -> usize {
        if b == 0 {
            a
        } else {
            gcd(b, a % b)
        }
    }
    let mut out = Vec::new();
    for da in 1..=grid.max_step {
        for db in 1..=grid.max_step {
            if gcd(da, db) == 1 {
                out.push((da, db));
            }
        }
    }
    for k in grid.max_step + 1..=grid.max_steep {
        out.push((1, k));
        out.push((k, 1));
    }
    out
}

/// The vertices `(u, gamma(u))` of the piecewise-linear warp, from `(0, 0)` to `(1, 1)`,
/// that registers the shape with `q` table `moving` onto the reference with table
/// `reference` (both of `grid.table_points() + 1` points), and its cost.
fn warp(
    reference: &[f64],
    moving: &[f64],
    dim: usize,
    tangent: bool,
    grid: Grid,
) -> (Vec<(f64, f64)>, f64) {
    let cells = grid.cells;
    let n = grid.table_points();
    let h = 1.0 / cells as f64;
    let steps = steps(grid);
    let side = cells + 1;
    // A piece of step (da, db) from the vertex (a0, b0) samples the reference at
    // a0 h + (k + 1/2) da h / m and the moving shape at b0 h + (k + 1/2) db h / m,
    // m = 2 max(da, db): both depend on one end only, so each is looked up once per step
    // and start, not once per piece.
    let sampled = |table: &[f64], d: usize, m: usize| -> Vec<f64> {
        let mut out = vec![0.0; (cells + 1 - d) * m * dim];
        let width = d as f64 * h / m as f64;
        for (start, block) in out.chunks_exact_mut(m * dim).enumerate() {
            for (k, point) in block.chunks_exact_mut(dim).enumerate() {
                lookup(
                    table,
                    dim,
                    n,
                    start as f64 * h + (k as f64 + 0.5) * width,
                    point,
                );
            }
        }
        out
    };
    let samples: Vec<(Vec<f64>, Vec<f64>)> = steps
        .iter()
        .map(|&(da, db)| {
            let m = 2 * da.max(db);
            (sampled(reference, da, m), sampled(moving, db, m))
        })
        .collect();
    let mut cost = vec![f64::INFINITY; side * side];
    let mut from = vec![usize::MAX; side * side];
    cost[0] = 0.0;
    for a in 1..=cells {
        for b in 1..=cells {
            let mut best = (f64::INFINITY, usize::MAX);
            for (&(da, db), (along_reference, along_moving)) in steps.iter().zip(&samples) {
                if da > a || db > b {
                    continue;
                }
                let prev = (a - da) * side + (b - db);
                if !cost[prev].is_finite() {
                    continue;
                }
                let slope = db as f64 / da as f64;
                let root = slope.sqrt();
                let m = 2 * da.max(db);
                let du = da as f64 * h / m as f64;
                let q0s = &along_reference[(a - da) * m * dim..][..m * dim];
                let qis = &along_moving[(b - db) * m * dim..][..m * dim];
                let mut e = 0.0;
                for (q0, qi) in q0s.chunks_exact(dim).zip(qis.chunks_exact(dim)) {
                    if tangent {
                        let l = dim - 1;
                        let w = q0[l] + qi[l] * slope;
                        e += w * q0[..l]
                            .iter()
                            .zip(&qi[..l])
                            .map(|(x, y)| (x - y) * (x - y))
                            .sum::<f64>();
                    } else {
                        e += q0
                            .iter()
                            .zip(qi)
                            .map(|(x, y)| (x - root * y) * (x - root * y))
                            .sum::<f64>();
                    }
                }
                let total = cost[prev] + e * du;
                if total < best.0 {
                    best = (total, prev);
                }
            }
            cost[a * side + b] = best.0;
            from[a * side + b] = best.1;
        }
    }
    let mut at = cells * side + cells;
    let total = cost[at];
    if !total.is_finite() {
        // Tables that are not numbers (a curve of infinite speed): no warp is better than
        // another, and the identity stands.
        return (vec![(0.0, 0.0), (1.0, 1.0)], f64::INFINITY);
    }
    let mut path = vec![(1.0, 1.0)];
    while at != 0 {
        at = from[at];
        path.push(((at / side) as f64 * h, (at % side) as f64 * h));
    }
    path.reverse();
    (path, total)
}

/// The piecewise-linear function through `path` (increasing in both coordinates) at `u`.
fn eval_path(path: &[(f64, f64)], u: f64) -> f64 {
    let k = path.partition_point(|p| p.0 <= u).clamp(1, path.len() - 1);
    let ((u0, t0), (u1, t1)) = (path[k - 1], path[k]);
    t0 + (t1 - t0) * (u - u0) / (u1 - u0)
}

/// The table of `curve` for `cost` at `n + 1` points, and the number of values per point.
fn table(curve: &BSplineCurve, cost: ElasticCost, n: usize) -> (Vec<f64>, usize) {
    match cost {
        ElasticCost::SquareRootVelocity => (srvf_table(curve, n), curve.dim()),
        ElasticCost::Tangent => (tangent_table(curve, n), curve.dim() + 1),
    }
}

/// The reference of the registrations for `cost`, the central shape: among at most
/// [`REFERENCE_CANDIDATES`] evenly spaced shapes, the one whose worst registration of
/// another (of at most [`REFERENCE_SAMPLE`], evenly spaced) onto it costs least, on the
/// coarse grid (the first of equal ones; 0 for fewer than three shapes).
///
/// ```
/// use splinessm_mdl::register::{reference_shape, ElasticCost};
/// // Bumps that start at the first point, in the middle, and run into the last point.
/// let curves = splinessm_paper::LineBumpDesign::PAPER.build_at(&[1.0, 4.5, 8.0]).unwrap();
/// assert_eq!(reference_shape(&curves, ElasticCost::SquareRootVelocity), 1);
/// ```
pub fn reference_shape(curves: &[BSplineCurve], cost: ElasticCost) -> usize {
    let ns = curves.len();
    if ns < 3 {
        return 0;
    }
    let n = COARSE.table_points();
    let tangent = cost == ElasticCost::Tangent;
    // At most `count` of the `ns` shapes, evenly spaced (all of them when fewer).
    let evenly = |count: usize| -> Vec<usize> {
        (0..count.min(ns)).map(|k| k * ns / count.min(ns)).collect()
    };
    let candidates = evenly(REFERENCE_CANDIDATES);
    // Each candidate against every shape, or against REFERENCE_SAMPLE evenly spaced ones
    // in a large population.
    let others = evenly(REFERENCE_SAMPLE);
    let pairs: Vec<(usize, usize)> = candidates
        .iter()
        .flat_map(|&r| {
            others
                .iter()
                .copied()
                .filter(move |&i| i != r)
                .map(move |i| (r, i))
        })
        .collect();
    // The tables of the shapes the choice compares, only.
    let mut needed = vec![false; ns];
    for &i in candidates.iter().chain(&others) {
        needed[i] = true;
    }
    let tables: Vec<Option<(Vec<f64>, usize)>> = curves
        .par_iter()
        .zip(&needed)
        .map(|(c, &keep)| keep.then(|| table(c, cost, n)))
        .collect();
    let of = |i: usize| tables[i].as_ref().expect("a compared shape's table");
    let costs: Vec<f64> = pairs
        .par_iter()
        .map(|&(r, i)| warp(&of(r).0, &of(i).0, of(r).1, tangent, COARSE).1)
        .collect();
    // The worst registration onto each candidate (a cost that is not a number counts as
    // the worst).
    let mut worst = vec![0.0f64; ns];
    for (&(r, _), &c) in pairs.iter().zip(&costs) {
        worst[r] = if c.is_nan() {
            f64::INFINITY
        } else {
            worst[r].max(c)
        };
    }
    candidates
        .into_iter()
        .min_by(|&a, &b| worst[a].total_cmp(&worst[b]))
        .unwrap_or(0)
}

/// The elastic start of every shape on the reparameterization `knots`, through the
/// reference shape [`reference_shape`]: `R_i = gamma_i o gamma_0^{-1}`, with `gamma_i` the
/// warp that registers shape `i` onto the reference (see the module's documentation);
/// the identity for the first shape. Registrations run in parallel.
///
/// ```
/// use splinessm_geometry::KnotVector;
/// use splinessm_mdl::register::{elastic_start, ElasticCost};
/// let curves = splinessm_paper::LineBumpDesign::PAPER.build_at(&[2.0, 6.0]).unwrap();
/// let knots = KnotVector::uniform(2, 16).unwrap();
/// let start = elastic_start(&curves, &knots, ElasticCost::SquareRootVelocity).unwrap();
/// // The second bump (centred at u = 0.65) is brought to the first's (u = 0.25).
/// assert!((start[1].eval(0.25) - 0.65).abs() < 0.03);
/// ```
///
/// # Errors
/// [`ReparamError`] only if the warp's coefficients are not increasing (they are by
/// construction).
pub fn elastic_start(
    curves: &[BSplineCurve],
    knots: &KnotVector,
    cost: ElasticCost,
) -> Result<Vec<CurveReparam>, ReparamError> {
    let reference = reference_shape(curves, cost);
    elastic_start_onto(curves, knots, cost, reference)
}

/// [`elastic_start`] through the given reference shape.
///
/// # Errors
/// As [`elastic_start`].
///
/// # Panics
/// When `reference` is not the index of a shape (`reference >= curves.len()` for a
/// population that is not empty).
pub fn elastic_start_onto(
    curves: &[BSplineCurve],
    knots: &KnotVector,
    cost: ElasticCost,
    reference: usize,
) -> Result<Vec<CurveReparam>, ReparamError> {
    if curves.is_empty() {
        return Ok(Vec::new());
    }
    let n = FINE.table_points();
    let tangent = cost == ElasticCost::Tangent;
    let (target, dim) = table(&curves[reference], cost, n);
    // gamma_i as a path (u of the reference, parameter of shape i).
    let path_of = |i: usize| {
        if i == reference {
            vec![(0.0, 0.0), (1.0, 1.0)]
        } else {
            warp(&target, &table(&curves[i], cost, n).0, dim, tangent, FINE).0
        }
    };
    let d = knots.degree();
    let identity = CurveReparam::identity(d, knots.n_basis())?;
    let greville = knots.greville();
    // gamma_0^{-1}: the first shape's path with its coordinates swapped. Each other shape's
    // path is made, used and dropped in turn: memory stays one path per thread.
    let inverse: Vec<(f64, f64)> = path_of(0).iter().map(|&(u, t)| (t, u)).collect();
    (0..curves.len())
        .into_par_iter()
        .map(|i| {
            if i == 0 {
                return Ok(identity.clone());
            }
            let path = path_of(i);
            let mut b: Vec<f64> = greville
                .iter()
                .map(|&g| eval_path(&path, eval_path(&inverse, g)))
                .collect();
            b[0] = 0.0;
            *b.last_mut().expect("coefficients") = 1.0;
            CurveReparam::try_new(knots.clone(), b)
        })
        .collect()
}

/// Samples of the least-squares fit of [`two_piece_start`].
pub const TWO_PIECE_SAMPLES: usize = 256;

/// Candidate breakpoints of [`two_piece_start`] (`c = k / TWO_PIECE_BREAKS`, `k` from 1).
pub const TWO_PIECE_BREAKS: usize = 128;

/// `start` with every map but the first replaced by its least-squares fit (at
/// [`TWO_PIECE_SAMPLES`] mid-points) among the increasing piecewise-linear maps of two
/// pieces, through `(0, 0)`, `(c, d)` and `(1, 1)`: one feature moved from `c` to `d`, and
/// the rest of the parameter stretched evenly on either side. For each candidate `c` the
/// best `d` is linear least squares (the fit is `a(u) + d h(u)` with `h` the hat function
/// on `0, c, 1`), kept in `[1 / TWO_PIECE_BREAKS, 1 - 1 / TWO_PIECE_BREAKS]`. Written on
/// `knots` by its values at their Greville abscissae, as [`elastic_start_onto`] does.
///
/// A registration matches what the shapes show and leaves their flat parts parameterized
/// as its grid's path happened to go; where one feature dominates, the even stretch of the
/// fit can lie in a deeper valley of the description length (on member 81 of the
/// far-apart line-bump family, the fit of the tangent registration onto the central shape
/// descends to within 0.1 % of a bump-to-bump map built from the known bump centres,
/// where the runs from the registrations themselves end 1.9 % above it or more).
///
/// # Errors
/// [`ReparamError`] only if a fit's coefficients are not increasing (they are by
/// construction).
pub fn two_piece_start(
    start: &[CurveReparam],
    knots: &KnotVector,
) -> Result<Vec<CurveReparam>, ReparamError> {
    let samples: Vec<f64> = (0..TWO_PIECE_SAMPLES)
        .map(|k| (k as f64 + 0.5) / TWO_PIECE_SAMPLES as f64)
        .collect();
    let greville = knots.greville();
    let lo = 1.0 / TWO_PIECE_BREAKS as f64;
    let piece = |c: f64, d: f64, u: f64| {
        if u <= c {
            u / c * d
        } else {
            d + (u - c) / (1.0 - c) * (1.0 - d)
        }
    };
    start
        .iter()
        .enumerate()
        .map(|(i, r)| {
            if i == 0 {
                return Ok(r.clone());
            }
            let values: Vec<f64> = samples.iter().map(|&u| r.eval(u)).collect();
            let mut best = (f64::INFINITY, 0.5, 0.5);
            for k in 1..TWO_PIECE_BREAKS {
                let c = k as f64 / TWO_PIECE_BREAKS as f64;
                // The fit is a(u) + d h(u): a = 0 left of c, (u - c) / (1 - c) right of it.
                let (mut hv, mut hh) = (0.0, 0.0);
                for (&u, &v) in samples.iter().zip(&values) {
                    let (a, h) = if u <= c {
                        (0.0, u / c)
                    } else {
                        ((u - c) / (1.0 - c), (1.0 - u) / (1.0 - c))
                    };
                    hv += h * (v - a);
                    hh += h * h;
                }
                let d = (hv / hh).clamp(lo, 1.0 - lo);
                let error: f64 = samples
                    .iter()
                    .zip(&values)
                    .map(|(&u, &v)| (piece(c, d, u) - v).powi(2))
                    .sum();
                if error < best.0 {
                    best = (error, c, d);
                }
            }
            let (_, c, d) = best;
            let mut b: Vec<f64> = greville.iter().map(|&g| piece(c, d, g)).collect();
            b[0] = 0.0;
            *b.last_mut().expect("coefficients") = 1.0;
            CurveReparam::try_new(knots.clone(), b)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_two_piece_fit_recovers_a_two_piece_map_and_keeps_the_first() {
        let knots = KnotVector::uniform(2, 16).unwrap();
        let piece = |c: f64, d: f64| {
            let b: Vec<f64> = knots
                .greville()
                .into_iter()
                .map(|g| {
                    if g <= c {
                        g / c * d
                    } else {
                        d + (g - c) / (1.0 - c) * (1.0 - d)
                    }
                })
                .collect();
            CurveReparam::try_new(knots.clone(), b).unwrap()
        };
        // A two-piece map, and one bent further by a wiggle: both fit to the map of the
        // feature moved from 0.25 to 0.65.
        let wiggled: Vec<f64> = piece(0.25, 0.65)
            .coefficients()
            .iter()
            .zip(knots.greville())
            .map(|(&b, g)| b + 0.01 * (std::f64::consts::TAU * 3.0 * g).sin())
            .collect();
        let wiggled = CurveReparam::try_new(knots.clone(), wiggled).unwrap();
        let first = piece(0.5, 0.4);
        let fit = two_piece_start(&[first.clone(), piece(0.25, 0.65), wiggled], &knots).unwrap();
        assert_eq!(fit[0], first, "the first shape keeps its map");
        let target = piece(0.25, 0.65);
        for r in &fit[1..] {
            let c = r.coefficients();
            assert_eq!((c[0], c[c.len() - 1]), (0.0, 1.0));
            assert!(c.windows(2).all(|w| w[1] > w[0]));
            let off = c
                .iter()
                .zip(target.coefficients())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(off < 0.01, "{off}");
        }
        // An end-to-end squeeze keeps d inside (0, 1).
        let steep = piece(0.02, 0.98);
        let fit = two_piece_start(&[first, steep], &knots).unwrap();
        assert!(fit[1].coefficients().windows(2).all(|w| w[1] > w[0]));
    }

    #[test]
    fn a_curve_registers_onto_itself_by_the_identity() {
        let curves = splinessm_paper::line_bump(2).unwrap();
        let same = vec![curves[0].clone(), curves[0].clone()];
        let knots = KnotVector::uniform(2, 16).unwrap();
        for cost in [ElasticCost::SquareRootVelocity, ElasticCost::Tangent] {
            let start = elastic_start(&same, &knots, cost).unwrap();
            for j in 0..=20 {
                let u = j as f64 / 20.0;
                assert!((start[1].eval(u) - u).abs() < 1e-12, "at {u}");
            }
        }
    }

    #[test]
    fn a_large_population_chooses_its_reference_among_evenly_spaced_candidates() {
        // 100 bumps whose first raised control point runs from 1 to 8: the candidates are
        // shapes 0, 12, 25, ..., 87, and the central one among them has its bump in the middle.
        let starts: Vec<f64> = (0..100).map(|i| 1.0 + 7.0 * i as f64 / 99.0).collect();
        let curves = splinessm_paper::LineBumpDesign::PAPER
            .build_at(&starts)
            .unwrap();
        let r = reference_shape(&curves, ElasticCost::SquareRootVelocity);
        let candidates: Vec<usize> = (0..REFERENCE_CANDIDATES)
            .map(|k| k * 100 / REFERENCE_CANDIDATES)
            .collect();
        assert!(candidates.contains(&r), "{r}");
        assert!((25..=75).contains(&r), "{r}");
    }

    #[test]
    fn warps_compose_through_a_reference_other_than_the_first_shape() {
        // Shape 2 is a copy of shape 0: through reference 1 its warp composes with the
        // inverse of shape 0's into the identity.
        let curves = splinessm_paper::LineBumpDesign::PAPER
            .build_at(&[2.0, 5.0])
            .unwrap();
        let three = vec![curves[0].clone(), curves[1].clone(), curves[0].clone()];
        let knots = KnotVector::uniform(2, 16).unwrap();
        for cost in [ElasticCost::SquareRootVelocity, ElasticCost::Tangent] {
            let start = elastic_start_onto(&three, &knots, cost, 1).unwrap();
            for (b, g) in start[2].coefficients().iter().zip(knots.greville()) {
                assert!((b - g).abs() < 1e-12, "{cost:?}: {b} against {g}");
            }
            // Shape 1 (the reference) maps shape 0's bump onto its own (centres 0.25, 0.55).
            assert!((start[1].eval(0.25) - 0.55).abs() < 0.04, "{cost:?}");
        }
    }

    #[test]
    fn paths_run_corner_to_corner_increase_and_match_bumps() {
        let n = FINE.table_points();
        let paths = |starts: &[f64]| {
            let curves = splinessm_paper::LineBumpDesign::PAPER
                .build_at(starts)
                .unwrap();
            [
                warp(
                    &srvf_table(&curves[0], n),
                    &srvf_table(&curves[1], n),
                    2,
                    false,
                    FINE,
                )
                .0,
                warp(
                    &tangent_table(&curves[0], n),
                    &tangent_table(&curves[1], n),
                    3,
                    true,
                    FINE,
                )
                .0,
            ]
        };
        for starts in [[1.0, 8.0], [2.0, 6.0]] {
            for path in paths(&starts) {
                assert_eq!(path.first(), Some(&(0.0, 0.0)));
                assert_eq!(path.last(), Some(&(1.0, 1.0)));
                assert!(path.windows(2).all(|w| w[1].0 > w[0].0 && w[1].1 > w[0].1));
            }
        }
        // Bumps centred at 0.25 and 0.65 are matched by both costs.
        for path in paths(&[2.0, 6.0]) {
            assert!((eval_path(&path, 0.25) - 0.65).abs() < 0.03, "{path:?}");
        }
    }
}

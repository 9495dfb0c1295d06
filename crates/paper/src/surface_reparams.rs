//! Surface reparameterizations for the studies of reparameterized plane-bumps (Sec. 4.2.1:
//! Gauss is not exact for surfaces in general), used by `splinessm study surface` and the
//! convergence tests.
//!
//! * [`smooth_reparam`]: bi-quadratic on 4 x 4 uniform spans, the identity's interior
//!   coefficients moved by `amp sin(pi g_i) sin(pi g_j)` along a direction that turns with
//!   the shape; both components of `R` depend on both variables.
//! * [`cellwise_reparam`]: on the shapes' own uniform quadratic knots,
//!   `bu_ij = g_i + amp c f_i sin(pi g_j)`, `bv_ij = g_j + amp s f_j sin(pi g_i)` with
//!   `f = (0, 1, -1, 1, ..., 0)`. At a simple interior knot of a uniform quadratic B-spline
//!   the two nonzero basis functions are 1/2 each, so `sum_i N_i(u_k) f_i = 0`:
//!   `R_u(u_k, v) = u_k`, `R_v(u, v_l) = v_l`, every knot rectangle maps onto itself.

use std::f64::consts::PI;

use splinessm_geometry::{KnotVector, ReparamError, SurfaceReparam};

/// Direction `(cos, sin)` of shape `k`'s perturbation among `n`.
fn direction(k: usize, n: usize) -> (f64, f64) {
    let theta = 2.0 * PI * k as f64 / n as f64 + 0.3;
    (theta.cos(), theta.sin())
}

/// The smooth reparameterization of shape `k` of `n` with amplitude `amp`.
///
/// ```
/// use splinessm_geometry::SurfaceReparam;
/// use splinessm_paper::smooth_reparam;
/// // Amplitude 0 is the identity; a small one keeps the boundary and moves the inside.
/// assert_eq!(smooth_reparam(0, 4, 0.0).unwrap(), SurfaceReparam::identity((2, 2), (6, 6)).unwrap());
/// let r = smooth_reparam(1, 4, 0.1).unwrap();
/// assert_eq!(r.eval(0.0, 0.3)[0], 0.0);
/// let [u, v] = r.eval(0.5, 0.5);
/// assert!((u - 0.5).hypot(v - 0.5) > 0.01);
/// // Too large an amplitude folds the square: det J > 0 cannot be certified (eq. 34).
/// assert!(smooth_reparam(1, 4, 5.0).is_err());
/// ```
///
/// # Errors
/// [`ReparamError`] when `amp` is too large for `det J > 0` to be certified.
pub fn smooth_reparam(k: usize, n: usize, amp: f64) -> Result<SurfaceReparam, ReparamError> {
    let knots = KnotVector::uniform(2, 6).expect("6 > 2");
    let g = knots.greville();
    let (c, s) = direction(k, n);
    let coefficients: Vec<Vec<[f64; 2]>> = g
        .iter()
        .map(|&a| {
            g.iter()
                .map(|&b| {
                    let bump = amp * (PI * a).sin() * (PI * b).sin();
                    [a + c * bump, b + s * bump]
                })
                .collect()
        })
        .collect();
    SurfaceReparam::try_new(knots.clone(), knots, &coefficients)
}

/// The cell-preserving reparameterization of shape `k` of `n` on `knots` (uniform, simple,
/// quadratic) with amplitude `amp`.
///
/// ```
/// use splinessm_geometry::KnotVector;
/// // Four uniform quadratic spans: interior knots 1/4, 1/2, 3/4.
/// let knots = KnotVector::uniform(2, 6).unwrap();
/// let r = splinessm_paper::cellwise_reparam(&knots, 0, 4, 0.05).unwrap();
/// // Every knot line maps onto itself...
/// for knot in [0.25, 0.5, 0.75] {
///     assert!((r.eval(knot, 0.6)[0] - knot).abs() < 1e-15);
///     assert!((r.eval(0.3, knot)[1] - knot).abs() < 1e-15);
/// }
/// // ...while the inside of the cells moves.
/// let [u, _] = r.eval(0.375, 0.5);
/// assert!((u - 0.375).abs() > 1e-3);
/// ```
///
/// # Errors
/// [`ReparamError`] when `amp` is too large for `det J > 0` to be certified.
pub fn cellwise_reparam(
    knots: &KnotVector,
    k: usize,
    n: usize,
    amp: f64,
) -> Result<SurfaceReparam, ReparamError> {
    let g = knots.greville();
    let m = g.len();
    let f: Vec<f64> = (0..m)
        .map(|i| {
            if i == 0 || i == m - 1 {
                0.0
            } else if i % 2 == 1 {
                1.0
            } else {
                -1.0
            }
        })
        .collect();
    let (c, s) = direction(k, n);
    let coefficients: Vec<Vec<[f64; 2]>> = (0..m)
        .map(|i| {
            (0..m)
                .map(|j| {
                    [
                        g[i] + amp * c * f[i] * (PI * g[j]).sin(),
                        g[j] + amp * s * f[j] * (PI * g[i]).sin(),
                    ]
                })
                .collect()
        })
        .collect();
    SurfaceReparam::try_new(knots.clone(), knots.clone(), &coefficients)
}

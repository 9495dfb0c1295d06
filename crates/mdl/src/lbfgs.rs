//! A BFGS minimizer whose line search never leaves the valid region: the full inverse
//! Hessian for problems of up to [`DENSE_VARIABLES`] variables, limited memory above.
//!
//! Why the full matrix where it fits: the description length is far from quadratic (its
//! eigenvalues cross `lambda_cut` and each other), and ten pairs of limited memory forget
//! its curvature; on the far-apart line-bump family and the hands the full update takes two
//! to five times fewer iterations to a description length as low or lower. Its `n^2`
//! numbers cost less per iteration than the evaluation of the objective up to about a
//! thousand variables (hands, 585 variables: about 0.4 ms against 0.7 ms). Above, 30 pairs
//! of limited memory: on six 20 x 20 surfaces with 16 x 16 reparameterizations (1960
//! variables) they take 39 iterations to 21.17 in 1.0 s, 10 pairs 72 to 21.11 in 2.0 s,
//! the full matrix 45 to 21.02 in 1.6 s.
//!
//! Why not a crate's: the objective is infinite where a surface reparameterization is not
//! certified bijective (eq. 34), and the optimizer must step back from such points instead
//! of interpolating through them; argmin 0.11's line searches interpolate cost values (an
//! infinite one breaks More-Thuente) and its L-BFGS applies every update, also those that
//! break positive definiteness after a plain backtracking step. This one backtracks from any
//! non-finite or insufficiently decreasing trial (Armijo, `c1 = 1e-4`), skips updates with
//! `s . y <= 0`, and restarts on a non-descent direction. Every iterate is a valid point.

use std::time::Instant;

/// The function to minimize: `None` where the point is not valid.
pub trait Objective {
    /// Value and gradient at `x`, or `None` when `x` is not a valid point.
    fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)>;
}

/// Stopping rules.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stopping {
    /// Most iterations.
    pub max_iterations: usize,
    /// Stop when the largest gradient component is below this.
    pub gradient_tolerance: f64,
    /// Stop when the value decreased by less than this, relative to `1 + |f|`, over the
    /// last [`Stopping::patience`] iterations.
    pub value_tolerance: f64,
    /// The window of [`Stopping::value_tolerance`], in iterations.
    pub patience: usize,
    /// Stop between iterations once this many seconds have passed since the start (none
    /// by default): the result is the last iterate, the best so far (every accepted step
    /// decreases the value).
    pub max_seconds: Option<f64>,
}

impl Default for Stopping {
    fn default() -> Self {
        Self {
            max_iterations: 1000,
            gradient_tolerance: 1e-6,
            value_tolerance: 1e-5,
            patience: 25,
            max_seconds: None,
        }
    }
}

/// One iteration's record (`history.csv`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Record {
    /// Iteration (0 is the start).
    pub iteration: usize,
    /// Objective value.
    pub value: f64,
    /// Euclidean norm of the gradient.
    pub gradient_norm: f64,
    /// Seconds since the start.
    pub seconds: f64,
}

/// Why the minimizer stopped.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Termination {
    /// The gradient tolerance was met.
    Gradient,
    /// The value stopped decreasing.
    Value,
    /// The iteration limit was reached.
    MaxIterations,
    /// No step along the search direction decreased the value.
    LineSearch,
    /// The starting point is not valid.
    InvalidStart,
    /// The time limit ([`Stopping::max_seconds`]) was reached between two iterations.
    TimeLimit,
}

impl Termination {
    /// A short description.
    pub fn describe(self) -> &'static str {
        match self {
            Termination::Gradient => "gradient below tolerance",
            Termination::Value => "description length stopped decreasing",
            Termination::MaxIterations => "maximum number of iterations reached",
            Termination::LineSearch => "line search found no decrease (at a minimum to rounding)",
            Termination::InvalidStart => "the starting point is not valid",
            Termination::TimeLimit => "time limit reached: the result is the best so far",
        }
    }
}

/// The outcome of a minimization.
#[derive(Debug, Clone)]
pub struct Minimum {
    /// The best point.
    pub x: Vec<f64>,
    /// Its value.
    pub value: f64,
    /// One record per iteration, the start included.
    pub history: Vec<Record>,
    /// Why it stopped.
    pub termination: Termination,
}

/// The most variables for which [`Memory::Auto`] keeps the full inverse Hessian (`n^2`
/// numbers, 8 MB at this size); above, the last pairs (L-BFGS).
pub const DENSE_VARIABLES: usize = 1000;

/// What [`minimize`] keeps of the curvature.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Memory {
    /// The full inverse Hessian (BFGS) up to [`DENSE_VARIABLES`] variables, the last
    /// `pairs` steps (L-BFGS) above: the default, with 30 pairs.
    Auto {
        /// Pairs of L-BFGS above [`DENSE_VARIABLES`] variables.
        pairs: usize,
    },
    /// The last `pairs` steps (L-BFGS) whatever the number of variables.
    Limited {
        /// Pairs of the two-loop recursion.
        pairs: usize,
    },
}

impl Default for Memory {
    fn default() -> Self {
        Memory::Auto { pairs: 30 }
    }
}

/// `a . b`, with four partial sums (which the compiler can vectorize).
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let (ra, rb) = (ca.remainder(), cb.remainder());
    for (x, y) in ca.zip(cb) {
        for k in 0..4 {
            acc[k] += x[k] * y[k];
        }
    }
    let tail: f64 = ra.iter().zip(rb).map(|(x, y)| x * y).sum();
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

/// The approximation `H` of the inverse Hessian that gives the search direction `-H g`.
enum InverseHessian {
    /// The full `n x n` matrix (row-major), `None` before the first update (then
    /// `H = I / |g|`, a unit first step), and `-H g` for the gradient of the last update,
    /// computed row by row as the update goes.
    Dense {
        n: usize,
        h: Option<Vec<f64>>,
        next: Option<Vec<f64>>,
    },
    /// The last `memory` pairs `(s, y)` of the two-loop recursion.
    Limited {
        memory: usize,
        pairs: std::collections::VecDeque<(Vec<f64>, Vec<f64>)>,
    },
}

impl InverseHessian {
    fn new(n: usize, memory: Memory) -> Self {
        match memory {
            Memory::Auto { .. } if n <= DENSE_VARIABLES => InverseHessian::Dense {
                n,
                h: None,
                next: None,
            },
            Memory::Auto { pairs } | Memory::Limited { pairs } => InverseHessian::Limited {
                memory: pairs.max(1),
                pairs: Default::default(),
            },
        }
    }

    /// Forgets the curvature (after a direction that does not descend).
    fn reset(&mut self) {
        match self {
            InverseHessian::Dense { h, next, .. } => {
                *h = None;
                *next = None;
            }
            InverseHessian::Limited { pairs, .. } => pairs.clear(),
        }
    }

    /// `-H g`.
    fn direction(&mut self, g: &[f64]) -> Vec<f64> {
        let unit = || {
            let scale = 1.0 / dot(g, g).sqrt().max(1e-300);
            g.iter().map(|v| -v * scale).collect()
        };
        match self {
            InverseHessian::Dense { next, .. } if next.is_some() => next.take().expect("checked"),
            InverseHessian::Dense { h: None, .. } => unit(),
            InverseHessian::Dense { n, h: Some(h), .. } => {
                h.chunks_exact(*n).map(|row| -dot(row, g)).collect()
            }
            InverseHessian::Limited { pairs, .. } if pairs.is_empty() => unit(),
            InverseHessian::Limited { pairs, .. } => {
                // Two-loop recursion.
                let mut q = g.to_vec();
                let mut alpha = vec![0.0; pairs.len()];
                for (k, (s, y)) in pairs.iter().enumerate().rev() {
                    alpha[k] = dot(s, &q) / dot(y, s);
                    q.iter_mut().zip(y).for_each(|(a, y)| *a -= alpha[k] * y);
                }
                let (s, y) = pairs.back().expect("not empty");
                let gamma = dot(s, y) / dot(y, y);
                q.iter_mut().for_each(|a| *a *= gamma);
                for (k, (s, y)) in pairs.iter().enumerate() {
                    let beta = dot(y, &q) / dot(y, s);
                    q.iter_mut()
                        .zip(s)
                        .for_each(|(a, s)| *a += (alpha[k] - beta) * s);
                }
                q.iter().map(|v| -v).collect()
            }
        }
    }

    /// The BFGS update with the step `s` and the change of gradient `y` (`s . y > 0`), `g`
    /// the gradient the next direction is for.
    fn update(&mut self, s: Vec<f64>, y: Vec<f64>, g: &[f64]) {
        match self {
            InverseHessian::Dense { n, h, next } => {
                let n = *n;
                let sy = dot(&s, &y);
                // The first update starts from H = (s.y / y.y) I (Nocedal & Wright 6.20).
                let h = h.get_or_insert_with(|| {
                    let gamma = sy / dot(&y, &y);
                    let mut h = vec![0.0; n * n];
                    h.iter_mut().step_by(n + 1).for_each(|d| *d = gamma);
                    h
                });
                // H+ = H - rho (H y s^T + s y^T H) + (rho + rho^2 y^T H y) s s^T (H symmetric).
                let rho = 1.0 / sy;
                let hy: Vec<f64> = h.chunks_exact(n).map(|row| dot(row, &y)).collect();
                let c = rho + rho * rho * dot(&y, &hy);
                // Each row, once updated, gives its component of the next direction while
                // it is in cache: two passes over H per iteration instead of three.
                let mut d = Vec::with_capacity(n);
                for (row, (&hyi, &si)) in h.chunks_exact_mut(n).zip(hy.iter().zip(&s)) {
                    let (a, b) = (c * si - rho * hyi, -rho * si);
                    for ((r, &sj), &hyj) in row.iter_mut().zip(&s).zip(&hy) {
                        *r += a * sj + b * hyj;
                    }
                    d.push(-dot(row, g));
                }
                *next = Some(d);
            }
            InverseHessian::Limited { memory, pairs } => {
                pairs.push_back((s, y));
                if pairs.len() > *memory {
                    pairs.pop_front();
                }
            }
        }
    }
}

/// Minimizes `f` from `x0`, keeping the curvature as `memory` says; `progress` sees every
/// record.
pub fn minimize(
    f: &dyn Objective,
    x0: Vec<f64>,
    stopping: &Stopping,
    memory: Memory,
    progress: &mut dyn FnMut(&Record),
) -> Minimum {
    let start = Instant::now();
    let Some((mut fx, mut g)) = f.value_gradient(&x0) else {
        return Minimum {
            x: x0,
            value: f64::INFINITY,
            history: Vec::new(),
            termination: Termination::InvalidStart,
        };
    };
    let mut x = x0;
    let record = |iteration, value, g: &[f64]| Record {
        iteration,
        value,
        gradient_norm: dot(g, g).sqrt(),
        seconds: start.elapsed().as_secs_f64(),
    };
    let first = record(0, fx, &g);
    progress(&first);
    let mut history = vec![first];
    let mut inverse = InverseHessian::new(x.len(), memory);
    let mut termination = Termination::MaxIterations;
    for iteration in 1..=stopping.max_iterations {
        if stopping
            .max_seconds
            .is_some_and(|t| start.elapsed().as_secs_f64() >= t)
        {
            termination = Termination::TimeLimit;
            break;
        }
        if g.iter().fold(0.0f64, |a, v| a.max(v.abs())) < stopping.gradient_tolerance {
            termination = Termination::Gradient;
            break;
        }
        let mut d = inverse.direction(&g);
        let mut slope = dot(&g, &d);
        if slope.is_nan() || slope >= 0.0 {
            inverse.reset();
            d = inverse.direction(&g);
            slope = dot(&g, &d);
        }
        // Backtracking line search that stays in the valid region.
        let mut t = 1.0;
        let mut accepted = None;
        for _ in 0..60 {
            let trial: Vec<f64> = x.iter().zip(&d).map(|(a, b)| a + t * b).collect();
            if let Some((ft, gt)) = f.value_gradient(&trial) {
                if ft.is_finite() && ft <= fx + 1e-4 * t * slope {
                    accepted = Some((trial, ft, gt));
                    break;
                }
            }
            t *= 0.5;
        }
        let Some((xn, fnew, gn)) = accepted else {
            termination = Termination::LineSearch;
            break;
        };
        let s: Vec<f64> = xn.iter().zip(&x).map(|(a, b)| a - b).collect();
        let y: Vec<f64> = gn.iter().zip(&g).map(|(a, b)| a - b).collect();
        if dot(&s, &y) > 1e-12 * dot(&s, &s).sqrt() * dot(&y, &y).sqrt() {
            inverse.update(s, y, &gn);
        }
        x = xn;
        fx = fnew;
        g = gn;
        let r = record(iteration, fx, &g);
        progress(&r);
        history.push(r);
        if history.len() > stopping.patience {
            let before = history[history.len() - 1 - stopping.patience].value;
            if before - fx <= stopping.value_tolerance * (1.0 + fx.abs()) {
                termination = Termination::Value;
                break;
            }
        }
    }
    Minimum {
        x,
        value: fx,
        history,
        termination,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    struct Rosenbrock;
    impl Objective for Rosenbrock {
        fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
            // Invalid outside the disc of radius 3: the minimizer must not step there.
            if x[0] * x[0] + x[1] * x[1] > 9.0 {
                return None;
            }
            let (a, b) = (x[0], x[1]);
            let f = (1.0 - a).powi(2) + 100.0 * (b - a * a).powi(2);
            Some((
                f,
                vec![
                    -2.0 * (1.0 - a) - 400.0 * a * (b - a * a),
                    200.0 * (b - a * a),
                ],
            ))
        }
    }

    /// `f(x) = 1/2 sum_k c_k (x_k - 1)^2` with curvatures from 1 to 10^4.
    struct Quadratic(usize);
    impl Objective for Quadratic {
        fn value_gradient(&self, x: &[f64]) -> Option<(f64, Vec<f64>)> {
            let c = |k: usize| 10f64.powf(4.0 * k as f64 / (self.0 - 1) as f64);
            let f = x
                .iter()
                .enumerate()
                .map(|(k, v)| 0.5 * c(k) * (v - 1.0).powi(2));
            let g = x.iter().enumerate().map(|(k, v)| c(k) * (v - 1.0));
            Some((f.sum(), g.collect()))
        }
    }

    #[test]
    fn the_full_inverse_hessian_learns_an_ill_conditioned_quadratic() {
        let n = 30;
        let stop = Stopping {
            max_iterations: 2000,
            gradient_tolerance: 1e-8,
            value_tolerance: 0.0,
            ..Stopping::default()
        };
        let dense = minimize(
            &Quadratic(n),
            vec![0.0; n],
            &stop,
            Memory::default(),
            &mut |_| {},
        );
        let limited = minimize(
            &Quadratic(n),
            vec![0.0; n],
            &stop,
            Memory::Limited { pairs: 3 },
            &mut |_| {},
        );
        for r in [&dense, &limited] {
            assert_eq!(r.termination, Termination::Gradient);
            assert!(r.x.iter().all(|v| (v - 1.0).abs() < 1e-8), "{:?}", r.x);
        }
        // BFGS with unit steps needs some times n iterations here (204 for n = 30); three
        // pairs of L-BFGS several times more (1327).
        let (d, l) = (dense.history.len(), limited.history.len());
        assert!(d <= 10 * n && l > 3 * d, "dense {d}, limited {l}");
    }

    #[test]
    fn dense_and_limited_memory_find_the_rosenbrock_minimum_inside_the_valid_region() {
        let stop = Stopping {
            max_iterations: 500,
            gradient_tolerance: 1e-10,
            ..Stopping::default()
        };
        for memory in [Memory::default(), Memory::Limited { pairs: 7 }] {
            let r = minimize(&Rosenbrock, vec![-1.2, 1.0], &stop, memory, &mut |_| {});
            assert!(
                (r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] - 1.0).abs() < 1e-6,
                "{memory:?}: {:?} {:?}",
                r.x,
                r.termination
            );
            // Every accepted step decreases the value.
            assert!(r.history.windows(2).all(|w| w[1].value <= w[0].value));
        }
    }

    #[test]
    fn a_time_limit_stops_between_iterations_at_the_best_point() {
        let stop = Stopping {
            max_iterations: 500,
            gradient_tolerance: 1e-10,
            max_seconds: Some(0.0),
            ..Stopping::default()
        };
        let r = minimize(
            &Rosenbrock,
            vec![-1.2, 1.0],
            &stop,
            Memory::Limited { pairs: 7 },
            &mut |_| {},
        );
        assert_eq!(r.termination, Termination::TimeLimit);
        assert_eq!((r.history.len(), r.x.clone()), (1, vec![-1.2, 1.0]));
        assert_eq!(r.value, r.history[0].value);
    }

    #[test]
    fn invalid_start_is_reported() {
        let r = minimize(
            &Rosenbrock,
            vec![5.0, 5.0],
            &Stopping::default(),
            Memory::default(),
            &mut |_| {},
        );
        assert_eq!(r.termination, Termination::InvalidStart);
    }
}

//! A limited-memory BFGS minimizer whose line search never leaves the valid region.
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

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Minimizes `f` from `x0` with memory `m`; `progress` sees every record.
pub fn minimize(
    f: &dyn Objective,
    x0: Vec<f64>,
    stopping: &Stopping,
    m: usize,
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
    let mut s_mem: Vec<Vec<f64>> = Vec::new();
    let mut y_mem: Vec<Vec<f64>> = Vec::new();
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
        // Two-loop recursion: d = -H g.
        let mut q = g.clone();
        let mut alpha = vec![0.0; s_mem.len()];
        for k in (0..s_mem.len()).rev() {
            alpha[k] = dot(&s_mem[k], &q) / dot(&y_mem[k], &s_mem[k]);
            q.iter_mut()
                .zip(&y_mem[k])
                .for_each(|(a, y)| *a -= alpha[k] * y);
        }
        let gamma = match (s_mem.last(), y_mem.last()) {
            (Some(s), Some(y)) => dot(s, y) / dot(y, y),
            _ => 1.0 / dot(&g, &g).sqrt().max(1e-300),
        };
        q.iter_mut().for_each(|a| *a *= gamma);
        for k in 0..s_mem.len() {
            let beta = dot(&y_mem[k], &q) / dot(&y_mem[k], &s_mem[k]);
            q.iter_mut()
                .zip(&s_mem[k])
                .for_each(|(a, s)| *a += (alpha[k] - beta) * s);
        }
        let mut d: Vec<f64> = q.iter().map(|v| -v).collect();
        let mut slope = dot(&g, &d);
        if slope >= 0.0 {
            s_mem.clear();
            y_mem.clear();
            let scale = 1.0 / dot(&g, &g).sqrt().max(1e-300);
            d = g.iter().map(|v| -v * scale).collect();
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
            s_mem.push(s);
            y_mem.push(y);
            if s_mem.len() > m {
                s_mem.remove(0);
                y_mem.remove(0);
            }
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

    #[test]
    fn finds_the_rosenbrock_minimum_inside_the_valid_region() {
        let stop = Stopping {
            max_iterations: 500,
            gradient_tolerance: 1e-10,
            ..Stopping::default()
        };
        let r = minimize(&Rosenbrock, vec![-1.2, 1.0], &stop, 7, &mut |_| {});
        assert!(
            (r.x[0] - 1.0).abs() < 1e-6 && (r.x[1] - 1.0).abs() < 1e-6,
            "{:?} {:?}",
            r.x,
            r.termination
        );
        assert!(r.history.windows(2).all(|w| w[1].value <= w[0].value));
    }

    #[test]
    fn a_time_limit_stops_between_iterations_at_the_best_point() {
        let stop = Stopping {
            max_iterations: 500,
            gradient_tolerance: 1e-10,
            max_seconds: Some(0.0),
            ..Stopping::default()
        };
        let r = minimize(&Rosenbrock, vec![-1.2, 1.0], &stop, 7, &mut |_| {});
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
            5,
            &mut |_| {},
        );
        assert_eq!(r.termination, Termination::InvalidStart);
    }
}

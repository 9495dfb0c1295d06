//! How far an optimization is from its end: an estimate of the iterations left, from the
//! way the description length converges, for progress bars and log lines.
//!
//! The optimizer stops when the value decreased by less than `value_tolerance (1 + |f|)`
//! over the last `patience` iterations (or at the gradient tolerance, or the iteration
//! limit). Near the end of a quasi-Newton run the decrease per iteration falls roughly
//! geometrically, `d_k ~ d r^k`; [`Convergence`] fits `r` from the decreases of the last
//! two windows and solves for the iteration at which the window's decrease meets the
//! tolerance. Early in a run (or while the decrease does not fall) no estimate is given.

use crate::optimize::Record;

/// The running estimate of the iterations an optimization has left.
#[derive(Debug, Clone)]
pub struct Convergence {
    values: Vec<f64>,
    patience: usize,
    value_tolerance: f64,
    max_iterations: usize,
}

impl Convergence {
    /// An estimator for a run that stops after at most `max_iterations`, with the
    /// optimizer's value rule (a relative decrease below `value_tolerance` over `patience`
    /// iterations).
    pub fn new(max_iterations: usize, value_tolerance: f64, patience: usize) -> Self {
        Self {
            values: Vec::new(),
            patience: patience.max(1),
            value_tolerance,
            max_iterations,
        }
    }

    /// An estimator with the default stopping rule of [`crate::optimize`].
    pub fn for_run(max_iterations: usize) -> Self {
        let s = splinessm_mdl::Stopping::default();
        Self::new(max_iterations, s.value_tolerance, s.patience)
    }

    /// Takes the record of one more iteration.
    pub fn push(&mut self, record: &Record) {
        if record.value.is_finite() {
            self.values.push(record.value);
        }
    }

    /// The iterations left by the estimate, at most those the iteration limit leaves;
    /// `None` until the decrease has been seen to fall over two windows.
    ///
    /// ```
    /// use splinessm::{progress::Convergence, Record};
    /// let mut c = Convergence::new(1000, 1e-5, 5);
    /// for k in 0..30 {
    ///     // A value that converges geometrically to 1.
    ///     let value = 1.0 + 0.8f64.powi(k);
    ///     c.push(&Record { iteration: k as usize, value, gradient_norm: 0.0, seconds: 0.0 });
    /// }
    /// let left = c.remaining().unwrap();
    /// // The window of 5 decreases by 0.8^(k-5) (1 - 0.8^5): below 2e-5 some 23 iterations on.
    /// assert!((20..40).contains(&left), "{left}");
    /// ```
    pub fn remaining(&self) -> Option<usize> {
        let n = self.values.len();
        let done = n.saturating_sub(1);
        let limit_left = self.max_iterations.saturating_sub(done);
        let w = self.patience;
        if n < 2 * w + 1 {
            return None;
        }
        let last = self.values[n - 1];
        let recent = self.values[n - 1 - w] - last;
        let before = self.values[n - 1 - 2 * w] - self.values[n - 1 - w];
        let threshold = self.value_tolerance * (1.0 + last.abs());
        if recent < threshold {
            return Some(0);
        }
        if !(before > 0.0 && recent > 0.0 && recent < before) {
            return None;
        }
        // Decrease per window falls by `q = r^w` per window.
        let q = recent / before;
        let windows = (threshold / recent).ln() / q.ln();
        if !windows.is_finite() || windows < 0.0 {
            return None;
        }
        let left = (windows * w as f64).ceil();
        Some(if left >= limit_left as f64 {
            limit_left
        } else {
            left as usize
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn record(k: usize, value: f64) -> Record {
        Record {
            iteration: k,
            value,
            gradient_norm: 0.0,
            seconds: 0.0,
        }
    }

    #[test]
    fn the_estimate_follows_a_geometric_convergence() {
        // 1 + 0.9^k; window 10; the window's decrease 0.9^(k-10) (1 - 0.9^10) meets
        // 1e-5 (1 + 1) near k = 10 + ln(2e-5 / 0.6513) / ln 0.9 = 108.6, some 69 past 40.
        let mut c = Convergence::new(10_000, 1e-5, 10);
        for k in 0..=40 {
            c.push(&record(k, 1.0 + 0.9f64.powi(k as i32)));
        }
        let left = c.remaining().unwrap();
        assert!((60..=75).contains(&left), "{left}");
    }

    #[test]
    fn no_estimate_early_or_without_a_falling_decrease() {
        let mut c = Convergence::new(100, 1e-5, 10);
        for k in 0..15 {
            c.push(&record(k, 10.0 - k as f64));
        }
        assert_eq!(c.remaining(), None);
        // A linear decrease does not fall: no geometric estimate.
        for k in 15..40 {
            c.push(&record(k, 10.0 - k as f64));
        }
        assert_eq!(c.remaining(), None);
    }

    #[test]
    fn a_stalled_run_has_nothing_left_and_the_limit_caps_the_estimate() {
        let mut c = Convergence::new(100, 1e-5, 5);
        for k in 0..20 {
            c.push(&record(k, 1.0));
        }
        assert_eq!(c.remaining(), Some(0));
        let mut c = Convergence::new(30, 1e-12, 5);
        for k in 0..=20 {
            c.push(&record(k, 1.0 + 0.99f64.powi(k as i32)));
        }
        assert_eq!(c.remaining(), Some(10));
    }
}

//! Where a closed curve starts and which way it runs: exact moves of the parameter of a
//! closed B-spline that leave its geometry unchanged.
//!
//! On periodic knots `t_k` (`t_{k+n} = t_k + 1`) a closed curve is
//! `C(u) = sum_j P_{j mod n} N_j(u)` with `N_j` the B-spline on `t_j, ..., t_{j+p+1}`
//! ([`crate::periodic`]).
//!
//! * **Start shift.** `D(u) = C(u + s)`: with `s` a simple knot `t_{j0}` of `C` (inserted
//!   first when it is not a knot, which leaves the curve as it is), `N_j(u + s)` is the
//!   B-spline on the knots `tau_k = t_{k + j0} - s`, so `D` has those knots and the control
//!   points `Q_k = P_{(k + j0) mod n}`.
//! * **Reversal.** `D(u) = C(-u) = C(1 - u)`: `N_j(-u)` is the B-spline on the knots
//!   `tau_k = -t_{-k}` starting at `tau_{-(j+p+1)}`, so `D` has the knots
//!   `tau_k = 1 - t_{n-k}` and the control points `Q_k = P_{(-k-p-1) mod n}`.
//!
//! Both are exact: `D` and the moved `C` agree to rounding at every `u`.

use crate::periodic::{ClosedCurve, PeriodicError, PeriodicKnots};

impl ClosedCurve {
    /// The same closed curve started at parameter `s` of this one: `D(u) = C(u + s)` for
    /// every `u`, exactly (`s` taken modulo 1). `s` is inserted as a knot first where it is
    /// not one; a knot of multiplicity above 1 cannot be a start (the start is a simple
    /// knot), so such an `s` is refused.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// let knots = PeriodicKnots::uniform(3, 6).unwrap();
    /// let pts: Vec<Vec<f64>> = (0..6).map(|i| vec![(i as f64).cos(), (i as f64).sin() + 0.1 * i as f64]).collect();
    /// let c = ClosedCurve::try_new(knots, &pts).unwrap();
    /// let d = c.shifted(0.3).unwrap();
    /// for u in [0.0, 0.17, 0.5, 0.93] {
    ///     let (a, b) = (d.point(u), c.point(u + 0.3));
    ///     assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
    /// }
    /// ```
    ///
    /// # Errors
    /// [`PeriodicError::Shift`] for a shift that is not finite;
    /// [`PeriodicError::Multiplicity`] for a shift onto a knot of multiplicity above 1.
    pub fn shifted(&self, s: f64) -> Result<Self, PeriodicError> {
        if !s.is_finite() {
            return Err(PeriodicError::Shift(s));
        }
        let mut s = s.rem_euclid(1.0);
        if s >= 1.0 {
            s = 0.0;
        }
        if s == 0.0 {
            return Ok(self.clone());
        }
        let have = self.knots().multiplicity(s);
        if have > 1 {
            return Err(PeriodicError::Multiplicity {
                value: s,
                multiplicity: have,
                max: 1,
            });
        }
        let curve = if have == 0 {
            self.refine(&[s])?
        } else {
            self.clone()
        };
        let t = curve.knots();
        let n = t.n_basis();
        let j0 = t.knots()[..n]
            .iter()
            .position(|&k| k == s)
            .expect("the shift is a knot of the refined curve");
        let mut knots: Vec<f64> = (0..=n).map(|k| t.extended((k + j0) as isize) - s).collect();
        // The period's ends exactly: t_{j0 + n} - s = (t_{j0} + 1) - s rounds near 1.
        knots[0] = 0.0;
        knots[n] = 1.0;
        let knots = PeriodicKnots::try_new(t.degree(), knots)?;
        let dim = curve.dim();
        let p = curve.control_flat();
        let control = (0..n)
            .flat_map(|k| {
                let j = (k + j0) % n;
                p[j * dim..(j + 1) * dim].iter().copied()
            })
            .collect();
        ClosedCurve::from_flat(knots, dim, control)
    }

    /// The same closed curve run the other way from the same start point:
    /// `D(u) = C(1 - u)` for every `u`, exactly.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// let knots = PeriodicKnots::try_new(2, vec![0.0, 0.2, 0.5, 0.6, 1.0]).unwrap();
    /// let pts = [vec![1.0, 0.0], vec![0.0, 1.0], vec![-1.0, 0.2], vec![0.0, -1.0]];
    /// let c = ClosedCurve::try_new(knots, &pts).unwrap();
    /// let d = c.reversed();
    /// for u in [0.0, 0.1, 0.55, 0.9] {
    ///     let (a, b) = (d.point(u), c.point(1.0 - u));
    ///     assert!((a[0] - b[0]).abs() < 1e-14 && (a[1] - b[1]).abs() < 1e-14);
    /// }
    /// ```
    pub fn reversed(&self) -> Self {
        let t = self.knots();
        let n = t.n_basis();
        let p = t.degree();
        let mut knots: Vec<f64> = (0..=n).map(|k| 1.0 - t.knots()[n - k]).collect();
        knots[0] = 0.0;
        knots[n] = 1.0;
        let knots = PeriodicKnots::try_new(p, knots)
            .expect("the mirrored knots of valid periodic knots are valid");
        let dim = self.dim();
        let c = self.control_flat();
        let control = (0..n)
            .flat_map(|k| {
                let j = (-(k as isize) - p as isize - 1).rem_euclid(n as isize) as usize;
                c[j * dim..(j + 1) * dim].iter().copied()
            })
            .collect();
        ClosedCurve::from_flat(knots, dim, control)
            .expect("the control points of a valid curve, reordered, are valid")
    }

    /// The signed area enclosed by a planar closed curve, `1/2 int (x y' - y x') du`
    /// (positive for a counter-clockwise curve), exactly: the integrand is a polynomial of
    /// degree `2p - 1` on every span, integrated by Gauss-Legendre with `p` points. `None`
    /// for a curve that is not 2-D.
    ///
    /// ```
    /// use splinessm_geometry::{ClosedCurve, PeriodicKnots};
    /// let knots = PeriodicKnots::uniform(1, 4).unwrap();
    /// let square = [vec![0.0, 0.0], vec![1.0, 0.0], vec![1.0, 1.0], vec![0.0, 1.0]];
    /// let c = ClosedCurve::try_new(knots, &square).unwrap();
    /// assert!((c.signed_area().unwrap() - 1.0).abs() < 1e-15);
    /// assert!((c.reversed().signed_area().unwrap() + 1.0).abs() < 1e-15);
    /// ```
    pub fn signed_area(&self) -> Option<f64> {
        if self.dim() != 2 {
            return None;
        }
        let p = self.degree();
        // Beyond 64 points per span (degree above 64) the rule is no longer exact, but
        // still far more accurate than any use of the sign needs.
        let count = p.clamp(1, crate::quadrature::MAX_GAUSS_POINTS);
        let breaks = self.knots().breakpoints();
        let mut area = 0.0;
        for w in breaks.windows(2) {
            let (a, b) = (w[0], w[1]);
            if b <= a {
                continue;
            }
            let rule = crate::quadrature::gauss_legendre_on(count, a, b)
                .expect("a Gauss-Legendre rule of 1 to 64 points exists");
            area += rule.integrate(|u| {
                let d = self.to_open().derivatives(u, 1);
                d[0][0] * d[1][1] - d[0][1] * d[1][0]
            });
        }
        Some(0.5 * area)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(degree: usize, mut knots: Vec<f64>, seed: u64) -> ClosedCurve {
        if degree == 1 {
            knots.dedup();
        }
        let knots = PeriodicKnots::try_new(degree, knots).unwrap();
        let mut state = seed;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let pts: Vec<Vec<f64>> = (0..knots.n_basis())
            .map(|_| vec![next(), next(), next()])
            .collect();
        ClosedCurve::try_new(knots, &pts).unwrap()
    }

    fn close(a: &[f64], b: &[f64]) -> bool {
        a.iter().zip(b).all(|(x, y)| (x - y).abs() < 1e-13)
    }

    #[test]
    fn a_shift_moves_the_start_and_nothing_else() {
        for degree in 1..=4 {
            let c = curve(
                degree,
                vec![0.0, 0.1, 0.3, 0.3, 0.55, 0.7, 0.9, 1.0],
                degree as u64,
            );
            // Onto a knot, between knots, negative and beyond one period.
            for s in [0.1, 0.42, -0.2, 1.75, 0.999] {
                if c.knots().multiplicity(s) > 1 {
                    assert!(c.shifted(s).is_err());
                    continue;
                }
                let d = c.shifted(s).unwrap();
                for k in 0..40 {
                    let u = k as f64 / 40.0;
                    assert!(
                        close(&d.point(u), &c.point(u + s)),
                        "degree {degree}, s {s}, u {u}"
                    );
                }
            }
            assert_eq!(c.shifted(0.3).is_err(), degree > 1);
        }
    }

    #[test]
    fn reversal_runs_backwards_and_twice_is_the_identity() {
        for degree in 1..=4 {
            let c = curve(
                degree,
                vec![0.0, 0.15, 0.3, 0.3, 0.5, 0.8, 1.0],
                7 + degree as u64,
            );
            let d = c.reversed();
            for k in 0..40 {
                let u = k as f64 / 40.0;
                assert!(
                    close(&d.point(u), &c.point(1.0 - u)),
                    "degree {degree}, u {u}"
                );
            }
            let back = d.reversed();
            assert!(close(back.control_flat(), c.control_flat()));
            assert_eq!(back.knots().knots().len(), c.knots().knots().len());
        }
    }

    #[test]
    fn the_signed_area_matches_a_fine_polygon() {
        let knots = PeriodicKnots::try_new(3, vec![0.0, 0.2, 0.45, 0.6, 0.8, 1.0]).unwrap();
        let pts = [
            vec![1.0, 0.0],
            vec![0.5, 1.2],
            vec![-0.8, 0.7],
            vec![-1.0, -0.6],
            vec![0.4, -1.1],
        ];
        let c = ClosedCurve::try_new(knots, &pts).unwrap();
        let n = 20000;
        let poly: f64 = (0..n)
            .map(|k| {
                let (a, b) = (
                    c.point(k as f64 / n as f64),
                    c.point((k + 1) as f64 / n as f64),
                );
                0.5 * (a[0] * b[1] - a[1] * b[0])
            })
            .sum();
        let exact = c.signed_area().unwrap();
        assert!(exact > 0.0);
        assert!((exact - poly).abs() < 1e-6 * exact, "{exact} vs {poly}");
        let shifted = c.shifted(0.37).unwrap().signed_area().unwrap();
        assert!((shifted - exact).abs() < 1e-13);
    }
}

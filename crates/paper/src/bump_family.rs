//! A family of line-bump populations whose bumps lie anywhere along the line, some touching
//! its ends: the test bed of the optimizer's search strategy, where the evenly spaced
//! bumps of Fig. 9 are too easy.
//!
//! Member `m` (a seed) has `4 + m mod 5` shapes of the line-bump geometry of
//! [`LineBumpDesign::PAPER`] (12 control points, a bump of 3 raised control points). Each
//! shape's first raised control point is drawn uniformly from `[1, 8]` (bump centres from
//! `u = 0.15` to `0.85`); in members with `m mod 3 = 0` the first shape's bump is moved
//! to touch the start of the line (start 1) and the last shape's to touch its end (start
//! 8), and in members with `m mod 3 = 1` only the first shape's touches the start. The
//! draws are a ChaCha8 stream seeded with `m`, so every member is the same on every
//! machine.

use rand_chacha::rand_core::{RngCore, SeedableRng};
use rand_chacha::ChaCha8Rng;
use splinessm_geometry::BSplineCurve;

use crate::{ExampleError, LineBumpDesign};

/// The first and the last start of a bump in [`LineBumpFamily`] (the bump touching the
/// start and the end of the line).
pub const FAMILY_START_RANGE: (f64, f64) = (1.0, 8.0);

/// One member of the far-apart line-bump family (see the module documentation).
#[derive(Debug, Clone, PartialEq)]
pub struct LineBumpFamily {
    /// The member's seed.
    pub seed: u64,
    /// The start of every shape's bump (its first raised control point).
    pub starts: Vec<f64>,
    /// The shapes.
    pub curves: Vec<BSplineCurve>,
}

impl LineBumpFamily {
    /// Member `seed` of the family.
    ///
    /// ```
    /// let m = splinessm_paper::LineBumpFamily::member(0).unwrap();
    /// assert_eq!(m.curves.len(), 4);
    /// assert_eq!((m.starts[0], m.starts[3]), (1.0, 8.0));
    /// assert!(m.touches_an_end());
    /// ```
    ///
    /// # Errors
    /// None for the design as documented; [`ExampleError`] is kept for the builder's.
    pub fn member(seed: u64) -> Result<Self, ExampleError> {
        let ns = 4 + (seed % 5) as usize;
        let (lo, hi) = FAMILY_START_RANGE;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let mut starts: Vec<f64> = (0..ns)
            .map(|_| {
                // 53 random bits: a uniform number in [0, 1).
                let unit = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
                lo + (hi - lo) * unit
            })
            .collect();
        match seed % 3 {
            0 => {
                starts[0] = lo;
                starts[ns - 1] = hi;
            }
            1 => starts[0] = lo,
            _ => {}
        }
        let curves = LineBumpDesign::PAPER.build_at(&starts)?;
        Ok(Self {
            seed,
            starts,
            curves,
        })
    }

    /// Whether some bump touches an end of the line (its start within half a control
    /// point of the first or the last of [`FAMILY_START_RANGE`]).
    pub fn touches_an_end(&self) -> bool {
        let (lo, hi) = FAMILY_START_RANGE;
        self.starts.iter().any(|&s| s < lo + 0.5 || s > hi - 0.5)
    }

    /// The parameter `t_c` of the x-centre of each shape's bump area:
    /// `t_c = int t y(t) dt / int y(t) dt` (the line is parameterized by `x = L t`, so
    /// `t_c L` is the x-centre of the area under the bump), by 3-point Gauss on every knot
    /// span, exact for the quadratic `y`.
    pub fn bump_centres(&self) -> Vec<f64> {
        self.curves.iter().map(bump_centre).collect()
    }
}

/// The parameter of the x-centre of the area under `curve`'s bump (see
/// [`LineBumpFamily::bump_centres`]).
pub fn bump_centre(curve: &BSplineCurve) -> f64 {
    const NODES: [f64; 3] = [-0.774_596_669_241_483_4, 0.0, 0.774_596_669_241_483_4];
    const WEIGHTS: [f64; 3] = [5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0];
    let breaks = curve.knots().breakpoints();
    let (mut moment, mut area) = (0.0, 0.0);
    for w in breaks.windows(2) {
        let (a, b) = (w[0], w[1]);
        let (mid, half) = (0.5 * (a + b), 0.5 * (b - a));
        for (x, wt) in NODES.iter().zip(WEIGHTS) {
            let t = mid + half * x;
            let y = curve.point(t)[1];
            moment += wt * half * t * y;
            area += wt * half * y;
        }
    }
    moment / area
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn members_are_seeded_and_in_range() {
        for seed in 0..10 {
            let a = LineBumpFamily::member(seed).unwrap();
            let b = LineBumpFamily::member(seed).unwrap();
            assert_eq!(a, b);
            assert_eq!(a.curves.len(), 4 + (seed % 5) as usize);
            assert!(a.starts.iter().all(|s| (1.0..=8.0).contains(s)));
            if seed % 3 != 2 {
                assert!(a.touches_an_end(), "member {seed}");
            }
        }
    }

    #[test]
    fn centre_of_an_integer_bump_is_its_middle_control_point() {
        // Start 3: raised control points 3, 4, 5; by symmetry the area's centre is the
        // Greville abscissa of control point 4, (0.3 + 0.4) / 2.
        let c = LineBumpDesign::PAPER.build_at(&[3.0]).unwrap();
        assert!((bump_centre(&c[0]) - 0.35).abs() < 1e-14);
    }
}

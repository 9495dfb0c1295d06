//! Bezier extraction of curves (`bezier_pieces`) and the `BezierCurve` type: one piece per
//! non-empty span, `p + 1` control points each, reproducing the curve on its span.

mod common;

use common::*;
use proptest::prelude::*;
use splinessm_geometry::{bernstein, BezierCurve};

proptest! {
    #![proptest_config(config(256))]

    #[test]
    fn pieces_reproduce_the_curve(c2 in curve(2, 1..=5), c3 in curve(3, 1..=5)) {
        for c in [c2, c3] {
            let p = c.degree();
            let pieces = c.bezier_pieces();
            let spans = spans(c.knots());
            prop_assert_eq!(pieces.len(), spans.len());
            let scale = max_abs(c.control_flat());
            for (piece, &(a, b)) in pieces.iter().zip(&spans) {
                prop_assert_eq!((piece.start, piece.end), (a, b));
                prop_assert_eq!(piece.degree, p);
                prop_assert_eq!(piece.dim, c.dim());
                prop_assert_eq!(piece.control.len(), (p + 1) * c.dim());
                for f in FRACTIONS.iter().chain(&[1.0]) {
                    let u = a + f * (b - a);
                    let d = dist(&piece.point(u), &c.point(u));
                    prop_assert!(d <= SAME_GEOMETRY * scale, "u = {} in [{}, {}]: {:e}", u, a, b, d);
                    let d = dist(&piece.point_local(*f), &c.point(u));
                    prop_assert!(d <= SAME_GEOMETRY * scale);
                }
                // End points are interpolated.
                prop_assert!(dist(piece.control_point(0), &c.point(a)) <= SAME_GEOMETRY * scale);
                prop_assert!(dist(piece.control_point(p), &c.point(b)) <= SAME_GEOMETRY * scale);
            }
            // Neighbouring pieces share their end point (the curve is continuous).
            for w in pieces.windows(2) {
                prop_assert!(dist(w[0].control_point(p), w[1].control_point(0)) <= SAME_GEOMETRY * scale);
            }
        }
    }

    /// `point_local` is de Casteljau; the Bernstein sum gives the same value.
    #[test]
    fn point_local_is_the_bernstein_sum(p in 1usize..=7, pts in prop::collection::vec(-1.0f64..1.0, 16), t in 0.0f64..=1.0) {
        let piece = BezierCurve { start: -1.0, end: 3.0, degree: p, dim: 2, control: pts[..2 * (p + 1)].to_vec() };
        let mut want = [0.0; 2];
        for j in 0..=p {
            let b = bernstein::basis(p, j, t);
            want[0] += b * piece.control_point(j)[0];
            want[1] += b * piece.control_point(j)[1];
        }
        prop_assert!(dist(&piece.point_local(t), &want) <= 8.0 * (p + 1) as f64 * EPS);
        prop_assert!(dist(&piece.point(-1.0 + 4.0 * t), &want) <= 8.0 * (p + 1) as f64 * EPS + 16.0 * EPS * p as f64);
    }
}

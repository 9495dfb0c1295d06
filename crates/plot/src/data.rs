//! What of the data can be drawn: finite points (positive on a log axis), in runs, and
//! the axis ranges that hold them.

/// Whether `value` can be placed on an axis (finite; positive on a log axis).
pub(crate) fn drawable(value: f64, log: bool) -> bool {
    value.is_finite() && (!log || value > 0.0)
}

/// The runs of consecutive drawable points: a line is broken where a point was skipped.
pub(crate) fn runs(points: &[(f64, f64)], log_x: bool, log_y: bool) -> Vec<Vec<(f64, f64)>> {
    let mut out = Vec::new();
    let mut run = Vec::new();
    for &(x, y) in points {
        if drawable(x, log_x) && drawable(y, log_y) {
            run.push((x, y));
        } else if !run.is_empty() {
            out.push(std::mem::take(&mut run));
        }
    }
    if !run.is_empty() {
        out.push(run);
    }
    out
}

/// The axis range holding every drawable value, padded by `pad` of its width on each side
/// (by a factor on a log axis); a default range when there is none, widened when all
/// values are equal.
pub(crate) fn range(values: impl Iterator<Item = f64>, log: bool, pad: f64) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|&v| drawable(v, log)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return if log { (1.0, 10.0) } else { (0.0, 1.0) };
    }
    if log {
        let (a, b) = (lo.log10(), hi.log10());
        let (a, b) = if b - a < 1e-12 {
            (a - 0.5, b + 0.5)
        } else {
            (a - pad * (b - a), b + pad * (b - a))
        };
        (10f64.powf(a), 10f64.powf(b))
    } else {
        let width = hi - lo;
        if width <= 1e-12 * lo.abs().max(hi.abs()) || width == 0.0 {
            let half = if lo == 0.0 { 0.5 } else { 0.05 * lo.abs() };
            (lo - half, hi + half)
        } else {
            (lo - pad * width, hi + pad * width)
        }
    }
}

/// A tick label: at most 4 significant digits, trailing zeros dropped, and scientific
/// notation (`1e-8`, `2.5e5`) for magnitudes from `1e5` up and below `1e-3`.
pub(crate) fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{}", if v == 0.0 { 0.0 } else { v });
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.3e}");
        let (m, e) = s.split_once('e').unwrap_or((&s, "0"));
        return format!("{}e{e}", trim(m));
    }
    let digits = (3 - a.log10().floor() as i32).max(0) as usize;
    trim(&format!("{v:.digits$}")).to_string()
}

/// A tick label on a linear axis spanning `span`: as [`tick`], but a value within rounding
/// of zero (plotters places the tick at 0 by adding steps, and lands at `-1.11e-16`) is `0`.
pub(crate) fn linear_tick(v: f64, span: f64) -> String {
    if v.abs() <= 1e-9 * span.abs() {
        "0".to_string()
    } else {
        tick(v)
    }
}

/// Drops trailing zeros after a decimal point, and the point itself if nothing follows.
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn runs_break_at_skipped_points() {
        let p = [
            (1.0, 1.0),
            (2.0, f64::NAN),
            (3.0, 3.0),
            (4.0, 4.0),
            (0.0, 5.0),
        ];
        assert_eq!(
            runs(&p, false, false),
            vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0), (0.0, 5.0)]]
        );
        assert_eq!(
            runs(&p, true, false),
            vec![vec![(1.0, 1.0)], vec![(3.0, 3.0), (4.0, 4.0)]]
        );
        assert!(runs(&[], false, false).is_empty());
    }

    #[test]
    fn ticks_are_short() {
        let cases = [
            (0.0, "0"),
            (-0.0, "0"),
            (10.0, "10"),
            (10000.0, "10000"),
            (1e5, "1e5"),
            (1.0000000002e-8, "1e-8"),
            (2.5e-4, "2.5e-4"),
            (18.06, "18.06"),
            (0.30000000000000004, "0.3"),
            (-1.5, "-1.5"),
            (123.456, "123.5"),
        ];
        for (v, s) in cases {
            assert_eq!(tick(v), s, "{v}");
            assert_eq!(linear_tick(v, 1e-300), s, "{v}");
        }
        assert_eq!(linear_tick(-1.1102230246251565e-16, 1.2), "0");
        assert_eq!(linear_tick(0.2, 1.2), "0.2");
        assert_eq!(linear_tick(1e-14, 1e-12), "1e-14");
    }

    #[test]
    fn ranges_hold_the_data_and_never_collapse() {
        assert_eq!(range([].into_iter(), false, 0.1), (0.0, 1.0));
        assert_eq!(range([f64::NAN].into_iter(), true, 0.1), (1.0, 10.0));
        let (a, b) = range([2.0, 2.0].into_iter(), false, 0.1);
        assert!(a < 2.0 && b > 2.0);
        let (a, b) = range([0.0].into_iter(), false, 0.1);
        assert!(a < 0.0 && b > 0.0);
        let (a, b) = range([10.0, 1e4, -1.0].into_iter(), true, 0.0);
        assert!((a - 10.0).abs() < 1e-9 && (b - 1e4).abs() < 1e-6);
        let (a, b) = range([1.0, 3.0, f64::INFINITY].into_iter(), false, 0.5);
        assert_eq!((a, b), (0.0, 4.0));
    }
}

//! How a double is shown in a message: with at most 6 significant digits, so that
//! `0.1 + 0.2` reads `0.3` and `1.0000000000000002e-7` reads `1e-7`. Every error message of
//! the library and of the command line prints its numbers through [`Shown`].

use std::fmt;

/// The digits a message shows of a double.
pub const MESSAGE_DIGITS: usize = 6;

/// A double displayed with at most [`MESSAGE_DIGITS`] significant digits, trailing zeros
/// dropped: fixed notation for exponents from -4 to 5, `1.23457e8` style beyond (the
/// notation of Rust's `{:e}`), `inf`, `-inf` and `NaN` as Rust writes them.
///
/// ```
/// use splinessm_geometry::number::Shown;
/// assert_eq!(Shown(0.1 + 0.2).to_string(), "0.3");
/// assert_eq!(Shown(123456789.0).to_string(), "1.23457e8");
/// assert_eq!(Shown(-2.5e-300).to_string(), "-2.5e-300");
/// assert_eq!(Shown(0.000123).to_string(), "0.000123");
/// assert_eq!(Shown(100000.0).to_string(), "100000");
/// assert_eq!(Shown(1e6).to_string(), "1e6");
/// assert_eq!(Shown(f64::INFINITY).to_string(), "inf");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Shown(pub f64);

/// `x` with at most `digits` significant digits (at least 1), as [`Shown`] writes it.
///
/// ```
/// assert_eq!(splinessm_geometry::number::significant(2.0 / 3.0, 3), "0.667");
/// ```
pub fn significant(x: f64, digits: usize) -> String {
    let digits = digits.max(1);
    if !x.is_finite() {
        return format!("{x}");
    }
    if x == 0.0 {
        return "0".into();
    }
    // Round to `digits` first: the exponent is that of the rounded value (9.999999 -> 1e1).
    let sci = format!("{:.*e}", digits - 1, x);
    let (mantissa, exponent) = sci.split_once('e').expect("{:e} writes an exponent");
    let exponent: i32 = exponent.parse().expect("{:e} writes an integer exponent");
    if (-4..=5).contains(&exponent) {
        let decimals = (digits as i32 - 1 - exponent).max(0) as usize;
        trim(&format!("{:.*}", decimals, x)).to_string()
    } else {
        format!("{}e{exponent}", trim(mantissa))
    }
}

/// `s` without trailing zeros after a decimal point (and without the point itself).
fn trim(s: &str) -> &str {
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.')
    } else {
        s
    }
}

impl fmt::Display for Shown {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&significant(self.0, MESSAGE_DIGITS))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn at_most_six_significant_digits_and_the_value_kept_to_them() {
        for (x, want) in [
            (1.0, "1"),
            (-1.0, "-1"),
            (0.30000000000000004, "0.3"),
            (1.0000000000000002e-7, "1e-7"),
            (9.9999999, "10"),
            (999999.7, "1e6"),
            (123456.4, "123456"),
            (0.00001234567, "1.23457e-5"),
            (1e-200, "1e-200"),
            (1e100, "1e100"),
            (f64::MIN_POSITIVE, "2.22507e-308"),
            (5e-324, "4.94066e-324"),
            (f64::MAX, "1.79769e308"),
            (f64::NAN, "NaN"),
            (f64::NEG_INFINITY, "-inf"),
        ] {
            let shown = Shown(x).to_string();
            assert_eq!(shown, want, "{x:e}");
            let digits = shown
                .split('e')
                .next()
                .unwrap()
                .chars()
                .filter(char::is_ascii_digit)
                .collect::<String>();
            assert!(digits.trim_start_matches('0').len() <= 6, "{shown}");
            if x.is_finite() {
                let back: f64 = shown.parse().unwrap();
                assert!((back - x).abs() <= 5e-6 * x.abs(), "{x:e} -> {shown}");
            }
        }
    }
}

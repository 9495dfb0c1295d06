//! The simplified description length of Thodberg (2003), the paper's eq. 47a:
//!
//! `DL(lambda) = sum_{lambda_m >= lambda_cut} (1 + log(lambda_m / lambda_cut))
//!             + sum_{lambda_m <  lambda_cut} lambda_m / lambda_cut`.
//!
//! Both branches equal 1 at `lambda_cut` and have the derivative `1 / lambda_cut` there,
//! so `DL` is continuously differentiable in the eigenvalues:
//! `dDL / dlambda_m = 1 / max(lambda_m, lambda_cut)`.
//!
//! `lambda_cut` is a variance: it has the units of the eigenvalues, length squared in the
//! shapes' own units, and is the noise level below which a mode is not worth its cost.

/// Relative noise level of the default `lambda_cut`: `lambda_cut = (NOISE * s)^2` with `s`
/// the RMS distance of the initial mean shape from its centroid (see [`default_lambda_cut`]).
pub const DEFAULT_RELATIVE_NOISE: f64 = 0.002;

/// The default `lambda_cut = (0.002 s)^2`: a noise of 0.2 % of the shape's size `s` (the RMS
/// distance of the mean shape's samples from their centroid, in the shapes' units). For the
/// IMM hands (about 300 pixels across) this is about half a pixel, the noise level Thodberg
/// used for them.
pub fn default_lambda_cut(mean_rms_radius: f64) -> f64 {
    (DEFAULT_RELATIVE_NOISE * mean_rms_radius).powi(2)
}

/// `DL` of eq. 47a for the eigenvalues `lambda` (any order; negative rounding noise counts
/// as 0).
pub fn description_length(lambda: &[f64], lambda_cut: f64) -> f64 {
    lambda
        .iter()
        .map(|&l| {
            let l = l.max(0.0);
            if l >= lambda_cut {
                1.0 + (l / lambda_cut).ln()
            } else {
                l / lambda_cut
            }
        })
        .sum()
}

/// `dDL / dlambda_m = 1 / max(lambda_m, lambda_cut)` for each eigenvalue.
pub fn description_length_derivative(lambda: &[f64], lambda_cut: f64) -> Vec<f64> {
    lambda.iter().map(|&l| 1.0 / l.max(lambda_cut)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn branches_meet_with_equal_slope() {
        let c = 0.3;
        let below = description_length(&[c * (1.0 - 1e-9)], c);
        let above = description_length(&[c * (1.0 + 1e-9)], c);
        assert!((below - 1.0).abs() < 1e-8 && (above - 1.0).abs() < 1e-8);
        let d = description_length_derivative(&[0.1, 0.3, 3.0], c);
        assert_eq!(d, vec![1.0 / c, 1.0 / c, 1.0 / 3.0]);
        // Finite differences of the value match the derivative.
        for &l in &[0.05, 0.29, 0.31, 2.0] {
            let h = 1e-7;
            let fd =
                (description_length(&[l + h], c) - description_length(&[l - h], c)) / (2.0 * h);
            assert!(
                (fd - description_length_derivative(&[l], c)[0]).abs() < 1e-6,
                "at {l}"
            );
        }
    }
}

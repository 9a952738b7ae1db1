//! The Wilson score interval of a success count: the 95% interval every judged success rate
//! is reported with, and the lower end forward selection's validation can be judged by
//! (`validation_lower_bound`, docs/friq-spec.md 9).

/// z for a two-sided 95% interval (the 0.975 quantile of the standard normal).
pub(crate) const Z95: f64 = 1.959_963_984_540_054;

/// The Wilson score interval for `successes` of `n` at z = 1.96 (Wilson 1927), clamped
/// to [0, 1]. Unlike the normal approximation it stays inside [0, 1] and is not empty at 0%
/// or 100%.
///
/// ```
/// let [low, high] = friq::workflow::wilson_interval(81, 263);
/// assert!((low - 0.2553).abs() < 1e-4 && (high - 0.3662).abs() < 1e-4);
/// assert_eq!(friq::workflow::wilson_interval(0, 20)[0], 0.0);
/// ```
pub fn wilson_interval(successes: usize, n: usize) -> [f64; 2] {
    if n == 0 {
        return [0.0, 1.0];
    }
    let (s, n) = (successes as f64, n as f64);
    let p = s / n;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denom;
    let half = Z95 * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denom;
    // At 0% and 100% the bound is 0 or 1 exactly; rounding would leave 1 - 2^-53.
    let low = if s == 0.0 {
        0.0
    } else {
        (centre - half).max(0.0)
    };
    let high = if s == n {
        1.0
    } else {
        (centre + half).min(1.0)
    };
    [low, high]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_intervals_match_published_values() {
        // Newcombe (1998), table I: 81/263 → 0.2553 .. 0.3662; 15/148 → 0.0624 .. 0.1605.
        let [lo, hi] = wilson_interval(81, 263);
        assert!(
            (lo - 0.2553).abs() < 5e-5 && (hi - 0.3662).abs() < 5e-5,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_interval(15, 148);
        assert!(
            (lo - 0.0624).abs() < 5e-5 && (hi - 0.1605).abs() < 5e-5,
            "{lo} {hi}"
        );
        let [lo, hi] = wilson_interval(0, 20);
        assert_eq!(lo, 0.0);
        assert!((hi - 0.1611).abs() < 5e-5, "{hi}");
        assert_eq!(wilson_interval(10, 10)[1], 1.0);
    }
}

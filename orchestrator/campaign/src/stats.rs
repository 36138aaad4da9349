//! Confidence intervals for a campaign's Monte-Carlo scores (MODEL.md
//! "Scores of one run"): Wilson for m(S), the normal interval for means.
//! Pure functions, tested against values computed by hand.

/// The two-sided 95 % normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Wilson score interval for `successes` in `trials`, within [0, 1].
/// Wilson rather than the normal p ± z·√(p(1−p)/n): that one collapses to a
/// zero width at p = 0 or 1, exactly where the paper's tables sit.
/// No trials say nothing: (0, 1).
pub fn wilson_interval(successes: u64, trials: u64, z: f64) -> (f64, f64) {
    if trials == 0 {
        return (0.0, 1.0);
    }
    let n = trials as f64;
    let p = successes as f64 / n;
    let z2 = z * z;
    let denominator = 1.0 + z2 / n;
    let centre = (p + z2 / (2.0 * n)) / denominator;
    let half = z * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt() / denominator;
    // At k = 0 and k = n one bound is exactly 0 or 1; rounding must not move it.
    let lo = if successes == 0 { 0.0 } else { centre - half };
    let hi = if successes >= trials {
        1.0
    } else {
        centre + half
    };
    (lo.max(0.0), hi.min(1.0))
}

/// A sample mean with the half-width of its normal confidence interval.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MeanInterval {
    pub mean: f64,
    pub half_width: f64,
    pub n: usize,
}

/// mean ± z·sd/√n with the sample standard deviation (n − 1). No values: a
/// NaN mean and width; one value: a width of 0 (nothing to estimate it from).
pub fn mean_interval(values: &[f64], z: f64) -> MeanInterval {
    let n = values.len();
    if n == 0 {
        return MeanInterval {
            mean: f64::NAN,
            half_width: f64::NAN,
            n,
        };
    }
    let mean = values.iter().sum::<f64>() / n as f64;
    let half_width = if n == 1 {
        0.0
    } else {
        let variance = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        z * variance.sqrt() / (n as f64).sqrt()
    };
    MeanInterval {
        mean,
        half_width,
        n,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(actual: f64, expected: f64, tolerance: f64) -> bool {
        (actual - expected).abs() <= tolerance
    }

    #[test]
    fn wilson_matches_hand_computed_intervals() {
        // z² = 1.959964² = 3.841459.
        // (8, 10): p = 0.8, z²/n = 0.384146, denominator = 1.384146;
        //   centre = (0.8 + 0.192073) / 1.384146 = 0.716740;
        //   half = 1.959964·√(0.016 + 0.009604) / 1.384146
        //        = 1.959964·0.160011 / 1.384146 = 0.226578;
        //   → (0.490162, 0.943318).
        // (0, 20): z²/n = 0.192073, denominator = 1.192073;
        //   centre = half = 0.096036 / 1.192073 = 0.080563; → (0, 0.161125).
        // (20, 20): the mirror image of (0, 20): (0.838875, 1).
        // (1, 2): p = 0.5, z²/n = 1.920729, denominator = 2.920729;
        //   centre = (0.5 + 0.960365) / 2.920729 = 0.5;
        //   half = 1.959964·√(0.125 + 0.240091) / 2.920729
        //        = 1.959964·0.604228 / 2.920729 = 0.405469; → (0.094531, 0.905469).
        // ((k, n), (lo, hi))
        type Case = ((u64, u64), (f64, f64));
        let cases: &[Case] = &[
            ((8, 10), (0.490162, 0.943318)),
            ((0, 20), (0.0, 0.161125)),
            ((20, 20), (0.838875, 1.0)),
            ((1, 2), (0.094531, 0.905469)),
        ];
        for &((k, n), (lo, hi)) in cases {
            let (a, b) = wilson_interval(k, n, Z95);
            assert!(
                close(a, lo, 1e-5) && close(b, hi, 1e-5),
                "Wilson({k}, {n}) = ({a}, {b}), expected ({lo}, {hi})"
            );
        }
    }

    #[test]
    fn wilson_edges_are_exact() {
        assert_eq!(wilson_interval(0, 0, Z95), (0.0, 1.0));
        assert_eq!(wilson_interval(0, 200, Z95).0, 0.0);
        assert_eq!(wilson_interval(200, 200, Z95).1, 1.0);
        // z = 0 is the point estimate.
        assert_eq!(wilson_interval(3, 4, 0.0), (0.75, 0.75));
        for n in 1..50 {
            for k in 0..=n {
                let (lo, hi) = wilson_interval(k, n, Z95);
                let p = k as f64 / n as f64;
                assert!(0.0 <= lo && lo <= p && p <= hi && hi <= 1.0, "({k}, {n})");
            }
        }
    }

    #[test]
    fn mean_interval_matches_hand_computed_values() {
        // [1, 2, 3, 4]: mean 2.5; squared deviations 2.25 + 0.25 + 0.25 + 2.25 = 5;
        // sd = √(5/3) = 1.290994; half = 1.959964·1.290994 / √4 = 1.265151.
        let m = mean_interval(&[1.0, 2.0, 3.0, 4.0], Z95);
        assert_eq!((m.mean, m.n), (2.5, 4));
        assert!(close(m.half_width, 1.265151, 1e-6), "{m:?}");
        // [300, 300, 300]: no spread, no width.
        let m = mean_interval(&[300.0; 3], Z95);
        assert_eq!((m.mean, m.half_width), (300.0, 0.0));
        // [70, 90]: mean 80, sd = √((100 + 100)/1) = 14.142136;
        // half = 1.959964·14.142136 / √2 = 19.599640.
        let m = mean_interval(&[70.0, 90.0], Z95);
        assert!(close(m.half_width, 19.599640, 1e-5), "{m:?}");
    }

    #[test]
    fn mean_interval_edges() {
        let empty = mean_interval(&[], Z95);
        assert!(empty.mean.is_nan() && empty.half_width.is_nan());
        assert_eq!(empty.n, 0);
        assert_eq!(
            mean_interval(&[85.0], Z95),
            MeanInterval {
                mean: 85.0,
                half_width: 0.0,
                n: 1
            }
        );
    }
}

//! The adaptive radar range of controller [P] (MODEL.md): a robot that sees
//! too few neighbours raises its power by β, up to S_u. The paper never
//! lowers it again.

/// S_i(k+1) from the number of neighbours detected at step k (self excluded)
/// and S_i(k).
pub fn next_range(
    neighbours: usize,
    range_km: f64,
    n_min: u32,
    step_km: f64,
    max_range_km: f64,
) -> f64 {
    // Compared as u64 so that a huge detection count cannot wrap.
    if (neighbours as u64) < u64::from(n_min) {
        (range_km + step_km).min(max_range_km)
    } else {
        range_km
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    #[test]
    fn grows_by_beta_below_n_min() {
        assert_eq!(next_range(0, 5.0, 5, 5.0, 50.0), 10.0);
        assert_eq!(next_range(4, 5.0, 5, 5.0, 50.0), 10.0);
    }

    #[test]
    fn growth_is_capped_at_s_u() {
        assert_eq!(next_range(2, 48.0, 5, 5.0, 50.0), 50.0);
        assert_eq!(next_range(2, 50.0, 5, 5.0, 50.0), 50.0);
    }

    #[test]
    fn unchanged_at_or_above_n_min() {
        assert_eq!(next_range(5, 5.0, 5, 5.0, 50.0), 5.0);
        assert_eq!(next_range(9, 15.0, 5, 5.0, 50.0), 15.0);
    }

    #[test]
    fn n_min_zero_never_grows() {
        assert_eq!(next_range(0, 5.0, 0, 5.0, 50.0), 5.0);
    }

    proptest! {
        #[test]
        fn never_shrinks_and_never_exceeds_s_u(
            neighbours in 0usize..20,
            n_min in 0u32..20,
            max in 0.0f64..100.0,
            frac in 0.0f64..=1.0,
            step in 0.0f64..20.0,
        ) {
            let range = frac * max;
            let next = next_range(neighbours, range, n_min, step, max);
            prop_assert!(next >= range);
            prop_assert!(next <= max);
        }
    }
}

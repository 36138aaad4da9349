//! The parallel circumcenter controller (MODEL.md "Parallel circumcenter").
//!
//! The robot aims at the centre T of the axis-aligned box around itself and
//! its detections, takes the full step Q = Ms·dt·T/‖T‖ towards it, and shrinks
//! it by the largest λ of a grid that keeps every detected neighbour inside
//! its radar range, so that no link it sees now is lost by its own move.

use glam::DVec3;

/// T: per axis, the midpoint of the minimum and maximum over {0} ∪ detections.
pub fn target(detections: &[DVec3]) -> DVec3 {
    let (lo, hi) = detections
        .iter()
        .fold((DVec3::ZERO, DVec3::ZERO), |(lo, hi), &r| {
            (lo.min(r), hi.max(r))
        });
    (lo + hi) * 0.5
}

/// Q: the full step of length `max_step_km` towards `target`; `None` when
/// there is no direction (T = 0 or not finite). With `clamp_to_target`, a
/// target closer than one full step is reached instead of overshot.
pub fn step(target: DVec3, max_step_km: f64, clamp_to_target: bool) -> Option<DVec3> {
    let distance = target.length();
    if !distance.is_finite() || distance == 0.0 {
        return None;
    }
    if clamp_to_target && distance < max_step_km {
        return Some(target);
    }
    Some(target * (max_step_km / distance))
}

/// Whether moving by `displacement` keeps every detection strictly inside
/// the range.
fn keeps_all_in_range(displacement: DVec3, detections: &[DVec3], range_km: f64) -> bool {
    detections
        .iter()
        .all(|&r| (displacement - r).length() < range_km)
}

/// The largest λ ∈ {1/M, 2/M, …, 1} with ‖λ·Q − R_j‖ < S for every
/// detection, or `None` if there is none. Scanning down from λ = 1 finds the
/// largest directly; taking the first from below would crawl by Ms·dt/M.
pub fn largest_feasible_lambda(
    q: DVec3,
    detections: &[DVec3],
    range_km: f64,
    steps: u32,
) -> Option<f64> {
    (1..=steps)
        .rev()
        // Divided, not accumulated, so λ = 1 is exactly 1.
        .map(|i| f64::from(i) / f64::from(steps))
        .find(|&lambda| keeps_all_in_range(q * lambda, detections, range_km))
}

/// v_i(k) = λ·Q/dt, or zero when there is no neighbour, no direction or no
/// feasible λ. `dt_s` must be positive; the largest step is Ms·dt.
pub fn velocity(
    detections: &[DVec3],
    range_km: f64,
    max_speed_km_s: f64,
    dt_s: f64,
    steps: u32,
    clamp_to_target: bool,
) -> DVec3 {
    if detections.is_empty() {
        return DVec3::ZERO;
    }
    let Some(q) = step(target(detections), max_speed_km_s * dt_s, clamp_to_target) else {
        return DVec3::ZERO;
    };
    match largest_feasible_lambda(q, detections, range_km, steps) {
        Some(lambda) => q * lambda / dt_s,
        None => DVec3::ZERO,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const EPS: f64 = 1e-12;

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    #[test]
    fn target_includes_self_at_the_origin() {
        assert_eq!(target(&[v(4.0, 0.0, 0.0)]), v(2.0, 0.0, 0.0));
        assert_eq!(target(&[v(-4.0, 2.0, 6.0)]), v(-2.0, 1.0, 3.0));
    }

    #[test]
    fn target_is_per_axis_midpoint_of_min_and_max() {
        let dets = [v(4.0, -1.0, 2.0), v(-2.0, 3.0, 1.0), v(1.0, 1.0, 5.0)];
        // x: [-2, 4], y: [-1, 3], z: [0, 5] (the origin is the z minimum).
        assert_eq!(target(&dets), v(1.0, 1.0, 2.5));
    }

    #[test]
    fn target_of_nothing_is_self() {
        assert_eq!(target(&[]), DVec3::ZERO);
    }

    #[test]
    fn step_points_at_target_with_full_length() {
        let q = step(v(3.0, 4.0, 0.0), 0.2, false).unwrap();
        assert!((q - v(0.12, 0.16, 0.0)).length() < EPS);
        assert!((q.length() - 0.2).abs() < EPS);
    }

    #[test]
    fn step_overshoots_a_close_target_unless_clamped() {
        let t = v(0.1, 0.0, 0.0);
        let q = step(t, 0.2, false).unwrap();
        assert!((q - v(0.2, 0.0, 0.0)).length() < EPS);
        assert_eq!(step(t, 0.2, true), Some(t));
        // A far target is not affected by the option.
        let far = v(10.0, 0.0, 0.0);
        assert_eq!(step(far, 0.2, true), step(far, 0.2, false));
    }

    #[test]
    fn step_has_no_direction_at_zero_or_non_finite_target() {
        assert_eq!(step(DVec3::ZERO, 0.2, false), None);
        assert_eq!(step(DVec3::ZERO, 0.2, true), None);
        assert_eq!(step(v(f64::NAN, 0.0, 0.0), 0.2, false), None);
        assert_eq!(step(v(f64::INFINITY, 0.0, 0.0), 0.2, false), None);
    }

    #[test]
    fn full_step_when_everything_stays_in_range() {
        let lambda = largest_feasible_lambda(v(0.2, 0.0, 0.0), &[v(1.0, 0.0, 0.0)], 5.0, 10);
        assert_eq!(lambda, Some(1.0));
    }

    #[test]
    fn a_neighbour_behind_forbids_the_full_step() {
        // ‖λ·(1,0,0) − (−4.5,0,0)‖ = λ + 4.5 < 5 ⇔ λ < 0.5; 0.5 itself is on
        // the boundary and the inequality is strict.
        let lambda = largest_feasible_lambda(v(1.0, 0.0, 0.0), &[v(-4.5, 0.0, 0.0)], 5.0, 10);
        assert_eq!(lambda, Some(0.4));
    }

    #[test]
    fn it_is_the_largest_feasible_not_the_first() {
        // λ + 4.2 < 5 ⇔ λ < 0.8: 0.1 ..= 0.7 are feasible, 0.7 is chosen.
        let lambda = largest_feasible_lambda(v(1.0, 0.0, 0.0), &[v(-4.2, 0.0, 0.0)], 5.0, 10);
        assert_ne!(lambda, Some(0.1));
        assert_eq!(lambda, Some(0.7));
    }

    #[test]
    fn none_feasible_when_neighbours_pull_apart() {
        // Ahead: 4.9 + 0.2λ < 5 ⇔ λ < 0.5. Behind: 5.2 − 0.2λ < 5 ⇔ λ > 1.
        let dets = [v(4.9, 0.0, 0.0), v(-5.2, 0.0, 0.0)];
        assert_eq!(
            largest_feasible_lambda(v(-0.2, 0.0, 0.0), &dets, 5.0, 10),
            None
        );
        assert_eq!(velocity(&dets, 5.0, 0.2, 1.0, 10, false), DVec3::ZERO);
    }

    #[test]
    fn no_grid_no_lambda() {
        assert_eq!(
            largest_feasible_lambda(v(0.2, 0.0, 0.0), &[v(1.0, 0.0, 0.0)], 5.0, 0),
            None
        );
    }

    #[test]
    fn velocity_is_zero_without_neighbours() {
        assert_eq!(velocity(&[], 5.0, 0.2, 1.0, 10, false), DVec3::ZERO);
    }

    #[test]
    fn velocity_is_zero_when_already_at_the_target() {
        let dets = [v(1.0, 0.0, 0.0), v(-1.0, 0.0, 0.0)];
        assert_eq!(velocity(&dets, 5.0, 0.2, 1.0, 10, false), DVec3::ZERO);
    }

    #[test]
    fn velocity_is_the_full_speed_towards_the_target() {
        let dets = [v(4.0, 0.0, 0.0)];
        assert!((velocity(&dets, 5.0, 0.2, 1.0, 10, false) - v(0.2, 0.0, 0.0)).length() < EPS);
        // The step is Ms·dt, so the speed does not depend on dt.
        assert!((velocity(&dets, 5.0, 0.2, 0.5, 10, false) - v(0.2, 0.0, 0.0)).length() < EPS);
    }

    #[test]
    fn velocity_is_scaled_by_the_chosen_lambda() {
        // Target (0.25, 0, 0) → Q = (1, 0, 0) with Ms·dt = 1. Ahead: 5 − λ <
        // 5.5 for every λ; behind: λ + 4.5 < 5.5 ⇔ λ < 1, so λ = 0.9.
        let dets = [v(-4.5, 0.0, 0.0), v(5.0, 0.0, 0.0)];
        let vel = velocity(&dets, 5.5, 1.0, 1.0, 10, false);
        assert!((vel - v(0.9, 0.0, 0.0)).length() < EPS, "{vel}");
    }

    /// A point strictly inside the ball of radius `range` (fraction < 1).
    fn inside(range: f64) -> impl Strategy<Value = DVec3> {
        (-1.0f64..1.0, -1.0f64..1.0, -1.0f64..1.0, 0.0f64..0.999)
            .prop_map(move |(x, y, z, frac)| DVec3::new(x, y, z).normalize_or_zero() * frac * range)
    }

    fn case() -> impl Strategy<Value = (Vec<DVec3>, f64, f64, f64, u32)> {
        (0.5f64..50.0, 0.0f64..1.0, 0.1f64..5.0, 1u32..30).prop_flat_map(
            |(range, speed, dt, steps)| {
                (
                    prop::collection::vec(inside(range), 0..12),
                    Just(range),
                    Just(speed),
                    Just(dt),
                    Just(steps),
                )
            },
        )
    }

    proptest! {
        #[test]
        fn the_step_is_bounded_and_keeps_every_neighbour_in_range(
            (dets, range, speed, dt, steps) in case(),
            clamp in any::<bool>(),
        ) {
            let vel = velocity(&dets, range, speed, dt, steps, clamp);
            let moved = vel * dt;
            prop_assert!(moved.length() <= speed * dt + 1e-9);
            if moved != DVec3::ZERO {
                for r in &dets {
                    prop_assert!((moved - *r).length() < range);
                }
            }
        }

        #[test]
        fn the_lambda_is_feasible_and_no_larger_grid_lambda_is(
            (dets, range, speed, dt, steps) in case(),
        ) {
            let Some(q) = step(target(&dets), speed * dt, false) else {
                return Ok(());
            };
            let found = largest_feasible_lambda(q, &dets, range, steps);
            let first_larger = match found {
                Some(lambda) => {
                    prop_assert!(keeps_all_in_range(q * lambda, &dets, range));
                    // λ = i/M exactly, so i is recovered by rounding.
                    (lambda * f64::from(steps)).round() as u32 + 1
                }
                None => 1,
            };
            for i in first_larger..=steps {
                let lambda = f64::from(i) / f64::from(steps);
                prop_assert!(!keeps_all_in_range(q * lambda, &dets, range));
            }
        }
    }
}

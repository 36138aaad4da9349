//! The dispersion law (MODEL.md "Tasks: dispersion"): with k neighbours
//! within the safe radius t = safety·S, a robot is pushed away from every
//! detection closer than S by a spring of length S; with fewer, it is
//! pulled to the centroid of its detections. Either way the velocity is
//! gain times that displacement, clamped to Ms, and a line search over
//! λ ∈ {1/M, …, 1} (the paper's grid) takes the largest step that keeps
//! min(k, those within t now) detections within t, were they to stay
//! still; no such step: it stays. The radar range it keeps is S. The keys
//! and their bounds are the model's ([`Dispersion`]).
//!
//! Every formula is computed in the order MODEL.md gives, so that Python's
//! `dispersion_velocity` gives the same bits.

use glam::DVec3;
use swarm_model::task::Dispersion;

use super::Decision;
use super::flocking::clamp_speed;

/// How many of `detections` are within `radius` of `from`.
fn within(from: DVec3, detections: &[DVec3], radius: f64) -> usize {
    detections
        .iter()
        .filter(|&&r| (from - r).length() <= radius)
        .count()
}

/// The displacement the law wants (km), before the gain: the springs'
/// push, or the way to the centroid.
fn wanted(p: &Dispersion, detections: &[DVec3], close: usize) -> DVec3 {
    let range = p.range_km;
    if close >= p.k as usize {
        let mut u = DVec3::ZERO;
        for &r in detections {
            let d = r.length();
            if d > 0.0 && d < range {
                u += r * ((d - range) / d);
            }
        }
        u
    } else {
        let mut sum = DVec3::ZERO;
        for &r in detections {
            sum += r;
        }
        sum / detections.len() as f64
    }
}

/// v_i(k): the law's velocity, or zero without detections or without a
/// feasible step. `dt_s` must be positive.
pub fn velocity(
    p: &Dispersion,
    detections: &[DVec3],
    max_speed_km_s: f64,
    dt_s: f64,
    steps: u32,
) -> DVec3 {
    if detections.is_empty() {
        return DVec3::ZERO;
    }
    let safe = p.safety * p.range_km;
    let close = within(DVec3::ZERO, detections, safe);
    let w = clamp_speed(wanted(p, detections, close) * p.gain, max_speed_km_s);
    let keep = close.min(p.k as usize);
    (1..=steps)
        .rev()
        .map(|i| f64::from(i) / f64::from(steps))
        .find(|&lambda| within((w * lambda) * dt_s, detections, safe) >= keep)
        .map_or(DVec3::ZERO, |lambda| w * lambda)
}

/// The velocity, and the law's range as the next radar range (at most S_u).
pub fn decide(
    p: &Dispersion,
    detections: &[DVec3],
    max_speed_km_s: f64,
    dt_s: f64,
    steps: u32,
    max_range_km: f64,
) -> Decision {
    Decision {
        velocity_km_s: velocity(p, detections, max_speed_km_s, dt_s, steps),
        next_range_km: p.range_km.min(max_range_km),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn x(d: f64) -> DVec3 {
        DVec3::new(d, 0.0, 0.0)
    }

    fn p(k: u32) -> Dispersion {
        Dispersion {
            k,
            ..Dispersion::default()
        }
    }

    #[test]
    fn with_enough_neighbours_it_moves_away_from_them() {
        // k = 1, one neighbour 2 km east (range 10, safe radius 8): the
        // spring pushes west, clamped to Ms, and the neighbour stays within 8.
        let v = velocity(&p(1), &[x(2.0)], 0.2, 1.0, 10);
        assert!((v - x(-0.2)).length() < 1e-15, "{v}");
    }

    #[test]
    fn it_never_leaves_its_kth_neighbour_beyond_the_safe_radius() {
        // The only neighbour 7.9 km east: the spring's full step west
        // (0.05 × 2.1 km) would put it 8.005 km away; λ = 0.9 keeps it
        // within 8.
        let v = velocity(&p(1), &[x(7.9)], 0.2, 1.0, 10);
        assert!((v - x(-0.105 * 0.9)).length() < 1e-12, "{v}");
        // At the safe radius already: no step keeps it.
        assert_eq!(velocity(&p(1), &[x(8.0)], 0.2, 1.0, 10), DVec3::ZERO);
    }

    #[test]
    fn with_too_few_it_gathers_to_their_centroid() {
        // k = 3 but one neighbour within 8 km and one at 9 km: pulled to
        // the centroid (5.5, 0, 0), clamped, and the one within 8 kept.
        let v = velocity(&p(3), &[x(2.0), x(9.0)], 0.2, 1.0, 10);
        assert!((v - x(0.2)).length() < 1e-15, "{v}");
        // A slow gain stays below Ms: 0.01 × 5.5 km.
        let slow = Dispersion { gain: 0.01, ..p(3) };
        let v = velocity(&slow, &[x(2.0), x(9.0)], 0.2, 1.0, 10);
        assert!((v - x(0.055)).length() < 1e-15, "{v}");
    }

    #[test]
    fn nothing_seen_or_coincident_or_balanced_stays() {
        assert_eq!(velocity(&p(1), &[], 0.2, 1.0, 10), DVec3::ZERO);
        assert_eq!(velocity(&p(1), &[DVec3::ZERO], 0.2, 1.0, 10), DVec3::ZERO);
        assert_eq!(
            velocity(&p(1), &[x(3.0), x(-3.0)], 0.2, 1.0, 10),
            DVec3::ZERO
        );
        // Beyond the range: no spring (k = 0 never gathers).
        assert_eq!(velocity(&p(0), &[x(10.5)], 0.2, 1.0, 10), DVec3::ZERO);
        let d = decide(&p(1), &[], 0.2, 1.0, 10, 50.0);
        assert_eq!(d.next_range_km, 10.0);
        assert_eq!(decide(&p(1), &[], 0.2, 1.0, 10, 6.0).next_range_km, 6.0);
    }

    proptest! {
        #[test]
        fn bounded_and_keeps_its_neighbours_were_they_still(
            dets in prop::collection::vec(prop::array::uniform3(-12.0f64..12.0), 0..20),
            k in 0u32..6,
            ms in 0.01f64..1.0,
            dt in 0.1f64..3.0,
            steps in 1u32..20,
        ) {
            let dets: Vec<DVec3> = dets.into_iter().map(DVec3::from_array).collect();
            let law = p(k);
            let v = velocity(&law, &dets, ms, dt, steps);
            prop_assert!(v.is_finite());
            prop_assert!(v.length() <= ms * (1.0 + 1e-12));
            let safe = law.safety * law.range_km;
            let before = within(DVec3::ZERO, &dets, safe);
            if v != DVec3::ZERO {
                prop_assert!(within(v * dt, &dets, safe) >= before.min(k as usize));
            }
        }
    }
}

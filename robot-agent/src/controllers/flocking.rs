//! The flocking law (MODEL.md "Tasks: flocking"): Olfati-Saber's
//! gradient-based term over the robot's own detections within the
//! interaction range, as a velocity times a gain, plus the common
//! migration velocity, clamped to Ms. The radar range it keeps is the
//! interaction range r = κ·d. The keys and their bounds are the model's
//! ([`Flocking`]).
//!
//! Every formula is computed in the order MODEL.md gives ("The arithmetic,
//! to the bit"), so that Python's `flocking_velocity` gives the same bits.

use glam::DVec3;
use swarm_model::task::Flocking;

use super::Decision;

/// σ₁(x) = x / √(1 + x²).
fn sigma_1(x: f64) -> f64 {
    x / (1.0 + x * x).sqrt()
}

/// The σ-norm of a vector of squared length `n2`: (√(1 + ε·n2) − 1)/ε.
fn sigma_norm(n2: f64, epsilon: f64) -> f64 {
    ((1.0 + epsilon * n2).sqrt() - 1.0) / epsilon
}

/// ρ_h(x): 1 below h, a half cosine from 1 down to 0 between h and 1, 0
/// beyond (x ≥ 0 here).
fn bump(x: f64, h: f64) -> f64 {
    if x < h {
        1.0
    } else if x <= 1.0 {
        (1.0 + (std::f64::consts::PI * ((x - h) / (1.0 - h))).cos()) / 2.0
    } else {
        0.0
    }
}

/// The constants of φ_α: r_α = ‖r‖_σ, d_α = ‖d‖_σ and c = |a − b|/√(4ab).
struct Action {
    r_alpha: f64,
    d_alpha: f64,
    c: f64,
}

impl Action {
    fn of(p: &Flocking) -> Self {
        let (r, d) = (p.interaction_range_km(), p.spacing_km);
        Self {
            r_alpha: sigma_norm(r * r, p.epsilon),
            d_alpha: sigma_norm(d * d, p.epsilon),
            c: (p.a - p.b).abs() / (4.0 * p.a * p.b).sqrt(),
        }
    }

    /// φ_α(z) = ρ_h(z / r_α) · φ(z − d_α), φ(y) = ((a + b)·σ₁(y + c) + (a − b))/2.
    fn at(&self, p: &Flocking, z: f64) -> f64 {
        let y = z - self.d_alpha;
        let phi = ((p.a + p.b) * sigma_1(y + self.c) + (p.a - p.b)) / 2.0;
        bump(z / self.r_alpha, p.bump_h) * phi
    }
}

/// Scales `w` down to `max_speed` when faster, as the paper's step does.
pub(crate) fn clamp_speed(w: DVec3, max_speed_km_s: f64) -> DVec3 {
    let speed = w.length();
    if speed > max_speed_km_s {
        w * (max_speed_km_s / speed)
    } else {
        w
    }
}

/// v = clamp(gain · Σ_j φ_α(‖R_j‖_σ)·R_j/√(1 + ε‖R_j‖²) + migration, Ms).
pub fn velocity(p: &Flocking, detections: &[DVec3], max_speed_km_s: f64) -> DVec3 {
    let action = Action::of(p);
    let mut u = DVec3::ZERO;
    for &r in detections {
        let n2 = r.length_squared();
        let s = (1.0 + p.epsilon * n2).sqrt();
        let z = (s - 1.0) / p.epsilon;
        u += (r / s) * action.at(p, z);
    }
    let w = u * p.gain + DVec3::from_array(p.migration_km_s);
    clamp_speed(w, max_speed_km_s)
}

/// The velocity, and the interaction range as the next radar range (at
/// most S_u).
pub fn decide(
    p: &Flocking,
    detections: &[DVec3],
    max_speed_km_s: f64,
    max_range_km: f64,
) -> Decision {
    Decision {
        velocity_km_s: velocity(p, detections, max_speed_km_s),
        next_range_km: p.interaction_range_km().min(max_range_km),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn still() -> Flocking {
        Flocking {
            migration_km_s: [0.0; 3],
            ..Flocking::default()
        }
    }

    fn x(d: f64) -> DVec3 {
        DVec3::new(d, 0.0, 0.0)
    }

    #[test]
    fn a_neighbour_at_the_spacing_exerts_nothing() {
        let p = still();
        let v = velocity(&p, &[x(p.spacing_km)], 0.2);
        assert!(v.length() < 1e-15, "{v}");
    }

    #[test]
    fn too_close_repels_too_far_attracts_beyond_r_nothing() {
        let p = still();
        assert!(
            velocity(&p, &[x(3.0)], 0.2).x < 0.0,
            "closer than d = 5: away"
        );
        assert!(
            velocity(&p, &[x(5.5)], 0.2).x > 0.0,
            "between d and r = 6: towards"
        );
        assert_eq!(velocity(&p, &[x(6.5)], 0.2), DVec3::ZERO, "beyond r");
        // Symmetric neighbours cancel.
        assert_eq!(velocity(&p, &[x(3.0), x(-3.0)], 0.2), DVec3::ZERO);
    }

    #[test]
    fn the_bump_is_one_then_falls_to_zero() {
        assert_eq!(bump(0.0, 0.2), 1.0);
        assert_eq!(bump(0.1999, 0.2), 1.0);
        assert_eq!(bump(0.2, 0.2), 1.0);
        assert!((bump(0.6, 0.2) - 0.5).abs() < 1e-15);
        assert!(bump(1.0, 0.2).abs() < 1e-15);
        assert_eq!(bump(1.01, 0.2), 0.0);
    }

    #[test]
    fn phi_alpha_vanishes_at_the_spacing_and_beyond_the_range() {
        // a ≠ b: c shifts φ so that φ(0) = 0 still.
        let p = Flocking {
            a: 2.0,
            b: 8.0,
            ..still()
        };
        let action = Action::of(&p);
        assert!(action.at(&p, action.d_alpha).abs() < 1e-12);
        assert_eq!(action.at(&p, action.r_alpha * 1.001), 0.0);
        assert!(action.at(&p, action.d_alpha * 0.5) < 0.0);
    }

    #[test]
    fn no_neighbour_migrates_and_the_speed_is_clamped() {
        let p = Flocking::default();
        assert_eq!(velocity(&p, &[], 0.2), DVec3::from_array(p.migration_km_s));
        let p = Flocking { gain: 1.0, ..p };
        let crowd = [x(0.5); 4];
        let v = velocity(&p, &crowd, 0.2);
        assert!((v.length() - 0.2).abs() < 1e-15 && v.x < 0.0, "{v}");
        let d = decide(&p, &crowd, 0.2, 50.0);
        assert_eq!(d.next_range_km, 6.0);
        assert_eq!(decide(&p, &crowd, 0.2, 4.0).next_range_km, 4.0);
    }

    proptest! {
        #[test]
        fn never_faster_than_ms_and_always_finite(
            dets in prop::collection::vec(prop::array::uniform3(-20.0f64..20.0), 0..30),
            ms in 0.01f64..1.0,
        ) {
            let dets: Vec<DVec3> = dets.into_iter().map(DVec3::from_array).collect();
            let v = velocity(&Flocking::default(), &dets, ms);
            prop_assert!(v.is_finite());
            prop_assert!(v.length() <= ms * (1.0 + 1e-12));
        }
    }
}

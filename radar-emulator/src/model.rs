//! The radar model as pure functions over a tick's true states: who each
//! robot detects (the model's one rule, [`sees`](swarm_model::sensing::sees)), with what noise, in
//! what order.
//!
//! Every random number comes from a stream keyed by (observer, target,
//! tick), so a detection's noise does not depend on which other robots exist
//! or on the order the radar serves the observers in.

use glam::DVec3;
use rand::seq::SliceRandom;
use swarm_model::sensing::sees;
use swarm_model::streams::{Purpose, gaussian3, stream};
use swarm_model::{Body, in_plane};

/// What the radar model needs besides the true states.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RadarParams {
    pub seed: u64,
    /// D_R, measurement noise std per axis.
    pub noise_km: f64,
    /// Planar mode: no noise in z, so a detection's z is the true dz.
    pub planar: bool,
}

/// Observer `id`'s detections at `tick` from the true states (index =
/// id − 1): every robot j it sees, as u_j − u_i plus noise from
/// stream(seed, RadarNoise, i, j, tick) (planar: its x and y only). The list is then shuffled with
/// stream(seed, DetectionOrder, i, 0, tick) so that its order does not leak
/// ids. `out` is cleared first and reused, so a warm buffer never
/// allocates. A dead or unknown observer detects nothing.
pub fn detect(params: &RadarParams, id: u32, tick: u64, bodies: &[Body], out: &mut Vec<[f64; 3]>) {
    detect_among(params, id, tick, bodies, 0..bodies.len(), out);
}

/// [`detect`] looking only at `candidates` (indices, ascending), which
/// must hold every robot in the observer's range — a spatial index's
/// answer. The result is then [`detect`]'s exactly.
pub fn detect_among(
    params: &RadarParams,
    id: u32,
    tick: u64,
    bodies: &[Body],
    candidates: impl IntoIterator<Item = usize>,
    out: &mut Vec<[f64; 3]>,
) {
    out.clear();
    let Some(from) = (id as usize).checked_sub(1).and_then(|i| bodies.get(i)) else {
        return;
    };
    let observer = id as usize - 1;
    let seen = candidates
        .into_iter()
        .filter(|&j| j != observer)
        .filter_map(|j| sees(from, &bodies[j]).map(|r| (j, r)));
    for (index, relative) in seen {
        let other = index as u32 + 1;
        let mut rng = stream(params.seed, Purpose::RadarNoise, id, other, tick);
        let noise = DVec3::from_array(gaussian3(&mut rng, params.noise_km));
        let noise = if params.planar {
            in_plane(noise)
        } else {
            noise
        };
        out.push((relative + noise).to_array());
    }
    out.shuffle(&mut stream(
        params.seed,
        Purpose::DetectionOrder,
        id,
        0,
        tick,
    ));
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const QUIET: RadarParams = RadarParams {
        seed: 7,
        noise_km: 0.0,
        planar: false,
    };

    fn body(position: [f64; 3], range_km: f64) -> Body {
        Body::new(DVec3::from_array(position), range_km)
    }

    fn dead(position: [f64; 3]) -> Body {
        let mut b = body(position, 5.0);
        b.destroy(swarm_model::DeathCause::Random);
        b
    }

    fn detections(params: &RadarParams, id: u32, tick: u64, bodies: &[Body]) -> Vec<[f64; 3]> {
        let mut out = Vec::new();
        detect(params, id, tick, bodies, &mut out);
        out
    }

    fn sorted(mut v: Vec<[f64; 3]>) -> Vec<[f64; 3]> {
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        v
    }

    #[test]
    fn detects_relative_positions_within_range_inclusive() {
        let bodies = [
            body([1.0, 1.0, 1.0], 5.0),
            body([6.0, 1.0, 1.0], 5.0), // exactly at S: detected
            body([1.0, 4.0, 1.0], 5.0),
            body([1.0, 1.0, 6.5], 5.0), // beyond S
        ];
        let got = sorted(detections(&QUIET, 1, 0, &bodies));
        assert_eq!(got, vec![[0.0, 3.0, 0.0], [5.0, 0.0, 0.0]]);
    }

    #[test]
    fn the_graph_is_directed() {
        let bodies = [body([0.0; 3], 10.0), body([8.0, 0.0, 0.0], 5.0)];
        assert_eq!(detections(&QUIET, 1, 0, &bodies), vec![[8.0, 0.0, 0.0]]);
        assert!(detections(&QUIET, 2, 0, &bodies).is_empty());
    }

    #[test]
    fn self_is_never_detected() {
        let bodies = [body([0.0; 3], 50.0), body([0.0; 3], 50.0)];
        // Robot 2 sits on robot 1: one detection at the origin, not two.
        assert_eq!(detections(&QUIET, 1, 0, &bodies), vec![[0.0; 3]]);
        assert!(detections(&QUIET, 1, 0, &bodies[..1]).is_empty());
    }

    #[test]
    fn dead_robots_are_never_detected_and_detect_nothing() {
        let bodies = [
            body([0.0; 3], 50.0),
            dead([1.0, 0.0, 0.0]),
            body([2.0, 0.0, 0.0], 50.0),
        ];
        assert_eq!(detections(&QUIET, 1, 0, &bodies), vec![[2.0, 0.0, 0.0]]);
        assert!(detections(&QUIET, 2, 0, &bodies).is_empty());
    }

    #[test]
    fn unknown_observers_detect_nothing() {
        let bodies = [body([0.0; 3], 50.0), body([1.0, 0.0, 0.0], 50.0)];
        assert!(detections(&QUIET, 0, 0, &bodies).is_empty());
        assert!(detections(&QUIET, 3, 0, &bodies).is_empty());
    }

    #[test]
    fn the_buffer_is_cleared_and_reused() {
        let bodies = [body([0.0; 3], 50.0), body([1.0, 0.0, 0.0], 50.0)];
        let mut out = vec![[9.0; 3]; 4];
        detect(&QUIET, 1, 0, &bodies, &mut out);
        assert_eq!(out, vec![[1.0, 0.0, 0.0]]);
        let capacity = out.capacity();
        detect(&QUIET, 1, 1, &bodies, &mut out);
        assert_eq!(out.capacity(), capacity);
    }

    /// Robot 1 at the origin, robots 2..=n on the x axis at x = id: without
    /// shuffling the list would come out sorted by id.
    fn line(n: u32) -> Vec<Body> {
        (1..=n)
            .map(|id| body([f64::from(id - 1), 0.0, 0.0], 100.0))
            .collect()
    }

    #[test]
    fn order_is_shuffled_but_deterministic() {
        let bodies = line(10);
        let in_id_order: Vec<[f64; 3]> = (1..10).map(|x| [f64::from(x), 0.0, 0.0]).collect();
        let mut shuffled_somewhere = false;
        for seed in 0..20 {
            let params = RadarParams {
                seed,
                noise_km: 0.0,
                planar: false,
            };
            let a = detections(&params, 1, 3, &bodies);
            assert_eq!(a, detections(&params, 1, 3, &bodies));
            assert_eq!(sorted(a.clone()), in_id_order);
            shuffled_somewhere |= a != in_id_order;
        }
        assert!(shuffled_somewhere);
    }

    #[test]
    fn order_changes_with_the_tick() {
        let bodies = line(10);
        let orders: Vec<_> = (0..5)
            .map(|tick| detections(&QUIET, 1, tick, &bodies))
            .collect();
        assert!(orders.iter().any(|o| *o != orders[0]));
    }

    #[test]
    fn noise_has_spread_d_r_and_no_bias() {
        let params = RadarParams {
            seed: 3,
            noise_km: 0.5,
            planar: false,
        };
        let bodies = [body([0.0; 3], 50.0), body([10.0, -2.0, 4.0], 50.0)];
        let n = 20_000;
        let (mut sum, mut sum_sq) = (DVec3::ZERO, DVec3::ZERO);
        for tick in 0..n {
            let got = detections(&params, 1, tick, &bodies);
            assert_eq!(got.len(), 1);
            let error = DVec3::from_array(got[0]) - DVec3::new(10.0, -2.0, 4.0);
            sum += error;
            sum_sq += error * error;
        }
        let mean = sum / n as f64;
        let std = (sum_sq / n as f64 - mean * mean).powf(0.5);
        assert!(mean.abs().max_element() < 0.02, "mean {mean}");
        assert!(
            (std - DVec3::splat(0.5)).abs().max_element() < 0.02,
            "std {std}"
        );
    }

    #[test]
    fn a_planar_radar_gives_the_true_dz_and_the_same_x_and_y_noise() {
        let solid = RadarParams {
            seed: 5,
            noise_km: 0.2,
            planar: false,
        };
        let flat = RadarParams {
            planar: true,
            ..solid
        };
        // Robots at different heights: the range is still a 3D distance.
        let bodies = [
            body([0.0, 0.0, 1.5], 6.0),
            body([3.0, 1.0, 1.5], 6.0),
            body([-2.0, 2.0, -1.25], 6.0),
            body([0.0, 0.0, 7.0], 6.0),
            body([1.0, 1.0, 0.0], 6.0),
        ];
        for tick in 0..50 {
            let (a, b) = (
                detections(&solid, 1, tick, &bodies),
                detections(&flat, 1, tick, &bodies),
            );
            assert_eq!(a.len(), 4, "robot 4 is 5.5 km above: in range");
            assert_eq!(b.len(), a.len());
            for (a, b) in a.iter().zip(&b) {
                assert_eq!((a[0], a[1]), (b[0], b[1]), "tick {tick}");
                assert!([0.0, -2.75, 5.5, -1.5].contains(&b[2]), "{b:?}");
            }
            let mut dz: Vec<f64> = b.iter().map(|d| d[2]).collect();
            dz.sort_by(f64::total_cmp);
            assert_eq!(dz, [-2.75, -1.5, 0.0, 5.5]);
        }
    }

    #[test]
    fn noise_is_fresh_per_ordered_pair_and_tick() {
        let params = RadarParams {
            seed: 3,
            noise_km: 0.1,
            planar: false,
        };
        let bodies = [body([0.0; 3], 50.0), body([0.0; 3], 50.0)];
        let at = |id, tick| detections(&params, id, tick, &bodies)[0];
        let a = at(1, 0);
        // 1 sees 2 at −(2 sees 1) without noise; with noise they differ.
        let b = at(2, 0);
        assert_ne!(a, [-b[0], -b[1], -b[2]]);
        assert_ne!(a, at(1, 1));
        assert_eq!(a, at(1, 0));
    }

    #[test]
    fn a_far_robot_does_not_change_the_others_noise() {
        let params = RadarParams {
            seed: 11,
            noise_km: 0.3,
            planar: false,
        };
        let mut bodies = vec![
            body([0.0; 3], 5.0),
            body([1.0, 0.0, 0.0], 5.0),
            body([0.0, 2.0, 0.0], 5.0),
            body([0.0, 0.0, 3.0], 5.0),
        ];
        let before: Vec<_> = (1..=4)
            .map(|id| sorted(detections(&params, id, 9, &bodies)))
            .collect();
        bodies.push(body([40.0, 40.0, 40.0], 5.0));
        let after: Vec<_> = (1..=4)
            .map(|id| sorted(detections(&params, id, 9, &bodies)))
            .collect();
        assert_eq!(before, after);
        // And a robot in the middle of the list removed (killed) leaves the
        // others' noise alone too.
        bodies[1].destroy(swarm_model::DeathCause::Random);
        let without_2 = sorted(detections(&params, 1, 9, &bodies));
        let mut expected = before[0].clone();
        let nearest_2 = (0..expected.len())
            .min_by(|&a, &b| {
                let d = |k: usize| (DVec3::from_array(expected[k]) - DVec3::X).length();
                d(a).total_cmp(&d(b))
            })
            .unwrap();
        expected.remove(nearest_2);
        assert_eq!(without_2, expected);
    }

    fn frame() -> impl Strategy<Value = Vec<Body>> {
        prop::collection::vec(
            (
                prop::array::uniform3(-30.0f64..30.0),
                0.0f64..50.0,
                prop::bool::weighted(0.8),
            ),
            1..15,
        )
        .prop_map(|robots| {
            robots
                .into_iter()
                .map(|(p, range, alive)| {
                    let mut b = body(p, range);
                    if !alive {
                        b.destroy(swarm_model::DeathCause::Random);
                    }
                    b
                })
                .collect()
        })
    }

    proptest! {
        #[test]
        fn never_beyond_range_and_exactly_the_robots_within_it(
            bodies in frame(),
            seed in any::<u64>(),
            tick in any::<u64>(),
        ) {
            let params = RadarParams {
                seed,
                noise_km: 0.0,
                planar: false,
            };
            let mut out = Vec::new();
            for id in 1..=bodies.len() as u32 {
                detect(&params, id, tick, &bodies, &mut out);
                let me = bodies[id as usize - 1];
                let here = me.position;
                for d in &out {
                    prop_assert!(DVec3::from_array(*d).length() <= me.range_km + 1e-9);
                }
                let within = if me.is_alive() {
                    bodies
                        .iter()
                        .enumerate()
                        .filter(|&(j, b)| {
                            j + 1 != id as usize
                                && b.is_alive()
                                && (b.position - here).length() <= me.range_km
                        })
                        .count()
                } else {
                    0
                };
                prop_assert_eq!(out.len(), within);
            }
        }
    }
}

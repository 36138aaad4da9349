//! Flocking (MODEL.md "Tasks: flocking"): Olfati-Saber's gradient-based
//! α-lattice ("Flocking for multi-agent dynamic systems", IEEE TAC 51(3),
//! 2006, Algorithm 1), each robot on its own anonymous detections within
//! the interaction range r = κ·d, plus a common migration velocity (the
//! γ-agent's constant velocity: without a common heading the order
//! parameter means nothing). Our robots are kinematic, so the gradient
//! term is a velocity times a gain, clamped to Ms; robot-agent's law is
//! `controllers/flocking.rs`, Python's `flocking_velocity`. Velocity
//! alignment is left out: detections carry no ids, so a neighbour's
//! velocity cannot be told from successive detections.
//!
//! Success: the normalised deviation energy under a bound, with the
//! proximity graph in one piece, for a hold time. The run goes on to the
//! horizon, so that a failure after success is seen.

use serde::{Deserialize, Serialize};

use super::{
    Metrics, Outcome, OutcomeTracker, TaskContext, TaskError, TickState, ensure, ensure_finite,
    ticks_in,
};
use crate::graph;

/// `[task] kind = "flocking"`: Olfati-Saber's symbols in brackets.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Flocking {
    /// [d] the desired distance between neighbours (km).
    pub spacing_km: f64,
    /// [κ] the interaction range over the spacing: r = κ·d, also the radar
    /// range the law keeps.
    pub range_ratio: f64,
    /// [ε] of the σ-norm ‖z‖_σ = (√(1 + ε‖z‖²) − 1)/ε.
    pub epsilon: f64,
    /// [h] where the bump function ρ_h starts to fall from 1 to 0.
    pub bump_h: f64,
    /// [a], [b] of the action function φ: attraction a, repulsion b,
    /// 0 < a ≤ b.
    pub a: f64,
    pub b: f64,
    /// The velocity per unit of the gradient term (km/s).
    pub gain: f64,
    /// Every robot's common velocity (km/s), at most Ms.
    pub migration_km_s: [f64; 3],
    /// Two robots closer than this collide (km).
    pub collision_km: f64,
    /// Success: the deviation energy under this bound...
    pub success_energy: f64,
    /// ...at every tick of this long (s).
    pub hold_s: f64,
}

impl Default for Flocking {
    fn default() -> Self {
        Self {
            spacing_km: 5.0,
            range_ratio: 1.2,
            epsilon: 0.1,
            bump_h: 0.2,
            a: 5.0,
            b: 5.0,
            gain: 0.01,
            migration_km_s: [0.05, 0.0, 0.0],
            collision_km: 0.5,
            success_energy: 0.01,
            hold_s: 10.0,
        }
    }
}

/// The per-tick metrics' names.
pub const METRICS: &[&str] = &[
    "cohesion_radius_km",
    "min_distance_km",
    "collisions",
    "deviation_energy",
    "relative_connectivity",
    "order",
];

/// One tick's metrics, over the live robots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMetrics {
    /// The largest distance to their centroid.
    pub cohesion_radius_km: f64,
    /// The smallest distance between two (0 for fewer than two).
    pub min_distance_km: f64,
    /// Pairs closer than `collision_km`.
    pub collisions: u32,
    /// E(q)/d²: over the proximity graph (pairs closer than r), the sum
    /// of (‖q_j − q_i‖ − d)² over its edges, each once, divided by (its
    /// edges + 1) and by d².
    pub deviation_energy: f64,
    /// rank(L)/(n − 1) of the proximity graph: (n − its components)/(n − 1),
    /// 1 in one piece (and for one robot).
    pub relative_connectivity: f64,
    /// |Σ vᵢ/‖vᵢ‖| / n from the world's velocities: 1 when all move one
    /// way; a robot standing still has no heading and adds nothing, so a
    /// swarm at rest has order 0.
    pub order: f64,
}

impl Metrics for TickMetrics {
    fn values(&self) -> Vec<f64> {
        vec![
            self.cohesion_radius_km,
            self.min_distance_km,
            f64::from(self.collisions),
            self.deviation_energy,
            self.relative_connectivity,
            self.order,
        ]
    }
}

/// Flocking's own scores of one run; its score is the deviation energy.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    #[serde(flatten)]
    pub outcome: Outcome,
    /// At the last tick.
    #[serde(flatten)]
    pub last: TickMetrics,
    /// The most pairs in collision at one tick.
    pub collisions_max: u32,
}

impl Flocking {
    /// r = κ·d (km).
    pub fn interaction_range_km(&self) -> f64 {
        self.range_ratio * self.spacing_km
    }

    pub fn validate(&self, context: &TaskContext) -> Result<(), TaskError> {
        let m = self.migration_km_s;
        ensure_finite(&[
            ("spacing_km", self.spacing_km),
            ("range_ratio", self.range_ratio),
            ("epsilon", self.epsilon),
            ("bump_h", self.bump_h),
            ("a", self.a),
            ("b", self.b),
            ("gain", self.gain),
            ("migration_km_s[0]", m[0]),
            ("migration_km_s[1]", m[1]),
            ("migration_km_s[2]", m[2]),
            ("collision_km", self.collision_km),
            ("success_energy", self.success_energy),
            ("hold_s", self.hold_s),
        ])?;
        ensure(
            self.spacing_km > 0.0,
            "spacing_km",
            self.spacing_km,
            "must be > 0",
        )?;
        ensure(
            self.range_ratio > 1.0,
            "range_ratio",
            self.range_ratio,
            "must be > 1: the interaction range r = κ·d must reach beyond the spacing",
        )?;
        let r = self.interaction_range_km();
        ensure(
            r <= context.max_range_km,
            "range_ratio",
            self.range_ratio,
            format!(
                "the interaction range κ·d = {r} km is the radar range the law keeps, \
                 and must be at most radar.max_range_km = {} km",
                context.max_range_km
            ),
        )?;
        ensure(
            self.epsilon > 0.0 && self.epsilon <= 1.0,
            "epsilon",
            self.epsilon,
            "the σ-norm's ε must be in (0, 1]",
        )?;
        ensure(
            self.bump_h > 0.0 && self.bump_h < 1.0,
            "bump_h",
            self.bump_h,
            "the bump function's h must be in (0, 1)",
        )?;
        ensure(self.a > 0.0, "a", self.a, "must be > 0")?;
        ensure(
            self.b >= self.a,
            "b",
            self.b,
            format!("must be at least a = {}: φ needs 0 < a ≤ b", self.a),
        )?;
        ensure(self.gain > 0.0, "gain", self.gain, "must be > 0")?;
        let speed = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        ensure(
            speed <= context.max_speed_km_s,
            "migration_km_s",
            speed,
            format!(
                "its speed must be at most dynamics.max_speed_km_s = {} km/s",
                context.max_speed_km_s
            ),
        )?;
        ensure(
            self.collision_km >= 0.0 && self.collision_km < self.spacing_km,
            "collision_km",
            self.collision_km,
            format!(
                "must be >= 0 and below spacing_km = {} km (or the lattice itself collides)",
                self.spacing_km
            ),
        )?;
        ensure(
            self.success_energy > 0.0,
            "success_energy",
            self.success_energy,
            "must be > 0",
        )?;
        ensure(
            self.hold_s >= 0.0 && self.hold_s <= context.max_time_s,
            "hold_s",
            self.hold_s,
            format!(
                "must be >= 0 and at most max_time_s = {} s",
                context.max_time_s
            ),
        )
    }

    pub fn scorer(&self, context: &TaskContext) -> Scorer {
        Scorer {
            task: self.clone(),
            hold_ticks: ticks_in(self.hold_s, context.dt_s),
            streak: 0,
            collisions_max: 0,
            outcome: OutcomeTracker::new(context.dt_s, "deviation_energy"),
            last: None,
        }
    }

    /// The metrics of one tick: a pure function of the live robots' true
    /// positions and the world's velocities.
    pub fn metrics(&self, tick: &TickState<'_>) -> TickMetrics {
        let points = tick.live_positions();
        let n = points.len();
        let centroid = if n == 0 {
            glam::DVec3::ZERO
        } else {
            points.iter().sum::<glam::DVec3>() / n as f64
        };
        let cohesion_radius_km = points
            .iter()
            .map(|p| p.distance(centroid))
            .fold(0.0, f64::max);
        let (d, r) = (self.spacing_km, self.interaction_range_km());
        let mut min_distance_km = f64::INFINITY;
        let mut collisions = 0u32;
        let mut energy = 0.0;
        let mut edges = 0u64;
        let mut proximity = vec![Vec::new(); n];
        for i in 0..n {
            for j in i + 1..n {
                let distance = points[i].distance(points[j]);
                min_distance_km = min_distance_km.min(distance);
                collisions += u32::from(distance < self.collision_km);
                if distance < r {
                    let deviation = distance - d;
                    energy += deviation * deviation;
                    edges += 1;
                    proximity[i].push(j);
                }
            }
        }
        let components = graph::weak_components(&proximity, &vec![true; n]);
        let mut heading = glam::DVec3::ZERO;
        for (index, body) in tick.bodies.iter().enumerate() {
            let v = tick.velocities.get(index).copied().unwrap_or_default();
            let speed = v.length();
            if body.is_alive() && speed > 0.0 && speed.is_finite() {
                heading += v / speed;
            }
        }
        TickMetrics {
            cohesion_radius_km,
            min_distance_km: if n < 2 { 0.0 } else { min_distance_km },
            collisions,
            deviation_energy: energy / (edges + 1) as f64 / (d * d),
            relative_connectivity: if n < 2 {
                1.0
            } else {
                (n - components) as f64 / (n - 1) as f64
            },
            order: if n == 0 {
                0.0
            } else {
                heading.length() / n as f64
            },
        }
    }
}

/// Follows one run.
#[derive(Debug, Clone)]
pub struct Scorer {
    task: Flocking,
    hold_ticks: u64,
    /// Consecutive ticks, up to this one, under the bound in one piece.
    streak: u64,
    collisions_max: u32,
    outcome: OutcomeTracker,
    last: Option<TickMetrics>,
}

impl Scorer {
    pub fn observe(&mut self, tick: &TickState<'_>) -> TickMetrics {
        let m = self.task.metrics(tick);
        let formed =
            m.deviation_energy < self.task.success_energy && m.relative_connectivity == 1.0;
        self.streak = if formed { self.streak + 1 } else { 0 };
        // Held from tick t − H to t: H + 1 ticks, H·dt seconds.
        let holds = self.streak > self.hold_ticks;
        self.collisions_max = self.collisions_max.max(m.collisions);
        self.outcome
            .observe(tick.tick, tick.failure_struck(), m.deviation_energy, holds);
        self.last = Some(m);
        m
    }

    pub fn finish(self) -> Summary {
        Summary {
            outcome: self.outcome.finish(),
            last: self.last.unwrap_or(TickMetrics {
                cohesion_radius_km: 0.0,
                min_distance_km: 0.0,
                collisions: 0,
                deviation_energy: 0.0,
                relative_connectivity: 1.0,
                order: 0.0,
            }),
            collisions_max: self.collisions_max,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::tests::context;
    use crate::{Body, DVec3, DeathCause};

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn bodies(points: &[DVec3]) -> Vec<Body> {
        points.iter().map(|&p| Body::new(p, 6.0)).collect()
    }

    fn state<'a>(tick: u64, bodies: &'a [Body], velocities: &'a [DVec3]) -> TickState<'a> {
        TickState {
            tick,
            bodies,
            velocities,
            adjacency: &[],
            radio: None,
            reported: &[],
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() < 1e-12
    }

    #[test]
    fn a_perfect_triangle_has_no_deviation() {
        let f = Flocking::default();
        let h = 5.0 * 3f64.sqrt() / 2.0;
        let b = bodies(&[v(0.0, 0.0, 0.0), v(5.0, 0.0, 0.0), v(2.5, h, 0.0)]);
        let m = f.metrics(&state(0, &b, &[]));
        assert!(close(m.deviation_energy, 0.0), "{m:?}");
        assert!(close(m.min_distance_km, 5.0));
        assert!(close(m.cohesion_radius_km, 5.0 / 3f64.sqrt()));
        assert_eq!(
            (m.collisions, m.relative_connectivity, m.order),
            (0, 1.0, 0.0)
        );
    }

    #[test]
    fn energy_counts_each_edge_once_over_edges_plus_one() {
        // Three on a line 4 km apart, r = 6: edges 0-1 and 1-2 (deviation
        // −1 each); 0-2 is 8 km, beyond r.
        let f = Flocking::default();
        let b = bodies(&[v(0.0, 0.0, 0.0), v(4.0, 0.0, 0.0), v(8.0, 0.0, 0.0)]);
        let m = f.metrics(&state(0, &b, &[]));
        assert!(close(m.deviation_energy, (1.0 + 1.0) / 3.0 / 25.0), "{m:?}");
        assert_eq!(m.relative_connectivity, 1.0);
    }

    #[test]
    fn pieces_collisions_and_the_dead() {
        let f = Flocking::default();
        // {0, 1} 0.3 km apart (a collision), {2} far, {3} dead.
        let mut b = bodies(&[
            v(0.0, 0.0, 0.0),
            v(0.3, 0.0, 0.0),
            v(50.0, 0.0, 0.0),
            v(0.1, 0.0, 0.0),
        ]);
        b[3].destroy(DeathCause::Random);
        let m = f.metrics(&state(0, &b, &[]));
        assert_eq!(m.collisions, 1, "the dead robot collides with no one");
        assert!(close(m.min_distance_km, 0.3));
        // 3 live robots in 2 pieces: (3 − 2)/(3 − 1).
        assert_eq!(m.relative_connectivity, 0.5);
        // One robot, none: defined values.
        let one = f.metrics(&state(0, &b[..1], &[]));
        assert_eq!(
            (
                one.min_distance_km,
                one.relative_connectivity,
                one.deviation_energy
            ),
            (0.0, 1.0, 0.0)
        );
        let none = f.metrics(&state(0, &[], &[]));
        assert_eq!((none.cohesion_radius_km, none.order), (0.0, 0.0));
    }

    #[test]
    fn order_is_the_mean_heading_and_a_still_robot_has_none() {
        let f = Flocking::default();
        let b = bodies(&[
            v(0.0, 0.0, 0.0),
            v(5.0, 0.0, 0.0),
            v(0.0, 5.0, 0.0),
            v(5.0, 5.0, 0.0),
        ]);
        let east = v(0.1, 0.0, 0.0);
        assert!(close(
            f.metrics(&state(0, &b, &[east, east * 2.0, east, east]))
                .order,
            1.0
        ));
        // Two east, two west: no common heading.
        let m = f.metrics(&state(0, &b, &[east, east, -east, -east]));
        assert!(close(m.order, 0.0));
        // Three east, one still: 3/4.
        let m = f.metrics(&state(0, &b, &[east, east, east, DVec3::ZERO]));
        assert!(close(m.order, 0.75));
        // A missing velocity is none; a dead robot does not count.
        let mut dead = b.clone();
        dead[3].destroy(DeathCause::Random);
        assert!(close(
            f.metrics(&state(0, &dead, &[east, east, east])).order,
            1.0
        ));
    }

    #[test]
    fn success_needs_the_bound_in_one_piece_for_the_hold() {
        let f = Flocking {
            hold_s: 2.0,
            ..Flocking::default()
        };
        let h = 5.0 * 3f64.sqrt() / 2.0;
        let lattice = bodies(&[v(0.0, 0.0, 0.0), v(5.0, 0.0, 0.0), v(2.5, h, 0.0)]);
        // Robots far apart: an empty proximity graph has no energy, but is
        // no flock.
        let apart = bodies(&[v(0.0, 0.0, 0.0), v(20.0, 0.0, 0.0), v(40.0, 0.0, 0.0)]);
        let mut scorer = f.scorer(&context());
        let m = scorer.observe(&state(0, &apart, &[]));
        assert_eq!(m.deviation_energy, 0.0);
        for tick in 1..=3 {
            scorer.observe(&state(tick, &lattice, &[]));
        }
        let s = scorer.clone().finish();
        assert_eq!(
            s.outcome.time_to_success_s,
            Some(3.0),
            "ticks 1, 2, 3 span 2 s"
        );
        assert!(s.outcome.success_at_end);
        // A kill at tick 4 leaves a pair 5 km apart: still a lattice, so
        // the criterion holds again at once (the streak goes on).
        let mut pair = lattice.clone();
        pair[2].destroy(DeathCause::CutVertex);
        scorer.observe(&state(4, &pair, &[]));
        let s = scorer.finish();
        assert_eq!(s.outcome.failure_s, Some(4.0));
        assert_eq!(s.outcome.time_to_success_after_failure_s, Some(0.0));
        assert!(close(s.outcome.score_before_failure.unwrap(), 0.0));
    }

    #[test]
    fn bounds_name_the_key_and_the_bound() {
        let refused = |f: Flocking| f.validate(&context()).unwrap_err();
        let e = refused(Flocking {
            range_ratio: 11.0,
            ..Flocking::default()
        });
        assert_eq!(e.key, "task.range_ratio");
        assert!(
            e.reason.contains("55 km") && e.reason.contains("radar.max_range_km = 50"),
            "{e}"
        );
        assert_eq!(
            refused(Flocking {
                range_ratio: 1.0,
                ..Flocking::default()
            })
            .key,
            "task.range_ratio"
        );
        assert_eq!(
            refused(Flocking {
                spacing_km: 0.0,
                ..Flocking::default()
            })
            .key,
            "task.spacing_km"
        );
        assert_eq!(
            refused(Flocking {
                epsilon: f64::NAN,
                ..Flocking::default()
            })
            .reason,
            "must be a finite number"
        );
        assert_eq!(
            refused(Flocking {
                bump_h: 1.0,
                ..Flocking::default()
            })
            .key,
            "task.bump_h"
        );
        assert_eq!(
            refused(Flocking {
                b: 4.0,
                ..Flocking::default()
            })
            .key,
            "task.b"
        );
        assert_eq!(
            refused(Flocking {
                gain: 0.0,
                ..Flocking::default()
            })
            .key,
            "task.gain"
        );
        let e = refused(Flocking {
            migration_km_s: [0.3, 0.0, 0.0],
            ..Flocking::default()
        });
        assert_eq!((e.key.as_str(), e.value), ("task.migration_km_s", 0.3));
        assert_eq!(
            refused(Flocking {
                migration_km_s: [0.0, f64::INFINITY, 0.0],
                ..Flocking::default()
            })
            .key,
            "task.migration_km_s[1]"
        );
        assert_eq!(
            refused(Flocking {
                collision_km: 5.0,
                ..Flocking::default()
            })
            .key,
            "task.collision_km"
        );
        assert_eq!(
            refused(Flocking {
                success_energy: 0.0,
                ..Flocking::default()
            })
            .key,
            "task.success_energy"
        );
        assert_eq!(
            refused(Flocking {
                hold_s: 301.0,
                ..Flocking::default()
            })
            .key,
            "task.hold_s"
        );
    }
}

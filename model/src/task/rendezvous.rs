//! The paper's task (MODEL.md "Tasks: rendezvous"): every pair of live
//! robots strictly closer than δ. Its laws are the paper's controllers,
//! [P] or [R] by `[controller] kind`; δ is the scenario's `rendezvous_km`,
//! so `[task]` has no key of its own. Success ends the run, in the
//! world's step 0 ([`crate::rendezvous_reached`]): the tracker applies the
//! same function to the same positions.

use serde::{Deserialize, Serialize};

use super::{Metrics, Outcome, OutcomeTracker, TaskContext, TaskError, TickState};
use crate::rendezvous_reached;

/// `[task] kind = "rendezvous"`: no keys.
#[derive(Debug, Clone, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Rendezvous {}

/// The per-tick metrics' names.
pub const METRICS: &[&str] = &["diameter_km"];

/// One tick's metrics.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMetrics {
    /// The largest distance between two live robots (0 for fewer than
    /// two): the run succeeds when it is below δ.
    pub diameter_km: f64,
}

impl Metrics for TickMetrics {
    fn values(&self) -> Vec<f64> {
        vec![self.diameter_km]
    }
}

/// The rendezvous's own scores of one run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    #[serde(flatten)]
    pub outcome: Outcome,
    /// At the last tick.
    pub diameter_km: f64,
}

impl Rendezvous {
    /// Nothing to check: δ is the scenario's.
    pub fn validate(&self, _context: &TaskContext) -> Result<(), TaskError> {
        Ok(())
    }

    pub fn scorer(&self, context: &TaskContext) -> Scorer {
        Scorer {
            rendezvous_km: context.rendezvous_km,
            outcome: OutcomeTracker::new(context.dt_s, "diameter_km"),
            last: TickMetrics { diameter_km: 0.0 },
        }
    }
}

/// The metrics of one tick: a pure function of the live robots' positions.
pub fn metrics(tick: &TickState<'_>) -> TickMetrics {
    let points = tick.live_positions();
    let diameter_km = points
        .iter()
        .enumerate()
        .flat_map(|(k, a)| points[k + 1..].iter().map(move |b| a.distance(*b)))
        .fold(0.0, f64::max);
    TickMetrics { diameter_km }
}

/// Follows one run.
#[derive(Debug, Clone)]
pub struct Scorer {
    rendezvous_km: f64,
    outcome: OutcomeTracker,
    last: TickMetrics,
}

impl Scorer {
    pub fn observe(&mut self, tick: &TickState<'_>) -> TickMetrics {
        let m = metrics(tick);
        let live = tick
            .bodies
            .iter()
            .filter(|b| b.is_alive())
            .map(|b| b.position);
        let reached = rendezvous_reached(live, self.rendezvous_km);
        self.outcome
            .observe(tick.tick, tick.failure_struck(), m.diameter_km, reached);
        self.last = m;
        m
    }

    pub fn finish(self) -> Summary {
        Summary {
            outcome: self.outcome.finish(),
            diameter_km: self.last.diameter_km,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::tests::context;
    use crate::{Body, DVec3, DeathCause};
    use proptest::prelude::*;

    fn bodies(xs: &[f64]) -> Vec<Body> {
        xs.iter()
            .map(|&x| Body::new(DVec3::new(x, 0.0, 0.0), 5.0))
            .collect()
    }

    fn state(tick: u64, bodies: &[Body]) -> TickState<'_> {
        TickState {
            tick,
            bodies,
            velocities: &[],
            adjacency: &[],
            radio: None,
            reported: &[],
        }
    }

    #[test]
    fn the_diameter_of_the_live_robots() {
        let mut b = bodies(&[0.0, 4.0, 10.0]);
        assert_eq!(metrics(&state(0, &b)).diameter_km, 10.0);
        b[2].destroy(DeathCause::Random);
        assert_eq!(metrics(&state(0, &b)).diameter_km, 4.0);
        assert_eq!(metrics(&state(0, &b[..1])).diameter_km, 0.0);
        assert_eq!(metrics(&state(0, &[])).diameter_km, 0.0);
    }

    #[test]
    fn success_is_the_worlds_rendezvous_and_a_kill_is_a_failure() {
        // δ = 3: apart at ticks 0 and 1 (robot 3 killed at 1), met at 2.
        let ticks = [
            bodies(&[0.0, 2.0, 9.0]),
            {
                let mut b = bodies(&[0.0, 3.5, 8.0]);
                b[2].destroy(DeathCause::CutVertex);
                b
            },
            {
                let mut b = bodies(&[0.0, 2.9, 8.0]);
                b[2].destroy(DeathCause::CutVertex);
                b
            },
        ];
        let mut scorer = Rendezvous {}.scorer(&context());
        for (tick, b) in ticks.iter().enumerate() {
            scorer.observe(&state(tick as u64, b));
        }
        let s = scorer.finish();
        assert!(s.outcome.success && s.outcome.success_at_end);
        assert_eq!(s.outcome.time_to_success_s, Some(2.0));
        assert_eq!(s.outcome.failure_s, Some(1.0));
        assert_eq!(s.outcome.score_before_failure, Some(9.0));
        assert_eq!(s.outcome.score_after_failure, Some(2.9));
        assert_eq!(s.outcome.time_to_success_after_failure_s, Some(1.0));
        assert_eq!(s.diameter_km, 2.9);
    }

    proptest! {
        #[test]
        fn below_delta_exactly_when_the_world_says_rendezvous(
            raw in prop::collection::vec(prop::array::uniform3(0.0f64..6.0), 0..8),
            delta in 0.1f64..10.0,
        ) {
            let b: Vec<Body> = raw.iter().map(|&p| Body::new(DVec3::from_array(p), 5.0)).collect();
            let diameter = metrics(&state(0, &b)).diameter_km;
            let reached = rendezvous_reached(b.iter().map(|b| b.position), delta);
            prop_assert_eq!(diameter < delta, reached);
        }
    }
}

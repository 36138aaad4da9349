//! Consensus (MODEL.md "Tasks: consensus"): average consensus over the
//! radio. Each robot starts with a value drawn from the seed, x_i(0)
//! uniform in [initial_min, initial_max), and each tick broadcasts its
//! value and how many messages it heard; on what it hears it moves to
//! x_i ← x_i + Σ_j (x_j − x_i) / (1 + max(d_i, d_j)), Metropolis's weights,
//! which keep the average of a connected swarm while links are two-way
//! and nothing is lost. Average consensus rather than max-consensus or a
//! leader election: its value depends on every robot's, so a loss, a delay,
//! a dead robot or a split each leave their own mark (a split leaves each
//! side agreeing on its own average), where a maximum spreads in a few
//! hops and then hides them. robot-agent's law is `controllers/consensus.rs`,
//! Python's `consensus_update`.
//!
//! The robots hold still at the task's radar range, so the network is the
//! deployment's until failures cut it. Each robot reports its value with
//! `context.log` under the task's `value` name; the scorer reads it.
//! Success: every live robot's value within `epsilon` of every other's
//! (the spread); the run goes on to the horizon.

use rand::RngExt;
use serde::{Deserialize, Serialize};

use super::{
    Metrics, Outcome, OutcomeTracker, TaskContext, TaskError, TickState, ensure, ensure_finite,
};
use crate::graph;
use crate::streams::{Purpose, stream};

/// `[task] kind = "consensus"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Consensus {
    /// x_i(0) is drawn uniformly from [initial_min, initial_max).
    pub initial_min: f64,
    pub initial_max: f64,
    /// Agreement: the spread of the live robots' values at most this.
    pub epsilon: f64,
    /// The radar range the law keeps (km): with `radio.range = "radar"`
    /// (the default) also how far a robot is heard.
    pub range_km: f64,
    /// The agent value (`context.log`) a robot reports its estimate under.
    pub value: String,
}

impl Default for Consensus {
    fn default() -> Self {
        Self {
            initial_min: 0.0,
            initial_max: 1.0,
            epsilon: 0.01,
            range_km: 10.0,
            value: "value".into(),
        }
    }
}

/// The per-tick metrics' names.
pub const METRICS: &[&str] = &[
    "spread",
    "mean",
    "radio_components",
    "component_spread",
    "agreeing_components",
];

/// One tick's metrics, over the live robots.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TickMetrics {
    /// The largest value less the smallest.
    pub spread: f64,
    pub mean: f64,
    /// Weak components of the radio graph.
    pub radio_components: u32,
    /// The largest spread within one radio component.
    pub component_spread: f64,
    /// Radio components whose spread is at most ε.
    pub agreeing_components: u32,
}

impl Metrics for TickMetrics {
    fn values(&self) -> Vec<f64> {
        vec![
            self.spread,
            self.mean,
            f64::from(self.radio_components),
            self.component_spread,
            f64::from(self.agreeing_components),
        ]
    }
}

/// Consensus's own scores of one run; its score is the spread.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    #[serde(flatten)]
    pub outcome: Outcome,
    /// At the last tick.
    #[serde(flatten)]
    pub last: TickMetrics,
    /// The mean of every robot's initial value: what a swarm that never
    /// lost a robot or a message agrees on.
    pub initial_mean: f64,
    /// Each radio component's mean value at the last tick, components in
    /// the order of their smallest robot id: a split shows as one value
    /// per side.
    pub component_means: Vec<f64>,
}

impl Consensus {
    pub fn validate(&self, context: &TaskContext) -> Result<(), TaskError> {
        ensure_finite(&[
            ("initial_min", self.initial_min),
            ("initial_max", self.initial_max),
            ("epsilon", self.epsilon),
            ("range_km", self.range_km),
        ])?;
        ensure(
            self.initial_max > self.initial_min,
            "initial_max",
            self.initial_max,
            "must be above initial_min",
        )?;
        ensure(self.epsilon > 0.0, "epsilon", self.epsilon, "must be > 0")?;
        ensure(
            self.range_km > 0.0 && self.range_km <= context.max_range_km,
            "range_km",
            self.range_km,
            format!(
                "must be > 0 and at most radar.max_range_km = {}",
                context.max_range_km
            ),
        )?;
        let name = self.value.len();
        if !(1..=32).contains(&name) {
            return Err(TaskError {
                key: "task.value".into(),
                value: name as f64,
                reason: "must be an agent value's name, 1 to 32 bytes long".into(),
            });
        }
        Ok(())
    }

    /// Robot `id`'s value at the start of a run of seed `seed`:
    /// initial_min + (initial_max − initial_min)·U, U from
    /// stream(seed, TaskValue, id, 0, 0).
    pub fn initial_value(&self, seed: u64, id: u32) -> f64 {
        let u: f64 = stream(seed, Purpose::TaskValue, id, 0, 0).random();
        self.initial_min + (self.initial_max - self.initial_min) * u
    }

    pub fn scorer(&self, context: &TaskContext) -> Scorer {
        let values: Vec<f64> = (1..=context.robots)
            .map(|id| self.initial_value(context.seed, id))
            .collect();
        Scorer {
            epsilon: self.epsilon,
            initial_mean: values.iter().sum::<f64>() / values.len().max(1) as f64,
            values,
            outcome: OutcomeTracker::new(context.dt_s, "spread"),
            last: None,
            component_means: Vec::new(),
        }
    }
}

/// Follows one run.
#[derive(Debug, Clone)]
pub struct Scorer {
    epsilon: f64,
    initial_mean: f64,
    /// Each robot's latest value: its initial one until it reports.
    values: Vec<f64>,
    outcome: OutcomeTracker,
    last: Option<TickMetrics>,
    component_means: Vec<f64>,
}

/// The smallest and largest of some values, and their sum and count.
#[derive(Debug, Clone, Copy)]
struct Range {
    min: f64,
    max: f64,
    sum: f64,
    count: usize,
}

impl Range {
    const EMPTY: Self = Self {
        min: f64::INFINITY,
        max: f64::NEG_INFINITY,
        sum: 0.0,
        count: 0,
    };

    fn add(&mut self, x: f64) {
        self.min = self.min.min(x);
        self.max = self.max.max(x);
        self.sum += x;
        self.count += 1;
    }

    fn spread(&self) -> f64 {
        match self.count {
            0 => 0.0,
            _ => self.max - self.min,
        }
    }
}

impl Scorer {
    pub fn observe(&mut self, tick: &TickState<'_>) -> TickMetrics {
        for (value, reported) in self.values.iter_mut().zip(tick.reported) {
            if let Some(x) = reported.filter(|x| x.is_finite()) {
                *value = x;
            }
        }
        let alive = tick.alive();
        let mut all = Range::EMPTY;
        for (i, &x) in self.values.iter().enumerate() {
            if alive.get(i) == Some(&true) {
                all.add(x);
            }
        }
        // Without a radio graph every robot is its own component.
        let lonely: Vec<Vec<usize>> = vec![Vec::new(); alive.len()];
        let labels = graph::weak_labels(tick.radio.unwrap_or(&lonely), &alive);
        let mut components: std::collections::BTreeMap<usize, Range> = Default::default();
        for (i, label) in labels.iter().enumerate() {
            if let (Some(label), Some(&x)) = (label, self.values.get(i)) {
                components.entry(*label).or_insert(Range::EMPTY).add(x);
            }
        }
        // Labels follow the smallest index in each component.
        self.component_means = components
            .values()
            .map(|r| r.sum / r.count as f64)
            .collect();
        let m = TickMetrics {
            spread: all.spread(),
            mean: match all.count {
                0 => 0.0,
                n => all.sum / n as f64,
            },
            radio_components: components.len() as u32,
            component_spread: components.values().map(Range::spread).fold(0.0, f64::max),
            agreeing_components: components
                .values()
                .filter(|r| r.spread() <= self.epsilon)
                .count() as u32,
        };
        self.outcome.observe(
            tick.tick,
            tick.failure_struck(),
            m.spread,
            m.spread <= self.epsilon,
        );
        self.last = Some(m);
        m
    }

    pub fn finish(self) -> Summary {
        Summary {
            outcome: self.outcome.finish(),
            last: self.last.unwrap_or(TickMetrics {
                spread: 0.0,
                mean: 0.0,
                radio_components: 0,
                component_spread: 0.0,
                agreeing_components: 0,
            }),
            initial_mean: self.initial_mean,
            component_means: self.component_means,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::task::tests::context;
    use crate::{Body, DVec3, DeathCause};

    fn line(n: usize) -> Vec<Body> {
        (0..n)
            .map(|i| Body::new(DVec3::new(i as f64, 0.0, 0.0), 1.5))
            .collect()
    }

    fn state<'a>(
        tick: u64,
        bodies: &'a [Body],
        radio: &'a [Vec<usize>],
        reported: &'a [Option<f64>],
    ) -> TickState<'a> {
        TickState {
            tick,
            bodies,
            velocities: &[],
            adjacency: &[],
            radio: Some(radio),
            reported,
        }
    }

    #[test]
    fn initial_values_are_drawn_from_the_seed_within_bounds() {
        let task = Consensus {
            initial_min: 10.0,
            initial_max: 20.0,
            ..Consensus::default()
        };
        let a: Vec<f64> = (1..=50).map(|id| task.initial_value(3, id)).collect();
        assert!(a.iter().all(|x| (10.0..20.0).contains(x)));
        assert_eq!(
            a,
            (1..=50)
                .map(|id| task.initial_value(3, id))
                .collect::<Vec<_>>()
        );
        assert_ne!(a[0], task.initial_value(4, 1));
    }

    #[test]
    fn a_split_shows_as_components_each_agreeing_on_its_own_value() {
        let task = Consensus::default();
        let mut ctx = context();
        ctx.robots = 5;
        let mut scorer = task.scorer(&ctx);
        let mut bodies = line(5);
        let radio = crate::radio::Medium::default().graph(0, &bodies);
        let start = scorer.observe(&state(0, &bodies, &radio, &[]));
        assert_eq!(start.radio_components, 1);
        assert!(start.spread > 0.0);
        // Robot 3 dies: {1, 2} agree on 0.2, {4, 5} on 0.8.
        bodies[2].death = Some(DeathCause::Scheduled);
        let radio = crate::radio::Medium::default().graph(1, &bodies);
        let reported = [Some(0.2), Some(0.2), None, Some(0.8), Some(0.8)];
        let m = scorer.observe(&state(1, &bodies, &radio, &reported));
        assert_eq!((m.radio_components, m.agreeing_components), (2, 2));
        assert_eq!(m.component_spread, 0.0);
        assert!((m.spread - 0.6).abs() < 1e-12);
        let summary = scorer.finish();
        assert!(!summary.outcome.success_at_end);
        assert_eq!(summary.component_means, [0.2, 0.8]);
        assert_eq!(summary.outcome.failure_s, Some(1.0));
    }

    #[test]
    fn agreement_is_success() {
        let mut ctx = context();
        ctx.robots = 3;
        let mut scorer = Consensus::default().scorer(&ctx);
        let bodies = line(3);
        let radio = crate::radio::Medium::default().graph(0, &bodies);
        scorer.observe(&state(0, &bodies, &radio, &[]));
        let same = [Some(0.5), Some(0.505), Some(0.5)];
        let m = scorer.observe(&state(1, &bodies, &radio, &same));
        assert_eq!(m.agreeing_components, 1);
        let summary = scorer.finish();
        assert!(summary.outcome.success && summary.outcome.success_at_end);
        assert_eq!(summary.outcome.time_to_success_s, Some(1.0));
    }

    #[test]
    fn bad_keys_are_named() {
        let ctx = context();
        for (task, key) in [
            (
                Consensus {
                    initial_max: -1.0,
                    ..Consensus::default()
                },
                "task.initial_max",
            ),
            (
                Consensus {
                    epsilon: 0.0,
                    ..Consensus::default()
                },
                "task.epsilon",
            ),
            (
                Consensus {
                    range_km: 500.0,
                    ..Consensus::default()
                },
                "task.range_km",
            ),
            (
                Consensus {
                    value: String::new(),
                    ..Consensus::default()
                },
                "task.value",
            ),
        ] {
            assert_eq!(task.validate(&ctx).unwrap_err().key, key);
        }
    }
}

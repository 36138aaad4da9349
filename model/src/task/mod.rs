//! What the swarm is asked to do (MODEL.md "Tasks"): a closed, typed set
//! of tasks, the paper's rendezvous the default. A task names the law
//! robot-agent runs for it, its keys (`[task]` in a scenario, with
//! defaults and bounds), its per-tick metrics, its success criterion,
//! whether success ends the run, and its summary.
//!
//! - [`Rendezvous`]: the paper's; success (every pair closer than δ) ends
//!   the run, in the world's step 0.
//! - [`Flocking`]: Olfati-Saber's α-lattice; runs to the horizon.
//! - [`Dispersion`]: spread out keeping k neighbours; runs to the horizon.
//! - [`Consensus`]: agree on the average of values drawn at start, over
//!   the radio; runs to the horizon.
//!
//! The orchestrator calls a [`Task`] and its [`TaskScorer`] and never
//! matches on the kind: every match on it is in this file. Adding a task
//! is one file beside these (its keys, metrics and tracker), its line in
//! [`Task`] and in each match below, its law in robot-agent and Python,
//! and its section in MODEL.md (ARCHITECTURE.md "Adding a task").

use glam::DVec3;
use serde::{Deserialize, Serialize};

use crate::{Body, ControllerKind};

pub mod consensus;
pub mod dispersion;
pub mod flocking;
pub mod rendezvous;

pub use consensus::Consensus;
pub use dispersion::Dispersion;
pub use flocking::Flocking;
pub use rendezvous::Rendezvous;

/// `[task]`: `kind` names the task, the other keys are its own.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Task {
    Rendezvous(Rendezvous),
    Flocking(Flocking),
    Dispersion(Dispersion),
    Consensus(Consensus),
}

impl Default for Task {
    fn default() -> Self {
        Self::Rendezvous(Rendezvous {})
    }
}

/// What a task needs of the rest of the scenario, for its bounds and its
/// scores.
#[derive(Debug, Clone, PartialEq)]
pub struct TaskContext {
    /// N.
    pub robots: u32,
    /// dt (s): ticks become seconds.
    pub dt_s: f64,
    /// T (s): no hold or plateau may be longer.
    pub max_time_s: f64,
    /// δ (km): the rendezvous threshold.
    pub rendezvous_km: f64,
    /// S_u (km): no task's radar range may exceed it.
    pub max_range_km: f64,
    /// Ms (km/s).
    pub max_speed_km_s: f64,
    /// `[dynamics] planar`: robots keep their z, so coverage is an area.
    pub planar: bool,
    /// The run's seed: a task's values drawn at start come from it.
    pub seed: u64,
}

/// One tick as the orchestrator knows it, by index (id − 1).
#[derive(Debug, Clone, Copy)]
pub struct TickState<'a> {
    pub tick: u64,
    /// Every robot's true state (dead ones included).
    pub bodies: &'a [Body],
    /// The world's velocity of each robot at this tick (km/s); a robot
    /// past the end of the slice has none (zero).
    pub velocities: &'a [DVec3],
    /// The true sensing graph ([`crate::graph::adjacency`] of `bodies`).
    pub adjacency: &'a [Vec<usize>],
    /// The radio graph ([`crate::radio::Medium::graph`]), in a run with a
    /// radio.
    pub radio: Option<&'a [Vec<usize>]>,
    /// What each robot reported of the task's value
    /// ([`Task::reported_value`]) since the last tick: its own value
    /// logged at the tick before (None: none); empty for a task that reads
    /// none.
    pub reported: &'a [Option<f64>],
}

impl TickState<'_> {
    /// Whether a failure has struck by this tick: a robot dead or jammed.
    pub fn failure_struck(&self) -> bool {
        self.bodies.iter().any(|b| !b.is_alive() || b.jammed)
    }

    /// Which robots are alive.
    pub fn alive(&self) -> Vec<bool> {
        self.bodies.iter().map(Body::is_alive).collect()
    }

    /// The live robots' true positions, in index order.
    pub fn live_positions(&self) -> Vec<DVec3> {
        self.bodies
            .iter()
            .filter(|b| b.is_alive())
            .map(|b| b.position)
            .collect()
    }
}

/// A task key out of its bounds: `key` is its dotted path in a scenario
/// (`task.spacing_km`); the caller says where the scenario came from.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key} = {value}: {reason}")]
pub struct TaskError {
    pub key: String,
    pub value: f64,
    pub reason: String,
}

/// A refusal of `value` at `task.KEY` unless `ok`.
pub(crate) fn ensure(
    ok: bool,
    key: &str,
    value: f64,
    reason: impl Into<String>,
) -> Result<(), TaskError> {
    if ok {
        Ok(())
    } else {
        Err(TaskError {
            key: format!("task.{key}"),
            value,
            reason: reason.into(),
        })
    }
}

/// Every key finite first: NaN slips through every range comparison.
pub(crate) fn ensure_finite(keys: &[(&str, f64)]) -> Result<(), TaskError> {
    for &(key, value) in keys {
        ensure(value.is_finite(), key, value, "must be a finite number")?;
    }
    Ok(())
}

/// Ticks in `seconds` of steps of `dt_s`, rounded.
pub(crate) fn ticks_in(seconds: f64, dt_s: f64) -> u64 {
    (seconds / dt_s).round() as u64
}

impl Task {
    /// The name `[task] kind` gives it.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Rendezvous(_) => "rendezvous",
            Self::Flocking(_) => "flocking",
            Self::Dispersion(_) => "dispersion",
            Self::Consensus(_) => "consensus",
        }
    }

    /// Whether this is the paper's rendezvous, which every scenario
    /// without `[task]` runs (a scenario written back leaves it out).
    pub fn is_default(&self) -> bool {
        matches!(self, Self::Rendezvous(_))
    }

    /// Refuses keys out of their bounds, naming the key, the value and
    /// the bound.
    pub fn validate(&self, context: &TaskContext) -> Result<(), TaskError> {
        match self {
            Self::Rendezvous(task) => task.validate(context),
            Self::Flocking(task) => task.validate(context),
            Self::Dispersion(task) => task.validate(context),
            Self::Consensus(task) => task.validate(context),
        }
    }

    /// The law a robot-agent robot of `kind` runs for this task, as
    /// labels name it: the rendezvous runs `[controller] kind` (P or R);
    /// flocking and dispersion have one law each; the anchor is `static`
    /// in every task.
    pub fn controller_name(&self, kind: ControllerKind) -> &'static str {
        match (self, kind) {
            (_, ControllerKind::Static) => ControllerKind::Static.as_str(),
            (Self::Rendezvous(_), kind) => kind.as_str(),
            (Self::Flocking(_), _) => "flocking",
            (Self::Dispersion(_), _) => "dispersion",
            (Self::Consensus(_), _) => "consensus",
        }
    }

    /// The radar range the task's law keeps (km), or None when the law
    /// sets its own (the rendezvous's adaptive range).
    pub fn radar_range_km(&self) -> Option<f64> {
        match self {
            Self::Rendezvous(_) => None,
            Self::Flocking(task) => Some(task.interaction_range_km()),
            Self::Dispersion(task) => Some(task.range_km),
            Self::Consensus(task) => Some(task.range_km),
        }
    }

    /// Whether success ends the run (then in the world's step 0).
    pub fn ends_on_success(&self) -> bool {
        match self {
            Self::Rendezvous(_) => true,
            // Both run to the horizon, so that a failure after success,
            // and the recovery from it, are seen.
            Self::Flocking(_) | Self::Dispersion(_) | Self::Consensus(_) => false,
        }
    }

    /// The names of the per-tick metrics, in the order
    /// [`TaskScorer::observe`] gives their values.
    pub fn metric_names(&self) -> &'static [&'static str] {
        match self {
            Self::Rendezvous(_) => rendezvous::METRICS,
            Self::Flocking(_) => flocking::METRICS,
            Self::Dispersion(_) => dispersion::METRICS,
            Self::Consensus(_) => consensus::METRICS,
        }
    }

    /// The name of the agent value (`context.log`) a robot reports the
    /// task's value under, for a task that reads one (consensus: its
    /// estimate).
    pub fn reported_value(&self) -> Option<&str> {
        match self {
            Self::Consensus(task) => Some(&task.value),
            Self::Rendezvous(_) | Self::Flocking(_) | Self::Dispersion(_) => None,
        }
    }

    /// Whether the task needs the scenario's `[radio]`.
    pub fn needs_radio(&self) -> bool {
        matches!(self, Self::Consensus(_))
    }

    /// The value the task gives robot `id` at the start of a run (the
    /// consensus's initial value; 0 for a task that gives none).
    pub fn start_value(&self, seed: u64, id: u32) -> f64 {
        match self {
            Self::Consensus(task) => task.initial_value(seed, id),
            Self::Rendezvous(_) | Self::Flocking(_) | Self::Dispersion(_) => 0.0,
        }
    }

    /// The scorer of one run of this task.
    pub fn scorer(&self, context: &TaskContext) -> TaskScorer {
        TaskScorer(match self {
            Self::Rendezvous(task) => Scorer::Rendezvous(task.scorer(context)),
            Self::Flocking(task) => Scorer::Flocking(task.scorer(context)),
            Self::Dispersion(task) => Scorer::Dispersion(task.scorer(context)),
            Self::Consensus(task) => Scorer::Consensus(task.scorer(context)),
        })
    }
}

/// Follows one run of a task tick by tick: each tick's metrics, and at the
/// end its summary. It keeps what the summary needs, at most a few numbers
/// per tick.
#[derive(Debug, Clone)]
pub struct TaskScorer(Scorer);

#[derive(Debug, Clone)]
enum Scorer {
    Rendezvous(rendezvous::Scorer),
    Flocking(flocking::Scorer),
    Dispersion(dispersion::Scorer),
    Consensus(consensus::Scorer),
}

impl TaskScorer {
    /// The next tick (ticks in order); its metrics, named by
    /// [`Task::metric_names`].
    pub fn observe(&mut self, tick: &TickState<'_>) -> Vec<f64> {
        match &mut self.0 {
            Scorer::Rendezvous(s) => s.observe(tick).values().to_vec(),
            Scorer::Flocking(s) => s.observe(tick).values().to_vec(),
            Scorer::Dispersion(s) => s.observe(tick).values().to_vec(),
            Scorer::Consensus(s) => s.observe(tick).values().to_vec(),
        }
    }

    /// The summary, after the run's last tick.
    pub fn finish(self) -> TaskSummary {
        match self.0 {
            Scorer::Rendezvous(s) => TaskSummary::Rendezvous(s.finish()),
            Scorer::Flocking(s) => TaskSummary::Flocking(s.finish()),
            Scorer::Dispersion(s) => TaskSummary::Dispersion(s.finish()),
            Scorer::Consensus(s) => TaskSummary::Consensus(s.finish()),
        }
    }
}

/// A task's own scores of one run (the summary's `task`), beside the
/// split, resilience, energy and timing scores every task shares.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum TaskSummary {
    Rendezvous(rendezvous::Summary),
    Flocking(flocking::Summary),
    Dispersion(dispersion::Summary),
    Consensus(consensus::Summary),
}

impl TaskSummary {
    /// The name `[task] kind` gives the task.
    pub fn kind(&self) -> &'static str {
        match self {
            Self::Rendezvous(_) => "rendezvous",
            Self::Flocking(_) => "flocking",
            Self::Dispersion(_) => "dispersion",
            Self::Consensus(_) => "consensus",
        }
    }

    /// What every task's summary says: its criterion and its score.
    pub fn outcome(&self) -> &Outcome {
        match self {
            Self::Rendezvous(s) => &s.outcome,
            Self::Flocking(s) => &s.outcome,
            Self::Dispersion(s) => &s.outcome,
            Self::Consensus(s) => &s.outcome,
        }
    }
}

/// What every task's summary says of its criterion and its score (the
/// metric each task names as its own) around the first failure.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outcome {
    /// The criterion held at some tick.
    pub success: bool,
    /// The first tick it held, as a time (s).
    pub time_to_success_s: Option<f64>,
    /// It holds at the run's last tick.
    pub success_at_end: bool,
    /// The metric that is the task's score.
    pub score: String,
    /// The first tick with a robot dead or jammed, as a time (s).
    pub failure_s: Option<f64>,
    /// The score at the last tick before that (None without a failure, or
    /// with one at tick 0).
    pub score_before_failure: Option<f64>,
    /// The score at the run's last tick, when a failure struck.
    pub score_after_failure: Option<f64>,
    /// From the first failure to the first tick at or after it at which
    /// the criterion holds (s); 0 when the failure never undid it.
    pub time_to_success_after_failure_s: Option<f64>,
}

/// Builds an [`Outcome`] from each tick's failure, score and criterion.
#[derive(Debug, Clone)]
pub(crate) struct OutcomeTracker {
    dt_s: f64,
    score: &'static str,
    first_success: Option<u64>,
    first_failure: Option<u64>,
    success_after_failure: Option<u64>,
    score_before_failure: Option<f64>,
    last_score: Option<f64>,
    holds_now: bool,
}

impl OutcomeTracker {
    pub(crate) fn new(dt_s: f64, score: &'static str) -> Self {
        Self {
            dt_s,
            score,
            first_success: None,
            first_failure: None,
            success_after_failure: None,
            score_before_failure: None,
            last_score: None,
            holds_now: false,
        }
    }

    /// The next tick: whether a failure has struck by it, its score, and
    /// whether the criterion holds at it.
    pub(crate) fn observe(&mut self, tick: u64, failure_struck: bool, score: f64, holds: bool) {
        if failure_struck && self.first_failure.is_none() {
            self.first_failure = Some(tick);
            self.score_before_failure = self.last_score;
        }
        if holds {
            self.first_success.get_or_insert(tick);
            if self.first_failure.is_some() {
                self.success_after_failure.get_or_insert(tick);
            }
        }
        self.last_score = Some(score);
        self.holds_now = holds;
    }

    pub(crate) fn finish(self) -> Outcome {
        let seconds = |tick: u64| tick as f64 * self.dt_s;
        Outcome {
            success: self.first_success.is_some(),
            time_to_success_s: self.first_success.map(seconds),
            success_at_end: self.holds_now,
            score: self.score.to_owned(),
            failure_s: self.first_failure.map(seconds),
            score_before_failure: self.score_before_failure,
            score_after_failure: self.first_failure.and(self.last_score),
            time_to_success_after_failure_s: self
                .first_failure
                .zip(self.success_after_failure)
                .map(|(failure, success)| seconds(success - failure)),
        }
    }
}

/// A task's per-tick metrics as numbers, in the order of its names.
pub(crate) trait Metrics {
    fn values(&self) -> Vec<f64>;
}

#[cfg(test)]
mod tests {
    use super::*;

    pub(crate) fn context() -> TaskContext {
        TaskContext {
            robots: 10,
            dt_s: 1.0,
            max_time_s: 300.0,
            rendezvous_km: 3.0,
            max_range_km: 50.0,
            max_speed_km_s: 0.2,
            planar: false,
            seed: 1,
        }
    }

    /// `[task]` as a scenario file gives it.
    fn parse(text: &str) -> Result<Task, String> {
        toml::from_str::<Task>(&text.replace("; ", "\n")).map_err(|e| e.to_string())
    }

    #[test]
    fn the_kind_picks_the_task_and_its_keys_default() {
        assert_eq!(parse("kind = \"rendezvous\""), Ok(Task::default()));
        assert_eq!(
            parse("kind = \"flocking\""),
            Ok(Task::Flocking(Flocking::default()))
        );
        let Ok(Task::Flocking(f)) = parse("kind = \"flocking\"; spacing_km = 4; gain = 0.5") else {
            panic!("flocking with two keys");
        };
        assert_eq!((f.spacing_km, f.gain), (4.0, 0.5));
        assert_eq!(f.epsilon, Flocking::default().epsilon);
        let Ok(Task::Dispersion(d)) = parse("kind = \"dispersion\"; k = 4") else {
            panic!("dispersion with k");
        };
        assert_eq!(d.k, 4);
    }

    #[test]
    fn unknown_kinds_and_keys_are_refused_by_name() {
        let e = parse("kind = \"swarming\"").unwrap_err();
        for name in ["swarming", "rendezvous", "flocking", "dispersion"] {
            assert!(e.contains(name), "{e}");
        }
        let e = parse("kind = \"flocking\"; spacing = 4").unwrap_err();
        assert!(
            e.contains("unknown field `spacing`") && e.contains("spacing_km"),
            "{e}"
        );
        // The rendezvous's δ is the scenario's `rendezvous_km`, not a task key.
        let e = parse("kind = \"rendezvous\"; rendezvous_km = 4").unwrap_err();
        assert!(e.contains("rendezvous_km"), "{e}");
        let e = parse("kind = \"dispersion\"; spacing_km = 4").unwrap_err();
        assert!(e.contains("spacing_km"), "{e}");
        assert!(parse("gain = 1").unwrap_err().contains("kind"));
    }

    #[test]
    fn every_task_has_its_own_names_and_the_defaults_validate() {
        let tasks = [
            Task::default(),
            Task::Flocking(Flocking::default()),
            Task::Dispersion(Dispersion::default()),
        ];
        let kinds: Vec<&str> = tasks.iter().map(Task::kind).collect();
        assert_eq!(kinds, ["rendezvous", "flocking", "dispersion"]);
        for task in &tasks {
            assert_eq!(task.validate(&context()), Ok(()), "{}", task.kind());
            assert!(!task.metric_names().is_empty());
            assert_eq!(task.controller_name(ControllerKind::Static), "static");
        }
        assert!(tasks[0].is_default() && !tasks[1].is_default());
        assert_eq!(tasks[0].controller_name(ControllerKind::R), "R");
        assert_eq!(tasks[1].controller_name(ControllerKind::P), "flocking");
        assert_eq!(tasks[2].controller_name(ControllerKind::P), "dispersion");
        assert!(tasks[0].ends_on_success());
        assert!(!tasks[1].ends_on_success() && !tasks[2].ends_on_success());
        assert_eq!(tasks[0].radar_range_km(), None);
        assert_eq!(tasks[1].radar_range_km(), Some(6.0));
        assert_eq!(
            tasks[2].radar_range_km(),
            Some(Dispersion::default().range_km)
        );
    }

    #[test]
    fn every_tick_gives_one_finite_value_per_name() {
        let bodies: Vec<Body> = [0.0, 4.0, 9.0, 30.0]
            .iter()
            .map(|&x| Body::new(DVec3::new(x, x / 3.0, 0.0), 10.0))
            .collect();
        let adjacency = crate::graph::adjacency(&bodies);
        let velocities = [DVec3::X * 0.1; 4];
        for task in [
            Task::default(),
            Task::Flocking(Flocking::default()),
            Task::Dispersion(Dispersion::default()),
        ] {
            let mut scorer = task.scorer(&context());
            for (tick, bodies) in [&bodies[..], &bodies[..1], &[]].into_iter().enumerate() {
                let values = scorer.observe(&TickState {
                    tick: tick as u64,
                    bodies,
                    velocities: &velocities,
                    adjacency: &adjacency[..bodies.len()],
                    radio: None,
                    reported: &[],
                });
                assert_eq!(values.len(), task.metric_names().len(), "{}", task.kind());
                assert!(
                    values.iter().all(|v| v.is_finite()),
                    "{}: {values:?}",
                    task.kind()
                );
            }
            let summary = serde_json::to_value(scorer.finish()).unwrap();
            assert_eq!(summary["kind"], task.kind());
        }
    }

    #[test]
    fn refusals_name_the_key_the_value_and_the_bound() {
        let e = TaskError {
            key: "task.gain".into(),
            value: -1.0,
            reason: "must be > 0".into(),
        };
        assert_eq!(e.to_string(), "task.gain = -1: must be > 0");
    }

    #[test]
    fn the_outcome_follows_success_and_the_first_failure() {
        // Ticks 0..=5: holds at 1 and 2, a failure at 3 undoes it, holds
        // again at 5.
        let mut t = OutcomeTracker::new(2.0, "x");
        let ticks = [
            (false, 10.0, false),
            (false, 8.0, true),
            (false, 7.0, true),
            (true, 20.0, false),
            (true, 12.0, false),
            (true, 9.0, true),
        ];
        for (tick, &(failed, score, holds)) in ticks.iter().enumerate() {
            t.observe(tick as u64, failed, score, holds);
        }
        let o = t.finish();
        assert!(o.success && o.success_at_end);
        assert_eq!(o.time_to_success_s, Some(2.0));
        assert_eq!(o.failure_s, Some(6.0));
        assert_eq!(o.score_before_failure, Some(7.0));
        assert_eq!(o.score_after_failure, Some(9.0));
        assert_eq!(o.time_to_success_after_failure_s, Some(4.0));
        // No failure: nothing around it.
        let mut t = OutcomeTracker::new(1.0, "x");
        t.observe(0, false, 1.0, false);
        let o = t.finish();
        assert!(!o.success && !o.success_at_end);
        assert_eq!(
            (o.failure_s, o.score_before_failure, o.score_after_failure),
            (None, None, None)
        );
        // A failure at tick 0 has no score before it; one the criterion
        // survives recovers in 0 s.
        let mut t = OutcomeTracker::new(1.0, "x");
        t.observe(0, true, 1.0, true);
        let o = t.finish();
        assert_eq!(o.score_before_failure, None);
        assert_eq!(o.time_to_success_after_failure_s, Some(0.0));
    }

    #[test]
    fn summaries_carry_their_kind_and_round_trip() {
        let summary = TaskSummary::Rendezvous(rendezvous::Summary {
            outcome: OutcomeTracker::new(1.0, "diameter_km").finish(),
            diameter_km: 2.5,
        });
        let json = serde_json::to_string(&summary).unwrap();
        assert!(
            json.starts_with("{\"kind\":\"rendezvous\",\"success\":false,"),
            "{json}"
        );
        assert!(json.contains("\"score\":\"diameter_km\""), "{json}");
        assert_eq!(serde_json::from_str::<TaskSummary>(&json).unwrap(), summary);
    }

    #[test]
    fn a_scenario_may_add_common_keys_beside_the_tasks_own() {
        // The shape a scenario's `[task]` can take with a key every task
        // shares (a score command): the task flattened beside it, its
        // unknown keys still refused by the task.
        #[derive(Debug, Deserialize, PartialEq, Default)]
        #[serde(default)]
        struct Table {
            #[serde(flatten)]
            task: Task,
            score: Vec<String>,
        }
        let t: Table =
            toml::from_str("kind = \"flocking\"\ngain = 0.5\nscore = [\"python3\"]").unwrap();
        assert_eq!(t.score, ["python3"]);
        assert!(matches!(t.task, Task::Flocking(f) if f.gain == 0.5));
        let e = toml::from_str::<Table>("kind = \"flocking\"\ngian = 0.5").unwrap_err();
        assert!(e.to_string().contains("unknown field `gian`"), "{e}");
    }
}

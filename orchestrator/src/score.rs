//! Scores of one run (MODEL.md "Scores of one run"), computed from the
//! world's frames alone: a pure function, so every figure in a summary can be
//! re-derived from `trajectory.csv`.

use std::collections::BTreeMap;

use serde::{Deserialize, Serialize};
use swarm_model::DeathCause;
use swarm_protocol::{BodyState, RunStatus};

use crate::scenario::Scenario;

/// One tick of ground truth as the orchestrator recorded it.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub tick: u64,
    /// When the world published it (CLOCK_MONOTONIC ns); latency only.
    pub published_ns: u64,
    pub status: RunStatus,
    /// Cut-vertex kills at this tick that found no cut vertex.
    pub no_cut_vertex: u32,
    pub bodies: Vec<BodyState>,
}

impl Frame {
    /// The true directed graph of this tick (MODEL.md): out-neighbours of
    /// each robot by index; dead robots have none.
    pub fn adjacency(&self) -> Vec<Vec<usize>> {
        let bodies: Vec<_> = self.bodies.iter().map(BodyState::body).collect();
        swarm_model::graph::adjacency(&bodies)
    }
}

/// What the world had to correct in one robot's commands.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Corrections {
    /// Non-finite velocity, applied as zero.
    pub nonfinite: u32,
    /// Faster than Ms, scaled down to Ms.
    pub overspeed: u32,
    /// Non-finite or out-of-range power setting, clamped.
    pub invalid_range: u32,
    /// For another tick or run, ignored.
    pub wrong_tick: u32,
    /// Commands beyond one per tick (flooding), ignored.
    pub flood: u32,
}

impl Corrections {
    fn of(body: &BodyState) -> Self {
        Self {
            nonfinite: body.nonfinite_commands,
            overspeed: body.overspeed_commands,
            invalid_range: body.invalid_range_commands,
            wrong_tick: body.wrong_tick_commands,
            flood: body.flood_commands,
        }
    }

    fn add(&mut self, other: Self) {
        self.nonfinite += other.nonfinite;
        self.overspeed += other.overspeed;
        self.invalid_range += other.invalid_range;
        self.wrong_tick += other.wrong_tick;
        self.flood += other.flood;
    }

    fn is_zero(&self) -> bool {
        *self == Self::default()
    }
}

/// A robot destroyed during the run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeathEvent {
    /// The first tick at which it was dead.
    pub tick: u64,
    pub robot: u32,
    /// "scheduled", "cut-vertex", "random" (the schedule), "died" (its
    /// process ended on its own or was killed from outside), "timeout".
    pub cause: String,
    /// How the process ended, as far as the orchestrator knows.
    pub how: String,
}

/// The result of one run: `swarm run --json` prints exactly this object.
/// Maps are keyed by robot id (as strings, JSON's only key type) and sorted,
/// so the same run serialises to the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub success: bool,
    /// Tr = k·dt at the tick the rendezvous test passed; null on failure.
    pub rendezvous_time_s: Option<f64>,
    /// Control steps executed (the final frame's tick).
    pub ticks: u64,
    pub robots: u32,
    /// Robots alive at the end.
    pub alive: u32,
    pub controller: String,
    pub seed: u64,
    /// Tc: wall-clock seconds from the start signal to the final frame.
    pub wall_s: f64,
    /// Wall-clock seconds to start the run's processes until all were ready.
    pub startup_s: f64,
    pub horizon_s: f64,
    /// S_i at the final tick.
    pub final_ranges_km: BTreeMap<String, f64>,
    /// Σ over the ticks sensed of (S_i/S_u)^4.
    pub radar_energy: BTreeMap<String, f64>,
    /// Commands the world corrected, summed over robots.
    pub corrected_commands: Corrections,
    /// The same, for each robot that needed any correction.
    pub corrected_commands_by_robot: BTreeMap<String, Corrections>,
    /// Robots destroyed, in order of tick then id.
    pub deaths: Vec<DeathEvent>,
    /// Ticks at which a scheduled cut-vertex kill found no cut vertex.
    pub no_cut_vertex_ticks: Vec<u64>,
    /// Whether the true graph's weak components ever grew (MODEL.md).
    pub split: bool,
    /// Whether every split was followed by one component again.
    pub recovered: bool,
    /// The last split's time to recover, null if none or never.
    pub time_to_recover_s: Option<f64>,
    pub splits: Vec<crate::connectivity::Split>,
}

/// The robots destroyed during the run, from the frames: the first frame
/// at which each is dead, with the world's cause. `how_died` says how the
/// processes that died on their own ended; the others were killed by the
/// orchestrator on the world's word.
pub fn deaths(
    scenario: &Scenario,
    frames: &[Frame],
    how_died: &BTreeMap<u32, String>,
) -> Vec<DeathEvent> {
    let mut events = Vec::new();
    let mut dead = vec![false; frames.first().map_or(0, |f| f.bodies.len())];
    for frame in frames {
        for (index, body) in frame.bodies.iter().enumerate() {
            if body.is_alive() || dead[index] {
                continue;
            }
            dead[index] = true;
            let id = index as u32 + 1;
            let cause = body.body().death.unwrap_or(DeathCause::Died);
            let how = match cause {
                DeathCause::Died => how_died
                    .get(&id)
                    .cloned()
                    .unwrap_or_else(|| "its process ended".into()),
                DeathCause::TimedOut => format!(
                    "no command within {} ms; killed by the orchestrator (SIGKILL)",
                    scenario.clock.robot_timeout_ms
                ),
                _ => "killed by the orchestrator (SIGKILL)".into(),
            };
            events.push(DeathEvent {
                tick: frame.tick,
                robot: id,
                cause: cause.as_str().into(),
                how,
            });
        }
    }
    events
}

/// Scores a run from its frames (ticks 0..=final, in order). `frames` must
/// not be empty.
pub fn summarize(
    scenario: &Scenario,
    frames: &[Frame],
    wall_s: f64,
    startup_s: f64,
    how_died: &BTreeMap<u32, String>,
) -> Summary {
    let last = frames.last().expect("a run has at least its first frame");
    let success = last.status == RunStatus::Rendezvous;
    let timeline = crate::connectivity::timeline(frames);
    let scores = crate::connectivity::split_scores(&timeline, scenario.dt_s);
    let mut radar_energy = BTreeMap::new();
    let mut final_ranges_km = BTreeMap::new();
    let mut corrected_commands = Corrections::default();
    let mut corrected_commands_by_robot = BTreeMap::new();
    for (index, body) in last.bodies.iter().enumerate() {
        let id = (index + 1).to_string();
        // Sensing happens at every tick but the final one (step 0 stops first).
        let energy: f64 = frames[..frames.len() - 1]
            .iter()
            .map(|f| &f.bodies[index])
            .filter(|b| b.is_alive())
            .map(|b| swarm_model::radar_energy(b.range_km, scenario.radar.max_range_km))
            .sum();
        radar_energy.insert(id.clone(), energy);
        final_ranges_km.insert(id.clone(), body.range_km);
        let c = Corrections::of(body);
        corrected_commands.add(c);
        if !c.is_zero() {
            corrected_commands_by_robot.insert(id, c);
        }
    }
    Summary {
        success,
        rendezvous_time_s: success.then_some(last.tick as f64 * scenario.dt_s),
        ticks: last.tick,
        robots: scenario.robots,
        alive: last.bodies.iter().filter(|b| b.is_alive()).count() as u32,
        controller: scenario.controller.kind.as_str().to_string(),
        seed: scenario.seed,
        wall_s,
        startup_s,
        horizon_s: scenario.max_time_s,
        final_ranges_km,
        radar_energy,
        corrected_commands,
        corrected_commands_by_robot,
        deaths: deaths(scenario, frames, how_died),
        no_cut_vertex_ticks: frames
            .iter()
            .filter(|f| f.no_cut_vertex > 0)
            .map(|f| f.tick)
            .collect(),
        split: scores.split,
        recovered: scores.recovered,
        time_to_recover_s: scores.time_to_recover_s,
        splits: scores.splits,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn body(range_km: f64, alive: bool) -> BodyState {
        BodyState {
            position_km: [0.0; 3],
            range_km,
            alive: alive as u32,
            nonfinite_commands: 0,
            overspeed_commands: 0,
            invalid_range_commands: 0,
            wrong_tick_commands: 0,
            flood_commands: 0,
            death_cause: if alive {
                0
            } else {
                DeathCause::Scheduled as u32
            },
            _reserved: 0,
        }
    }

    fn frame(tick: u64, status: RunStatus, bodies: Vec<BodyState>) -> Frame {
        Frame {
            tick,
            published_ns: 0,
            status,
            no_cut_vertex: 0,
            bodies,
        }
    }

    #[test]
    fn success_time_is_the_final_tick_times_dt() {
        let s = Scenario {
            robots: 2,
            dt_s: 0.5,
            ..Scenario::default()
        };
        let frames = vec![
            frame(
                0,
                RunStatus::Running,
                vec![body(5.0, true), body(5.0, true)],
            ),
            frame(
                1,
                RunStatus::Running,
                vec![body(10.0, true), body(5.0, true)],
            ),
            frame(
                2,
                RunStatus::Rendezvous,
                vec![body(15.0, true), body(5.0, true)],
            ),
        ];
        let sum = summarize(&s, &frames, 0.1, 0.0, &BTreeMap::new());
        assert!(sum.success);
        assert_eq!(sum.rendezvous_time_s, Some(1.0));
        assert_eq!(sum.ticks, 2);
        assert_eq!(sum.final_ranges_km["1"], 15.0);
        // Energy over the two sensed ticks: (5/50)^4 + (10/50)^4.
        let expected = 0.1f64.powi(4) + 0.2f64.powi(4);
        assert!((sum.radar_energy["1"] - expected).abs() < 1e-15);
        assert!((sum.radar_energy["2"] - 2.0 * 0.1f64.powi(4)).abs() < 1e-15);
    }

    #[test]
    fn failure_has_no_rendezvous_time_and_counts_the_living() {
        let s = Scenario {
            robots: 2,
            ..Scenario::default()
        };
        let frames = vec![
            frame(
                0,
                RunStatus::Running,
                vec![body(5.0, true), body(5.0, true)],
            ),
            frame(
                1,
                RunStatus::Horizon,
                vec![body(5.0, true), body(5.0, false)],
            ),
        ];
        let sum = summarize(&s, &frames, 0.1, 0.0, &BTreeMap::new());
        assert!(!sum.success);
        assert_eq!(sum.rendezvous_time_s, None);
        assert_eq!(sum.alive, 1);
    }

    #[test]
    fn dead_robots_spend_no_energy_and_corrections_are_summed() {
        let s = Scenario {
            robots: 2,
            ..Scenario::default()
        };
        let mut troubled = body(5.0, true);
        troubled.nonfinite_commands = 2;
        troubled.overspeed_commands = 1;
        let frames = vec![
            frame(0, RunStatus::Running, vec![body(50.0, false), troubled]),
            frame(1, RunStatus::Horizon, vec![body(50.0, false), troubled]),
        ];
        let sum = summarize(&s, &frames, 0.1, 0.0, &BTreeMap::new());
        assert_eq!(sum.radar_energy["1"], 0.0);
        assert_eq!(sum.corrected_commands.nonfinite, 2);
        assert_eq!(sum.corrected_commands.overspeed, 1);
        assert_eq!(sum.corrected_commands_by_robot.len(), 1);
        assert!(sum.corrected_commands_by_robot.contains_key("2"));
    }
}

//! The scores of one run, kept tick by tick as frames arrive: a [`Scorer`]
//! holds only what the summary needs (energy sums, deaths, splits), never
//! the frames, so a long or large run's memory does not grow with its
//! length. Pure: frames in, a [`Summary`] out.

use std::collections::BTreeMap;

use swarm_model::{Body, Corrections, DeathCause, graph, radar_energy};
use swarm_protocol::RunStatus;
use swarm_results::{DeathEvent, JamEvent, Resilience, Summary, Tick};

use swarm_model::task::{TaskScorer, TickState};

use crate::Frame;
use crate::connectivity::{SplitTracker, of_tick};
use crate::radio::RadioScorer;
use crate::scenario::Scenario;
use crate::timing::TimingScorer;

/// How a robot's death reads in the summary, by the world's cause and what
/// the orchestrator knows of its process.
fn how(cause: DeathCause, died: Option<&String>, robot_timeout_ms: u32) -> String {
    match cause {
        DeathCause::Died | DeathCause::HostLost => {
            died.cloned().unwrap_or_else(|| "its process ended".into())
        }
        DeathCause::TimedOut => {
            format!("no command within {robot_timeout_ms} ms; killed by the orchestrator (SIGKILL)")
        }
        _ => "killed by the orchestrator (SIGKILL)".into(),
    }
}

/// Robots alive at the end outside the anchor's weak component (the
/// largest one's, smallest label first, without a live anchor).
fn stranded(adjacency: &[Vec<usize>], bodies: &[Body], anchor: u32) -> u32 {
    let alive: Vec<bool> = bodies.iter().map(Body::is_alive).collect();
    let labels = graph::weak_labels(adjacency, &alive);
    let anchor_label = (anchor as usize)
        .checked_sub(1)
        .and_then(|i| labels.get(i).copied().flatten());
    let home = anchor_label.or_else(|| {
        let mut sizes = BTreeMap::new();
        for label in labels.iter().flatten() {
            *sizes.entry(*label).or_insert(0usize) += 1;
        }
        // The largest; ties to the smallest label.
        sizes
            .into_iter()
            .max_by(|a, b| a.1.cmp(&b.1).then(b.0.cmp(&a.0)))
            .map(|(label, _)| label)
    });
    labels
        .iter()
        .flatten()
        .filter(|&&l| Some(l) != home)
        .count() as u32
}

/// Scores a run frame by frame (ticks 0..=final, in order).
#[derive(Debug, Clone)]
pub struct Scorer {
    max_range_km: f64,
    robot_timeout_ms: u32,
    energy: Vec<f64>,
    dead: Vec<bool>,
    deaths: Vec<DeathEvent>,
    no_cut_vertex_ticks: Vec<u64>,
    splits: SplitTracker,
    /// The last frame's true graph.
    adjacency: Vec<Vec<usize>>,
    timing: TimingScorer,
    dt_s: f64,
    anchor: u32,
    /// Over the ticks: the smallest largest-component share, their sum,
    /// the ticks observed, and the steps (ticks before the final one) with
    /// a split not yet recovered.
    share_min: f64,
    share_sum: f64,
    observed: u64,
    split_ticks: u64,
    /// Radar energy from the first death or jam on, once there is one.
    energy_after_failure: Option<f64>,
    /// Each jam, and whom it has silenced so far.
    jams: Vec<JamEvent>,
    /// The task's own scores, and its metrics at the last tick; none for
    /// the rendezvous, whose scores are the summary's own fields (nothing
    /// would read its metrics, so no tick computes them).
    task: Option<TaskScorer>,
    task_metrics: Vec<f64>,
    /// The radio's graph and messages, in a run with `[radio]`.
    radio: Option<RadioScorer>,
    /// The task's value each robot reported since the last frame (a task
    /// that reads one, [`swarm_model::task::Task::reported_value`]).
    reported_name: Option<String>,
    reported: Vec<Option<f64>>,
}

impl Scorer {
    pub fn new(scenario: &Scenario) -> Self {
        let n = scenario.robots as usize;
        Self {
            max_range_km: scenario.radar.max_range_km,
            robot_timeout_ms: scenario.clock.robot_timeout_ms,
            energy: vec![0.0; n],
            dead: vec![false; n],
            deaths: Vec::new(),
            no_cut_vertex_ticks: Vec::new(),
            splits: SplitTracker::new(scenario.dt_s),
            adjacency: Vec::new(),
            timing: TimingScorer::new(scenario),
            dt_s: scenario.dt_s,
            anchor: scenario.dynamics.anchor,
            share_min: 1.0,
            share_sum: 0.0,
            observed: 0,
            split_ticks: 0,
            energy_after_failure: None,
            jams: crate::wire::jams(scenario)
                .iter()
                .map(JamEvent::new)
                .collect(),
            task: (!scenario.task().is_default())
                .then(|| scenario.task().scorer(&scenario.task_context())),
            task_metrics: Vec::new(),
            radio: scenario
                .medium()
                .map(|medium| RadioScorer::new(medium, n, scenario.dt_s)),
            reported_name: scenario.task().reported_value().map(str::to_owned),
            reported: Vec::new(),
        }
    }

    /// The agents' values the next frame completed: the task's own value,
    /// if it reads one, is taken from them.
    pub fn take_reported(&mut self, rows: &[swarm_results::AgentValueRow]) {
        let Some(name) = &self.reported_name else {
            return;
        };
        self.reported = vec![None; self.dead.len()];
        for row in rows.iter().filter(|r| &r.name == name) {
            if let Some(slot) = (row.robot as usize)
                .checked_sub(1)
                .and_then(|i| self.reported.get_mut(i))
            {
                *slot = Some(row.value);
            }
        }
    }

    /// The radar's radio tally of `tick` (`[radio]` only).
    pub fn take_radio_tally(&mut self, tick: u64, tallies: &[swarm_protocol::RadioTally]) {
        if let Some(radio) = &mut self.radio {
            radio.take_tally(tick, tallies);
        }
    }

    /// Takes the next frame; `how_died` says how the processes that died
    /// on their own ended (the others were killed by the orchestrator on
    /// the world's word). Returns the tick as the run's outputs see it.
    pub fn observe<'a>(
        &'a mut self,
        frame: &'a Frame,
        how_died: &BTreeMap<u32, String>,
    ) -> Tick<'a> {
        // Sensing happens at every tick but the final one (step 0 stops
        // first), and only the final frame is not Running.
        let first_new = self.deaths.len();
        for (index, body) in frame.bodies.iter().enumerate() {
            let Some(cause) = body.death else { continue };
            if std::mem::replace(&mut self.dead[index], true) {
                continue;
            }
            let robot = index as u32 + 1;
            self.deaths.push(DeathEvent {
                tick: frame.tick,
                robot,
                cause: cause.as_str().into(),
                how: how(cause, how_died.get(&robot), self.robot_timeout_ms),
            });
        }
        // A jam is a failure too: its links fail, and the robots pay for it.
        if !self.deaths.is_empty() || frame.bodies.iter().any(|b| b.jammed) {
            self.energy_after_failure.get_or_insert(0.0);
        }
        if frame.status == RunStatus::Running {
            for (energy, body) in self.energy.iter_mut().zip(&frame.bodies) {
                if body.is_alive() {
                    let e = radar_energy(body.range_km, self.max_range_km);
                    *energy += e;
                    if let Some(after) = &mut self.energy_after_failure {
                        *after += e;
                    }
                }
            }
        }
        for record in self.jams.iter_mut() {
            let jam = record.jam();
            if !jam.is_active(frame.tick) {
                continue;
            }
            let inside = (1..)
                .zip(&frame.bodies)
                .filter(|(_, b)| b.jammed && jam.sphere.holds(b.position));
            let mut at_once = 0;
            for (id, _) in inside {
                at_once += 1;
                if let Err(at) = record.robots.binary_search(&id) {
                    record.robots.insert(at, id);
                }
            }
            record.most_at_once = record.most_at_once.max(at_once);
        }
        if frame.no_cut_vertex > 0 {
            self.no_cut_vertex_ticks.push(frame.tick);
        }
        let (connectivity, adjacency) = of_tick(frame.tick, &frame.bodies);
        if frame.tick == 0 && frame.bodies.iter().any(|b| !b.is_alive() || b.jammed) {
            // Tick 0's failures struck the deployment itself: compare with
            // it, every robot alive and heard, at the same positions.
            let deployed: Vec<Body> = frame
                .bodies
                .iter()
                .map(|b| Body::new(b.position, b.range_km))
                .collect();
            self.splits
                .before_first_tick(of_tick(0, &deployed).0.weak_components);
        }
        self.splits.observe(&connectivity);
        self.share_min = self.share_min.min(connectivity.largest_share);
        self.share_sum += connectivity.largest_share;
        self.observed += 1;
        // Time split is the time from each split to its recovery (or the
        // end): a step of dt for each tick but the final one, which ends the
        // run; a deployment that starts apart and joins never split.
        self.split_ticks += u64::from(frame.status == RunStatus::Running && self.splits.is_open());
        self.adjacency = adjacency;
        if let Some(radio) = &mut self.radio {
            let sensing = (&connectivity, &self.adjacency[..]);
            radio.observe(
                frame.tick,
                &frame.bodies,
                frame.status == RunStatus::Running,
                sensing,
            );
        }
        // The velocities of the step into this tick: the world's, as
        // velocity.csv has them.
        if let Some(task) = &mut self.task {
            self.task_metrics = task.observe(&TickState {
                tick: frame.tick,
                bodies: &frame.bodies,
                velocities: &frame.velocities,
                adjacency: &self.adjacency,
                radio: self.radio.as_ref().map(|r| r.graph(&self.adjacency)),
                reported: &self.reported,
            });
            self.reported.clear();
        }
        let (timing, missed) = self.timing.observe(frame);
        Tick {
            tick: frame.tick,
            published_ns: frame.published_ns,
            bodies: &frame.bodies,
            adjacency: &self.adjacency,
            connectivity,
            deaths: &self.deaths[first_new..],
            timing,
            missed,
            interventions: &[],
            velocities: &[],
            agent_values: &[],
            task_metrics: &self.task_metrics,
            radio: self.radio.as_ref().map_or(&[], |r| r.completed()),
            radio_links: self.radio.as_ref().map(|r| r.graph(&self.adjacency)),
        }
    }

    /// A jam steering started at `tick`, active until the horizon or its
    /// end ([`Scorer::end_jam`]).
    pub fn add_jam(&mut self, jam: &swarm_model::area::Jam) {
        self.jams.push(JamEvent::new(jam));
    }

    /// The jam at `index` (the scenario's first, then steering's) ends
    /// before `tick`.
    pub fn end_jam(&mut self, index: usize, tick: u64) {
        if let Some(jam) = self.jams.get_mut(index) {
            jam.until_tick = jam.until_tick.min(tick);
        }
    }

    /// How many jams there are so far.
    pub fn jam_count(&self) -> usize {
        self.jams.len()
    }

    /// When the run was held by steering: not on its clock.
    pub fn set_paused(&mut self, pauses: &[(u64, u64)]) {
        self.timing.set_paused(pauses);
    }

    /// The summary of a run stopped by a signal at `last`, the last frame
    /// observed (not its final one): the scores of the ticks up to it,
    /// marked interrupted.
    pub fn finish_interrupted(
        self,
        scenario: &Scenario,
        last: &Frame,
        wall_s: f64,
        startup_s: f64,
    ) -> Summary {
        Summary {
            interrupted: true,
            ..self.finish(scenario, last, wall_s, startup_s)
        }
    }

    /// The summary, from the last frame observed.
    pub fn finish(self, scenario: &Scenario, last: &Frame, wall_s: f64, startup_s: f64) -> Summary {
        let success = last.status == RunStatus::Rendezvous;
        let scores = self.splits.scores();
        let timing = self.timing.finish(last);
        let mut radar_energy = BTreeMap::new();
        let mut final_ranges_km = BTreeMap::new();
        let mut corrected_commands = Corrections::default();
        let mut corrected_commands_by_robot = BTreeMap::new();
        for (index, (body, c)) in last.bodies.iter().zip(&last.corrections).enumerate() {
            let id = (index + 1).to_string();
            radar_energy.insert(id.clone(), self.energy[index]);
            final_ranges_km.insert(id.clone(), body.range_km);
            corrected_commands.add(*c);
            if !c.is_zero() {
                corrected_commands_by_robot.insert(id, *c);
            }
        }
        Summary {
            success,
            interrupted: false,
            rendezvous_time_s: success.then_some(last.tick as f64 * scenario.dt_s),
            ticks: last.tick,
            robots: scenario.robots,
            alive: last.bodies.iter().filter(|b| b.is_alive()).count() as u32,
            // The law robot-agent ran: the rendezvous's [P] or [R], else the task's.
            controller: scenario
                .task()
                .controller_name(scenario.controller.kind)
                .to_string(),
            controllers: crate::agent_program::controllers(scenario),
            planar: scenario.dynamics.planar,
            seed: scenario.seed,
            wall_s,
            startup_s,
            horizon_s: scenario.max_time_s,
            rendezvous_km: scenario.rendezvous_km,
            anchor: scenario.dynamics.anchor,
            final_ranges_km,
            radar_energy,
            corrected_commands,
            corrected_commands_by_robot,
            dropped_agent_values: BTreeMap::new(),
            deaths: self.deaths,
            no_cut_vertex_ticks: self.no_cut_vertex_ticks,
            split: scores.split,
            recovered: scores.recovered,
            time_to_recover_s: scores.time_to_recover_s,
            splits: scores.splits,
            resilience: Resilience {
                largest_share_min: self.share_min,
                largest_share_mean: if self.observed == 0 {
                    1.0
                } else {
                    self.share_sum / self.observed as f64
                },
                time_split_s: self.split_ticks as f64 * self.dt_s,
                stranded: stranded(&self.adjacency, &last.bodies, self.anchor),
                energy_after_failure: self.energy_after_failure,
            },
            jams: self.jams,
            timing: Some(timing),
            interventions: Vec::new(),
            task: self.task.map(|scorer| swarm_results::TaskScores {
                builtin: Some(scorer.finish()),
                ..Default::default()
            }),
            radio: self.radio.map(RadioScorer::finish),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::{Body, DVec3};

    fn body(range_km: f64, alive: bool) -> Body {
        let mut b = Body::new(DVec3::ZERO, range_km);
        if !alive {
            b.destroy(DeathCause::Scheduled);
        }
        b
    }

    fn frame(tick: u64, status: RunStatus, bodies: Vec<Body>) -> Frame {
        Frame {
            tick,
            published_ns: 0,
            status,
            no_cut_vertex: 0,
            scheduled_ns: 0,
            commands_due_ns: 0,
            overrun: false,
            lost_wakeups: 0,
            realtime_priority: false,
            corrections: vec![Corrections::default(); bodies.len()],
            lateness: vec![Default::default(); bodies.len()],
            latency: vec![Default::default(); bodies.len()],
            velocities: vec![DVec3::ZERO; bodies.len()],
            bodies,
        }
    }

    fn score(s: &Scenario, frames: &[Frame], how_died: &BTreeMap<u32, String>) -> Summary {
        let mut scorer = Scorer::new(s);
        for f in frames {
            scorer.observe(f, how_died);
        }
        scorer.finish(s, frames.last().unwrap(), 0.1, 0.0)
    }

    fn scenario(robots: u32) -> Scenario {
        Scenario {
            robots,
            ..Scenario::default()
        }
    }

    /// Robots on the x axis at these km, range 5 km, alive or not.
    fn line(robots: &[(f64, bool)]) -> Vec<Body> {
        robots
            .iter()
            .map(|&(x, alive)| {
                let mut b = Body::new(DVec3::new(x, 0.0, 0.0), 5.0);
                if !alive {
                    b.destroy(DeathCause::Scheduled);
                }
                b
            })
            .collect()
    }

    #[test]
    fn a_failure_or_jam_at_tick_0_that_splits_the_deployment_is_a_split() {
        let s = scenario(3);
        let path = [(0.0, true), (4.0, true), (8.0, true)];
        let cut = [(0.0, true), (4.0, false), (8.0, true)];
        let split_at_0 = |first: Vec<Body>| {
            let frames = vec![
                frame(0, RunStatus::Running, first),
                frame(1, RunStatus::Horizon, line(&path)),
            ];
            score(&s, &frames, &BTreeMap::new())
        };
        let killed = split_at_0(line(&cut));
        assert!(killed.split && killed.recovered, "{killed:?}");
        assert_eq!(killed.splits[0].tick, 0);
        let mut jammed = line(&path);
        jammed[1].jammed = true;
        let jam = split_at_0(jammed);
        assert_eq!((jam.split, jam.splits.len()), (true, 1));
        // A deployment that starts split, nobody dead or jammed: no split.
        let apart = split_at_0(line(&[(0.0, true), (9.0, true), (18.0, true)]));
        assert!(!apart.split);
    }

    #[test]
    fn a_split_is_scored_by_its_share_its_time_the_stranded_and_the_energy_after() {
        // A path 0-4-8-12 km (anchor robot 1); robot 2 dies at tick 1:
        // {1} and {3, 4} from t = 2 s to the end of the run at tick 2 (4 s).
        let s = Scenario {
            dt_s: 2.0,
            ..scenario(4)
        };
        let path = [(0.0, true), (4.0, true), (8.0, true), (12.0, true)];
        let cut = [(0.0, true), (4.0, false), (8.0, true), (12.0, true)];
        let frames = vec![
            frame(0, RunStatus::Running, line(&path)),
            frame(1, RunStatus::Running, line(&cut)),
            frame(2, RunStatus::Horizon, line(&cut)),
        ];
        let sum = score(&s, &frames, &BTreeMap::new());
        let r = &sum.resilience;
        assert_eq!(r.largest_share_min, 2.0 / 3.0);
        assert_eq!(r.largest_share_mean, (1.0 + 2.0 / 3.0 + 2.0 / 3.0) / 3.0);
        assert_eq!(r.time_split_s, 2.0);
        // Robots 3 and 4 are alive but not with the anchor.
        assert_eq!(r.stranded, 2);
        // Sensing at tick 1 only (tick 2 is final): three live robots at 5 km.
        let e = radar_energy(5.0, s.radar.max_range_km);
        assert_eq!(r.energy_after_failure, Some(3.0 * e));
        // Without the anchor the home is the largest component.
        let no_anchor = Scenario {
            dynamics: crate::scenario::Dynamics {
                anchor: 0,
                ..Scenario::default().dynamics
            },
            ..s.clone()
        };
        assert_eq!(
            score(&no_anchor, &frames, &BTreeMap::new())
                .resilience
                .stranded,
            1
        );
        // A run that never lost a robot: whole, never split, no energy after.
        let whole = score(&s, &frames[..1], &BTreeMap::new()).resilience;
        assert_eq!(
            whole,
            Resilience {
                energy_after_failure: None,
                ..Resilience::default()
            }
        );
    }

    #[test]
    fn time_split_runs_from_a_split_to_its_recovery_or_the_horizon_only() {
        let s = scenario(3);
        let path = line(&[(0.0, true), (4.0, true), (8.0, true)]);
        let cut = line(&[(0.0, true), (4.0, false), (8.0, true)]);
        let apart = line(&[(0.0, true), (9.0, true), (18.0, true)]);
        let run = |bodies: Vec<Vec<Body>>| {
            let last = bodies.len() - 1;
            let frames: Vec<Frame> = bodies
                .into_iter()
                .enumerate()
                .map(|(tick, b)| {
                    let status = if tick == last {
                        RunStatus::Horizon
                    } else {
                        RunStatus::Running
                    };
                    frame(tick as u64, status, b)
                })
                .collect();
            score(&s, &frames, &BTreeMap::new())
        };
        // A deployment that starts apart and joins at tick 1 never split.
        let joined = run(vec![apart, path.clone(), path.clone()]);
        assert_eq!((joined.split, joined.resilience.time_split_s), (false, 0.0));
        // Cut at tick 0 and never joined again: split for the whole horizon
        // of 3 ticks × 1 s, not for the 4 frames 0..=3.
        let never = run(vec![cut.clone(), cut.clone(), cut.clone(), cut.clone()]);
        assert!(never.split && !never.recovered);
        assert_eq!(never.resilience.time_split_s, 3.0);
        // Cut at tick 1, joined at tick 3: split for 2 s, its time to recover.
        let back = run(vec![
            path.clone(),
            cut.clone(),
            cut.clone(),
            path.clone(),
            path,
        ]);
        assert_eq!(back.resilience.time_split_s, 2.0);
        assert_eq!(back.time_to_recover_s, Some(2.0));
    }

    #[test]
    fn success_time_is_the_final_tick_times_dt() {
        let s = Scenario {
            dt_s: 0.5,
            ..scenario(2)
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
        let sum = score(&s, &frames, &BTreeMap::new());
        assert!(sum.success);
        assert_eq!(sum.rendezvous_time_s, Some(1.0));
        assert_eq!(sum.ticks, 2);
        assert_eq!(sum.final_ranges_km["1"], 15.0);
        assert_eq!((sum.anchor, sum.rendezvous_km), (1, 3.0));
        // Energy over the two sensed ticks: (5/50)^4 + (10/50)^4.
        let expected = 0.1f64.powi(4) + 0.2f64.powi(4);
        assert!((sum.radar_energy["1"] - expected).abs() < 1e-15);
        assert!((sum.radar_energy["2"] - 2.0 * 0.1f64.powi(4)).abs() < 1e-15);
    }

    #[test]
    fn failure_has_no_rendezvous_time_and_counts_the_living() {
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
        let sum = score(&scenario(2), &frames, &BTreeMap::new());
        assert!(!sum.success);
        assert_eq!(sum.rendezvous_time_s, None);
        assert_eq!(sum.alive, 1);
    }

    #[test]
    fn dead_robots_spend_no_energy_and_corrections_are_summed() {
        let troubled = Corrections {
            nonfinite: 2,
            overspeed: 1,
            ..Corrections::default()
        };
        let mut frames = vec![
            frame(
                0,
                RunStatus::Running,
                vec![body(50.0, false), body(5.0, true)],
            ),
            frame(
                1,
                RunStatus::Horizon,
                vec![body(50.0, false), body(5.0, true)],
            ),
        ];
        frames[1].corrections[1] = troubled;
        let sum = score(&scenario(2), &frames, &BTreeMap::new());
        assert_eq!(sum.radar_energy["1"], 0.0);
        assert_eq!(sum.corrected_commands.nonfinite, 2);
        assert_eq!(sum.corrected_commands.overspeed, 1);
        assert_eq!(sum.corrected_commands_by_robot.len(), 1);
        assert!(sum.corrected_commands_by_robot.contains_key("2"));
    }

    #[test]
    fn each_death_is_told_once_at_its_first_tick_with_how_it_happened() {
        let mut died = body(5.0, true);
        died.destroy(DeathCause::Died);
        let mut late = body(5.0, true);
        late.destroy(DeathCause::TimedOut);
        let frames = [
            frame(
                0,
                RunStatus::Running,
                vec![body(5.0, true), body(5.0, true), body(5.0, true)],
            ),
            frame(
                1,
                RunStatus::Running,
                vec![died, body(5.0, true), body(5.0, false)],
            ),
            frame(2, RunStatus::Horizon, vec![died, late, body(5.0, false)]),
        ];
        let how_died = BTreeMap::from([(1, "was killed by signal 9 (SIGKILL)".to_string())]);
        let s = scenario(3);
        let mut scorer = Scorer::new(&s);
        let told: Vec<Vec<(u64, u32)>> = frames
            .iter()
            .map(|f| {
                let tick = scorer.observe(f, &how_died);
                tick.deaths.iter().map(|d| (d.tick, d.robot)).collect()
            })
            .collect();
        assert_eq!(told, [vec![], vec![(1, 1), (1, 3)], vec![(2, 2)]]);
        let sum = scorer.finish(&s, &frames[2], 0.0, 0.0);
        let deaths: Vec<(&str, &str)> = sum
            .deaths
            .iter()
            .map(|d| (d.cause.as_str(), d.how.as_str()))
            .collect();
        assert_eq!(
            deaths,
            [
                ("died", "was killed by signal 9 (SIGKILL)"),
                ("scheduled", "killed by the orchestrator (SIGKILL)"),
                (
                    "timeout",
                    "no command within 1000 ms; killed by the orchestrator (SIGKILL)"
                ),
            ]
        );
        assert_eq!(sum.alive, 0);
    }

    #[test]
    fn an_interrupted_run_is_scored_on_the_ticks_it_had() {
        let mut died = body(5.0, true);
        died.destroy(DeathCause::Died);
        let frames = [
            frame(
                0,
                RunStatus::Running,
                vec![body(5.0, true), body(5.0, true)],
            ),
            frame(1, RunStatus::Running, vec![died, body(10.0, true)]),
            frame(2, RunStatus::Running, vec![died, body(10.0, true)]),
            frame(3, RunStatus::Rendezvous, vec![died, body(10.0, true)]),
        ];
        let s = scenario(2);
        let whole = score(&s, &frames, &BTreeMap::new());
        let mut scorer = Scorer::new(&s);
        for f in &frames[..2] {
            scorer.observe(f, &BTreeMap::new());
        }
        let partial = scorer.finish_interrupted(&s, &frames[1], 0.0, 0.0);
        assert!(partial.interrupted && !whole.interrupted);
        assert!(!partial.success && whole.success);
        assert_eq!((partial.ticks, whole.ticks), (1, 3));
        assert_eq!(partial.rendezvous_time_s, None);
        assert_eq!(partial.deaths, whole.deaths);
        assert_eq!(partial.final_ranges_km["2"], 10.0);
        // Robot 2 sensed ticks 0 and 1 of the partial run, and tick 2 too of the whole.
        assert!(partial.radar_energy["2"] < whole.radar_energy["2"]);
    }
}

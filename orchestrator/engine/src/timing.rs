//! How a run kept time, followed frame by frame: the world's lateness
//! against its schedule, each robot's command latencies (HDR histograms,
//! not sorted vectors), late commands and missed ticks.
//!
//! Realtime ticks the emulator itself published after their commands'
//! cutoff are **stalled**: the robots' time for them was over before their
//! detections could exist (the orchestrator stopped draining frames, so
//! the world blocked on its full frame buffer, or the world was not
//! scheduled). A stalled tick's misses are the emulator's, and so are
//! those of the tick before it (whose frame the blocked world held back),
//! and as many of a robot's late commands as it has such misses not yet
//! answered late; none is charged to the robot.

use hdrhistogram::Histogram;
use swarm_model::ClockMode;
use swarm_results::{HostTiming, Quantiles, RobotTiming, Timing, TimingRow};

use crate::Frame;
use crate::scenario::Scenario;

/// Latencies up to an hour (µs), two significant figures: about 10 KiB a
/// histogram.
fn histogram() -> Histogram<u32> {
    Histogram::new_with_bounds(1, 3_600_000_000, 2).expect("valid bounds")
}

fn quantiles(h: &Histogram<u32>) -> Quantiles {
    if h.is_empty() {
        return Quantiles::default();
    }
    Quantiles {
        p50: h.value_at_quantile(0.5),
        p99: h.value_at_quantile(0.99),
        max: h.max(),
        count: h.len(),
    }
}

/// Follows a run's timing frame by frame.
#[derive(Debug, Clone)]
pub struct TimingScorer {
    mode: ClockMode,
    time_scale: f64,
    dt_s: f64,
    world_late: Histogram<u32>,
    overruns: u64,
    realtime_priority: bool,
    lost_wakeups: u64,
    latencies: Vec<Histogram<u32>>,
    /// When tick 0 was due.
    origin: Option<u64>,
    /// The first and the last tick on the clock: (tick, when due) and
    /// (tick, when published).
    first: Option<(u64, u64)>,
    last: Option<(u64, u64)>,
    /// Each robot's missed count at the last frame.
    missed: Vec<u32>,
    /// Each robot's late count at the last frame.
    late: Vec<u32>,
    missed_now: Vec<u32>,
    /// The last frame's tick was stalled: the misses this frame reports
    /// (of the last tick's commands) are the emulator's.
    last_stalled: bool,
    stalled_ticks: u64,
    /// Per robot: misses and late commands due to stalls, and the stall
    /// misses whose late command has not come yet.
    missed_in_stalls: Vec<u32>,
    late_in_stalls: Vec<u32>,
    stall_misses_unanswered: Vec<u32>,
    /// With `[[host]]`s: each machine's name and robots, home first.
    machines: Vec<(String, Vec<u32>)>,
    /// Steering's pauses (CLOCK_MONOTONIC ns).
    pauses: Vec<(u64, u64)>,
}

impl TimingScorer {
    pub fn new(scenario: &Scenario) -> Self {
        let n = scenario.robots as usize;
        Self {
            mode: scenario.clock.mode,
            time_scale: scenario.clock.time_scale,
            dt_s: scenario.dt_s,
            world_late: histogram(),
            overruns: 0,
            realtime_priority: false,
            lost_wakeups: 0,
            latencies: (0..n).map(|_| histogram()).collect(),
            origin: None,
            first: None,
            last: None,
            missed: vec![0; n],
            late: vec![0; n],
            missed_now: Vec::new(),
            last_stalled: false,
            stalled_ticks: 0,
            missed_in_stalls: vec![0; n],
            late_in_stalls: vec![0; n],
            stall_misses_unanswered: vec![0; n],
            machines: machines(scenario),
            pauses: Vec::new(),
        }
    }

    /// Takes the next frame; returns its timing row and the robots whose
    /// command missed the last tick's cutoff.
    pub fn observe(&mut self, frame: &Frame) -> (TimingRow, &[u32]) {
        // Realtime tick 0 is the warm-up, off the clock: the schedule (and
        // what it achieved) starts at tick 1.
        let on_the_clock = self.mode == ClockMode::Lockstep || frame.tick > 0;
        let origin = *self.origin.get_or_insert(frame.scheduled_ns);
        if on_the_clock {
            self.first.get_or_insert((frame.tick, frame.scheduled_ns));
            self.last = Some((frame.tick, frame.published_ns));
        }
        let start_late_us = frame.published_ns.saturating_sub(frame.scheduled_ns) / 1000;
        if self.mode == ClockMode::Realtime && on_the_clock {
            let _ = self.world_late.record(start_late_us.max(1));
        }
        self.overruns += u64::from(frame.overrun);
        self.realtime_priority = frame.realtime_priority;
        // A running count: the last frame's is the run's.
        self.lost_wakeups = self.lost_wakeups.max(u64::from(frame.lost_wakeups));
        let stalled = self.mode == ClockMode::Realtime
            && frame.commands_due_ns > 0
            && frame.published_ns > frame.commands_due_ns;
        self.stalled_ticks += u64::from(stalled);
        let (mut sum, mut count, mut max, mut late) = (0u64, 0u64, 0u32, 0u32);
        self.missed_now.clear();
        for (index, (latency, lateness)) in frame.latency.iter().zip(&frame.lateness).enumerate() {
            let h = &mut self.latencies[index];
            if latency.applied_us > 0 {
                let _ = h.record(u64::from(latency.applied_us));
                sum += u64::from(latency.applied_us);
                count += 1;
                max = max.max(latency.applied_us);
            }
            if latency.late_us > 0 {
                let _ = h.record(u64::from(latency.late_us));
            }
            let new_misses = lateness.missed.saturating_sub(self.missed[index]);
            if new_misses > 0 {
                self.missed_now.push(index as u32 + 1);
            }
            self.missed[index] = lateness.missed;
            // The last tick's misses: the emulator's when that tick started
            // late, or when this one did (the world blocked on publishing
            // it, or was descheduled, during the last tick).
            if self.last_stalled || stalled {
                self.missed_in_stalls[index] += new_misses;
                self.stall_misses_unanswered[index] += new_misses;
            }
            // The frame carries running counts; the row, this tick's.
            let new_late = lateness.late.saturating_sub(self.late[index]);
            late += new_late;
            self.late[index] = lateness.late;
            let excused = new_late.min(self.stall_misses_unanswered[index]);
            self.stall_misses_unanswered[index] -= excused;
            self.late_in_stalls[index] += excused;
        }
        self.last_stalled = stalled;
        let row = TimingRow {
            tick: frame.tick,
            due_ms: frame.scheduled_ns.saturating_sub(origin) as f64 / 1e6,
            start_late_us,
            overrun: u8::from(frame.overrun),
            missed: self.missed_now.len() as u32,
            late,
            latency_mean_us: if count == 0 {
                0.0
            } else {
                sum as f64 / count as f64
            },
            latency_max_us: max,
            lost_wakeups: frame.lost_wakeups,
            stalled: u8::from(stalled),
        };
        (row, &self.missed_now)
    }

    /// When the run was held by steering.
    pub fn set_paused(&mut self, pauses: &[(u64, u64)]) {
        self.pauses = pauses.to_vec();
    }

    /// The run's timing, from the last frame observed.
    pub fn finish(self, last: &Frame) -> Timing {
        let realtime = self.mode == ClockMode::Realtime;
        // A pause is not the run's time (one before the clock started, at
        // tick 0, is outside it already).
        let achieved_time_scale = match (self.first, self.last) {
            (Some((t0, ns0)), Some((t1, ns1))) if t1 > t0 => {
                let paused: u64 = self
                    .pauses
                    .iter()
                    .map(|&(a, b)| b.min(ns1).saturating_sub(a.max(ns0)))
                    .sum();
                let wall = ns1.saturating_sub(ns0 + paused);
                (wall > 0).then(|| (t1 - t0) as f64 * self.dt_s / (wall as f64 / 1e9))
            }
            _ => None,
        };
        let mut all = histogram();
        let mut robots = Vec::with_capacity(self.latencies.len());
        for (index, h) in self.latencies.iter().enumerate() {
            let _ = all.add(h);
            let lateness = last.lateness.get(index).copied().unwrap_or_default();
            let (missed_in_stalls, late_in_stalls) =
                (self.missed_in_stalls[index], self.late_in_stalls[index]);
            robots.push(RobotTiming {
                id: index as u32 + 1,
                latency_us: quantiles(h),
                late: lateness.late.saturating_sub(late_in_stalls),
                missed: lateness.missed.saturating_sub(missed_in_stalls),
                missed_during_stalls: missed_in_stalls,
                late_during_stalls: late_in_stalls,
            });
        }
        let hosts = self
            .machines
            .iter()
            .map(|(host, ids)| {
                let mut latency = histogram();
                for &id in ids {
                    let _ = latency.add(&self.latencies[id as usize - 1]);
                }
                let of = |id: &u32| &robots[*id as usize - 1];
                HostTiming {
                    host: host.clone(),
                    robots: ids.len() as u32,
                    latency_us: quantiles(&latency),
                    late: ids.iter().map(|id| u64::from(of(id).late)).sum(),
                    missed: ids.iter().map(|id| u64::from(of(id).missed)).sum(),
                }
            })
            .collect();
        Timing {
            hosts,
            mode: self.mode.as_str().into(),
            time_scale: realtime.then_some(self.time_scale),
            achieved_time_scale,
            tick_start_late_us: realtime.then(|| quantiles(&self.world_late)),
            overruns: self.overruns,
            realtime_priority: self.realtime_priority,
            command_latency_us: quantiles(&all),
            late: robots.iter().map(|r| u64::from(r.late)).sum(),
            missed: robots.iter().map(|r| u64::from(r.missed)).sum(),
            lost_wakeups: self.lost_wakeups,
            stalled_ticks: self.stalled_ticks,
            missed_during_stalls: robots
                .iter()
                .map(|r| u64::from(r.missed_during_stalls))
                .sum(),
            late_during_stalls: robots.iter().map(|r| u64::from(r.late_during_stalls)).sum(),
            paused_s: 0.0,
            pauses: 0,
            robots,
        }
    }
}

/// Each machine of a run with `[[host]]`s and its robots, home first
/// (none without hosts).
fn machines(scenario: &Scenario) -> Vec<(String, Vec<u32>)> {
    if scenario.host.is_empty() {
        return Vec::new();
    }
    let home = (1..=scenario.robots)
        .filter(|&id| scenario.host_of(id).is_none())
        .collect();
    std::iter::once(("home".to_string(), home))
        .chain(
            scenario
                .host
                .iter()
                .map(|h| (h.name.clone(), h.robot_ids())),
        )
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::Lateness;
    use swarm_protocol::Latency;

    fn frame(tick: u64, lateness: [(u32, u32); 2]) -> Frame {
        let mut f = Frame::new(2);
        f.tick = tick;
        f.scheduled_ns = tick * 1_000_000;
        f.published_ns = f.scheduled_ns + 30_000;
        f.lateness = lateness
            .iter()
            .map(|&(missed, late)| Lateness { missed, late })
            .collect();
        f.latency = vec![
            Latency {
                applied_us: 100,
                late_us: 0
            };
            2
        ];
        f
    }

    #[test]
    fn rows_count_this_ticks_misses_and_late_commands_and_the_summary_the_runs() {
        let scenario = Scenario {
            robots: 2,
            ..Scenario::default()
        };
        let mut scorer = TimingScorer::new(&scenario);
        let (row, missed) = scorer.observe(&frame(0, [(0, 0), (0, 0)]));
        assert_eq!((row.missed, row.late, missed.len()), (0, 0, 0));
        let (row, missed) = scorer.observe(&frame(1, [(1, 0), (0, 0)]));
        assert_eq!((row.missed, row.late, missed.to_vec()), (1, 0, vec![1]));
        let (row, _) = scorer.observe(&frame(2, [(2, 1), (0, 2)]));
        assert_eq!((row.missed, row.late), (1, 3));
        let last = frame(3, [(2, 1), (0, 2)]);
        let (row, _) = scorer.observe(&last);
        assert_eq!((row.missed, row.late, row.start_late_us), (0, 0, 30));
        let timing = scorer.finish(&last);
        assert_eq!((timing.missed, timing.late), (2, 3));
        assert_eq!(timing.robots[1].id, 2);
        assert_eq!(timing.robots[1].late, 2);
        assert_eq!(timing.stalled_ticks, 0, "lockstep never stalls");
    }

    /// A realtime frame due at tick·1 ms, cut off 0.9 ms later, published
    /// `late_us` after it was due.
    fn realtime_frame(tick: u64, late_us: u64, lateness: [(u32, u32); 2]) -> Frame {
        let mut f = frame(tick, lateness);
        f.commands_due_ns = f.scheduled_ns + 900_000;
        f.published_ns = f.scheduled_ns + late_us * 1000;
        f
    }

    #[test]
    fn misses_and_late_commands_of_stalled_ticks_are_the_emulators_not_the_robots() {
        let scenario = Scenario {
            robots: 2,
            clock: crate::scenario::Clock {
                mode: ClockMode::Realtime,
                ..Default::default()
            },
            ..Scenario::default()
        };
        let mut scorer = TimingScorer::new(&scenario);
        // Robot 1 misses tick 0 on its own; ticks 3 and 4 are published
        // after their cutoff (the emulator stalled): both robots miss them
        // and the tick before (whose publication the stall held up), and
        // answer them late; robot 2 then misses tick 5 on its own and
        // answers it late too.
        let frames = [
            realtime_frame(0, 30, [(0, 0), (0, 0)]),
            realtime_frame(1, 30, [(1, 0), (0, 0)]),
            realtime_frame(2, 30, [(1, 0), (0, 0)]),
            realtime_frame(3, 5_000, [(2, 0), (1, 0)]),
            realtime_frame(4, 4_000, [(3, 0), (2, 0)]),
            realtime_frame(5, 30, [(4, 1), (3, 1)]),
            realtime_frame(6, 30, [(4, 3), (4, 3)]),
            realtime_frame(7, 30, [(4, 3), (4, 4)]),
        ];
        let stalled: Vec<u8> = frames.iter().map(|f| scorer.observe(f).0.stalled).collect();
        assert_eq!(stalled, [0, 0, 0, 1, 1, 0, 0, 0]);
        let timing = scorer.finish(frames.last().unwrap());
        assert_eq!(timing.stalled_ticks, 2);
        let own = |r: &RobotTiming| (r.missed, r.late);
        let stalls = |r: &RobotTiming| (r.missed_during_stalls, r.late_during_stalls);
        assert_eq!(own(&timing.robots[0]), (1, 0), "its own miss of tick 0");
        assert_eq!(stalls(&timing.robots[0]), (3, 3));
        assert_eq!(own(&timing.robots[1]), (1, 1), "its own miss of tick 5");
        assert_eq!(stalls(&timing.robots[1]), (3, 3));
        assert_eq!((timing.missed, timing.late), (2, 1));
        assert_eq!(
            (timing.missed_during_stalls, timing.late_during_stalls),
            (6, 6)
        );
    }
}

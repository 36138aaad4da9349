//! How a run kept time, followed frame by frame: the world's lateness
//! against its schedule, each robot's command latencies (HDR histograms,
//! not sorted vectors), late commands and missed ticks.

use hdrhistogram::Histogram;
use swarm_model::ClockMode;
use swarm_results::{Quantiles, RobotTiming, Timing, TimingRow};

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
            if lateness.missed > self.missed[index] {
                self.missed_now.push(index as u32 + 1);
            }
            self.missed[index] = lateness.missed;
            // The frame carries running counts; the row, this tick's.
            late += lateness.late.saturating_sub(self.late[index]);
            self.late[index] = lateness.late;
        }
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
        };
        (row, &self.missed_now)
    }

    /// The run's timing, from the last frame observed.
    pub fn finish(self, last: &Frame) -> Timing {
        let realtime = self.mode == ClockMode::Realtime;
        let achieved_time_scale = match (self.first, self.last) {
            (Some((t0, ns0)), Some((t1, ns1))) if ns1 > ns0 && t1 > t0 => {
                Some((t1 - t0) as f64 * self.dt_s / ((ns1 - ns0) as f64 / 1e9))
            }
            _ => None,
        };
        let mut all = histogram();
        let mut robots = Vec::with_capacity(self.latencies.len());
        for (index, h) in self.latencies.iter().enumerate() {
            let _ = all.add(h);
            let lateness = last.lateness.get(index).copied().unwrap_or_default();
            robots.push(RobotTiming {
                id: index as u32 + 1,
                latency_us: quantiles(h),
                late: lateness.late,
                missed: lateness.missed,
            });
        }
        Timing {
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
            robots,
        }
    }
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
    }
}

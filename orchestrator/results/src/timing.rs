//! How a run kept time: the summary's `timing` object and `timing.csv`, a
//! row per tick. Wall-clock figures, so they are never part of what a
//! lockstep run reproduces byte for byte.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ResultsError;
use crate::csv_io::{self, CsvRow, RowWriter};

/// The median, the 99th percentile and the largest of a set of times (µs).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Quantiles {
    pub p50: u64,
    pub p99: u64,
    pub max: u64,
    /// How many times it summarises.
    pub count: u64,
}

/// One robot's timing over a run.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct RobotTiming {
    pub id: u32,
    /// From its detections published to its command received by the
    /// radar, late commands included.
    pub latency_us: Quantiles,
    /// Commands that arrived after their tick had been applied (those of
    /// stalled ticks not counted).
    pub late: u32,
    /// Ticks whose command missed the cutoff (the late policy applied),
    /// stalled ticks not counted.
    pub missed: u32,
    /// Realtime: ticks missed because the emulator stalled (see
    /// [`Timing::stalled_ticks`]), not counted in `missed`.
    #[serde(default)]
    pub missed_during_stalls: u32,
    /// Late commands of ticks missed in stalls, not counted in `late`.
    #[serde(default)]
    pub late_during_stalls: u32,
}

/// The timing of the robots on one machine of a run with `[[host]]`s.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct HostTiming {
    /// The host's name; `home` for the robots no host runs.
    pub host: String,
    pub robots: u32,
    /// Their commands' latencies together (the network's included).
    pub latency_us: Quantiles,
    pub late: u64,
    pub missed: u64,
}

/// A run's timing (`summary.json`'s `timing`).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// "lockstep" or "realtime".
    pub mode: String,
    /// Realtime: the time scale asked for (simulated s per wall s).
    pub time_scale: Option<f64>,
    /// Simulated time over the wall time between the first and the last
    /// frame (realtime: from tick 1, when the clock starts).
    pub achieved_time_scale: Option<f64>,
    /// Realtime: how late the world published each tick after it was due
    /// (tick 0, the warm-up, is not on the clock).
    pub tick_start_late_us: Option<Quantiles>,
    /// Realtime: ticks the world itself was not ready for when they were due.
    pub overruns: u64,
    /// Realtime: the world ran under SCHED_FIFO.
    pub realtime_priority: bool,
    /// Every robot's command latencies together.
    pub command_latency_us: Quantiles,
    pub late: u64,
    pub missed: u64,
    /// Commands and frames that reached the radar without waking it: found
    /// only when its wait ran out (up to 50 ms later; in realtime, at the
    /// tick's cutoff).
    pub lost_wakeups: u64,
    /// Realtime: ticks the emulator itself published after their commands'
    /// cutoff (the orchestrator or the world was stopped or descheduled):
    /// no robot could answer them in time, so their misses and late
    /// commands are counted here and not in `missed` and `late`.
    #[serde(default)]
    pub stalled_ticks: u64,
    #[serde(default)]
    pub missed_during_stalls: u64,
    #[serde(default)]
    pub late_during_stalls: u64,
    /// Time the run was paused by steering (realtime: its schedule was
    /// shifted by it, so no tick was due, late or missed in it), and how
    /// many pauses; absent when never paused.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub paused_s: f64,
    #[serde(default, skip_serializing_if = "is_zero_u32")]
    pub pauses: u32,
    /// Each robot's, in id order.
    pub robots: Vec<RobotTiming>,
    /// A run with `[[host]]`s: the same by machine, home first.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hosts: Vec<HostTiming>,
}

/// One tick's timing, a row of `timing.csv`.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TimingRow {
    pub tick: u64,
    /// When the tick was due, since tick 0 was (ms).
    pub due_ms: f64,
    /// How late the world published it after it was due (µs).
    pub start_late_us: u64,
    /// 1: the world was not ready when the tick was due.
    pub overrun: u8,
    /// Robots whose command missed the last tick's cutoff.
    pub missed: u32,
    /// Late commands the radar received during the last tick.
    pub late: u32,
    /// The commands applied at the last step: mean and largest latency (µs).
    pub latency_mean_us: f64,
    pub latency_max_us: u32,
    /// Lost wake-ups so far in the run (a running count).
    pub lost_wakeups: u32,
    /// 1: the emulator published this tick after its commands' cutoff
    /// (its misses, in the next row, and this row's are the emulator's).
    #[serde(default)]
    pub stalled: u8,
}

impl CsvRow for TimingRow {
    const HEADER: &'static [&'static str] = &[
        "tick",
        "due_ms",
        "start_late_us",
        "overrun",
        "missed",
        "late",
        "latency_mean_us",
        "latency_max_us",
        "lost_wakeups",
        "stalled",
    ];
}

/// Writes timing rows as ticks arrive.
pub type TimingWriter<W> = RowWriter<TimingRow, W>;

/// Reads a timing file.
pub fn read(path: &Path) -> Result<Vec<TimingRow>, ResultsError> {
    csv_io::read_rows(path)
}

fn is_zero(v: &f64) -> bool {
    *v == 0.0
}

fn is_zero_u32(v: &u32) -> bool {
    *v == 0
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_written_and_read_back() {
        let rows = [
            TimingRow {
                tick: 0,
                ..TimingRow::default()
            },
            TimingRow {
                tick: 1,
                due_ms: 100.0,
                start_late_us: 42,
                overrun: 1,
                missed: 2,
                late: 1,
                latency_mean_us: 12.5,
                latency_max_us: 30,
                lost_wakeups: 0,
                stalled: 1,
            },
        ];
        let mut w = TimingWriter::new(Path::new("t.csv"), Vec::new()).unwrap();
        for row in &rows {
            w.write(row).unwrap();
        }
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert!(text.starts_with(
            "tick,due_ms,start_late_us,overrun,missed,late,latency_mean_us,latency_max_us,lost_wakeups,stalled\n"
        ));
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("timing.csv");
        std::fs::write(&path, &text).unwrap();
        assert_eq!(read(&path).unwrap(), rows);
    }
}

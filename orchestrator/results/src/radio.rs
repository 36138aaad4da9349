//! `radio.csv` (a run with `[radio]` only): the radio graph's components
//! among the live robots at every tick (the links that could carry a
//! message that tick, MODEL.md "The radio") beside what the medium did,
//! and the summary's `radio`: the same split, recovery and resilience
//! scores as the sensing graph's (the summary's top-level ones), computed
//! over the radio graph, and the messages counted per robot.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::csv_io::{self, CsvRow, RowWriter};
use crate::{ResultsError, Split};

/// One tick of the radio.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RadioRow {
    pub tick: u64,
    pub alive: u32,
    /// Directed links i → j that could carry a message at this tick.
    pub links: u32,
    pub weak_components: u32,
    pub strong_components: u32,
    /// The largest weak component's share of the live robots.
    pub largest_share: f64,
    /// Robots whose radio is off (jammed or blacked out) while alive.
    pub silenced: u32,
    /// Messages sent at this tick (heard from the next tick on).
    pub sent: u32,
    /// Messages heard at this tick, all receivers together.
    pub heard: u32,
    /// Messages lost to the loss draws at this tick.
    pub lost: u32,
    /// Messages the medium refused at this tick (too long, beyond one).
    pub refused: u32,
    /// Realtime: messages that came after their tick's cutoff.
    pub late: u32,
}

impl CsvRow for RadioRow {
    const HEADER: &'static [&'static str] = &[
        "tick",
        "alive",
        "links",
        "weak_components",
        "strong_components",
        "largest_share",
        "silenced",
        "sent",
        "heard",
        "lost",
        "refused",
        "late",
    ];
}

/// Writes radio rows as ticks arrive.
pub type RadioWriter<W> = RowWriter<RadioRow, W>;

/// Reads a radio timeline; ticks must increase.
pub fn read(path: &Path) -> Result<Vec<RadioRow>, ResultsError> {
    csv_io::read_rows_in_order(path, |r: &RadioRow| r.tick, true, "ticks must increase")
}

/// One robot's messages over a run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct RadioCounts {
    pub sent: u64,
    pub heard: u64,
    pub lost: u64,
    pub refused: u64,
    pub late: u64,
}

impl RadioCounts {
    pub fn add(&mut self, other: &Self) {
        self.sent += other.sent;
        self.heard += other.heard;
        self.lost += other.lost;
        self.refused += other.refused;
        self.late += other.late;
    }
}

/// The summary's `radio`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RadioSummary {
    /// Over the radio graph, as the top-level `split`, `recovered`,
    /// `time_to_recover_s` and `splits` are over the sensing graph.
    pub split: bool,
    pub recovered: bool,
    pub time_to_recover_s: Option<f64>,
    pub splits: Vec<Split>,
    /// As `resilience`'s, over the radio graph.
    pub largest_share_min: f64,
    pub largest_share_mean: f64,
    pub time_split_s: f64,
    /// Every robot's together.
    pub messages: RadioCounts,
    /// By robot id; a robot that never sent, heard or lost a message is
    /// left out.
    pub by_robot: BTreeMap<String, RadioCounts>,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_written_and_read_back() {
        let dir = std::env::temp_dir().join(format!("radio-rows-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("radio.csv");
        let rows = [0, 1].map(|tick| RadioRow {
            tick,
            alive: 5,
            links: 8,
            weak_components: 1 + tick as u32,
            strong_components: 2,
            largest_share: 0.6,
            silenced: 1,
            sent: 4,
            heard: 7,
            lost: 1,
            refused: 0,
            late: 0,
        });
        let mut writer = RadioWriter::new(&path, std::fs::File::create(&path).unwrap()).unwrap();
        for row in &rows {
            writer.write(row).unwrap();
        }
        drop(writer.into_inner().unwrap());
        assert_eq!(read(&path).unwrap(), rows);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}

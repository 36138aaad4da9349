//! `agent_values.csv`: what agents logged of their own (`context.log(name,
//! value)`), `tick,robot,name,value`, in the order (tick, robot, the order
//! the robot logged them), values written exactly (the shortest decimal
//! that reads back as the same number). Only the values the orchestrator
//! kept: what it dropped is counted in the summary ([`DroppedValues`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::csv_io::{self, CsvRow, RowWriter};
use crate::{AtomicFile, ResultsError, Summary, Tick, TickSink};

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AgentValueRow {
    /// The tick whose detections the agent was deciding on.
    pub tick: u64,
    pub robot: u32,
    pub name: String,
    pub value: f64,
}

impl CsvRow for AgentValueRow {
    const HEADER: &'static [&'static str] = &["tick", "robot", "name", "value"];
}

/// Writes agent-value rows as ticks arrive.
pub type AgentValuesWriter<W> = RowWriter<AgentValueRow, W>;

/// `agent_values.csv` alone, as a run's output (a campaign's
/// `--keep-agent-values`): in place when the run is finished, or never.
pub struct AgentValuesFile(AgentValuesWriter<AtomicFile>);

impl AgentValuesFile {
    pub fn create(path: &Path) -> Result<Self, ResultsError> {
        Ok(Self(AgentValuesWriter::new(
            path,
            AtomicFile::create(path)?,
        )?))
    }
}

impl TickSink for AgentValuesFile {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        tick.agent_values
            .iter()
            .try_for_each(|row| self.0.write(row))
    }

    fn finish(self: Box<Self>, _summary: &Summary) -> Result<(), ResultsError> {
        self.0.into_inner()?.commit()?;
        Ok(())
    }
}

/// One robot's values the orchestrator did not keep, by why.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct DroppedValues {
    /// NaN or infinite.
    pub nonfinite: u64,
    /// An empty name, one longer than 32 bytes, or one not UTF-8.
    pub bad_name: u64,
    /// A name given a second time in one tick (the first value is kept).
    pub repeated_name: u64,
    /// Beyond the 16 names a robot may use in a run, or the 16 values a
    /// tick carries.
    pub too_many_names: u64,
    /// For a tick already written (realtime: logged after the tick's
    /// cutoff, with a late command).
    pub late: u64,
    /// For a tick the run never reached.
    pub wrong_tick: u64,
}

impl DroppedValues {
    pub fn total(&self) -> u64 {
        self.nonfinite
            + self.bad_name
            + self.repeated_name
            + self.too_many_names
            + self.late
            + self.wrong_tick
    }
}

/// Reads an agent-values file; (tick, robot) must not go back.
pub fn read(path: &Path) -> Result<Vec<AgentValueRow>, ResultsError> {
    let key = |r: &AgentValueRow| (r.tick, r.robot);
    csv_io::read_rows_in_order(path, key, false, "rows must go by tick, then robot")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rows_are_written_quoted_where_needed_and_read_back_exactly() {
        let row = |tick, robot, name: &str, value| AgentValueRow {
            tick,
            robot,
            name: name.into(),
            value,
        };
        let rows = [
            row(0, 2, "estimate", 0.1 + 0.2),
            row(0, 2, "mode, \"b\"", 3.0),
            row(0, 5, "é", -1e-300),
            row(1, 2, "estimate", 1e21),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("agent_values.csv");
        let mut w = AgentValuesWriter::new(&path, Vec::new()).unwrap();
        for r in &rows {
            w.write(r).unwrap();
        }
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text.lines().take(3).collect::<Vec<_>>(),
            [
                "tick,robot,name,value",
                "0,2,estimate,0.30000000000000004",
                "0,2,\"mode, \"\"b\"\"\",3.0"
            ]
        );
        std::fs::write(&path, &text).unwrap();
        assert_eq!(read(&path).unwrap(), rows);
        std::fs::write(&path, "tick,robot,name,value\n1,1,a,1\n0,1,a,1\n").unwrap();
        assert!(read(&path).unwrap_err().to_string().contains("by tick"));
    }
}

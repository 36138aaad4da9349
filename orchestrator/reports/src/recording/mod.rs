//! MCAP recordings of a finished run, for Foxglove and for replay.
//!
//! A recording holds the run's frames twice: as Foxglove scenes (`/robots`,
//! `/links`, the SDK's protobuf `foxglove.SceneUpdate`), which its 3D panel
//! draws without a plugin, and as the exact data (`/state`, CDR with its
//! IDL schema), from which [`read`] rebuilds the trajectory bit for bit.
//! `/events` (`foxglove.Log`) logs the deaths and the end. A run with
//! `[radio]` adds `/radio` (radio.csv's rows, JSON) and `/radio/links`
//! (the radio graph, a `foxglove.SceneUpdate` of its own, amber beside
//! the sensing links' green); a run without has neither. The scenario and
//! the summary ride along as metadata. Every time in the file is `tick·dt`,
//! never wall time, so the same run gives the same file. Written through
//! the Foxglove SDK, which also serves the same channels live.
//!
//! Written tick by tick as the run goes ([`Recorder`], a `TickSink`), from
//! the results schema alone: the recorder knows nothing of the processes.

use std::path::PathBuf;

use mcap::McapError;
use serde::{Deserialize, Serialize};

pub mod agent_values;
mod cdr;
mod read;
pub mod scene;
mod schemas;
pub mod state;
pub mod velocity;
mod write;

pub use read::read;
pub use write::{Recorder, RunInfo, SceneChannels};

pub const ROBOTS_TOPIC: &str = "/robots";
pub const LINKS_TOPIC: &str = "/links";
pub const STATE_TOPIC: &str = "/state";
pub const EVENTS_TOPIC: &str = "/events";
pub const TIMING_TOPIC: &str = "/timing";
/// The true graph's component counts per tick (as `connectivity.csv`).
pub const CONNECTIVITY_TOPIC: &str = "/connectivity";
/// The velocities of each step (as `velocity.csv`).
pub const VELOCITY_TOPIC: &str = "/velocity";
/// A task's metrics at every tick (only for a task other than the
/// rendezvous): `{"tick": k, "deviation_energy": ..., ...}`, as task.csv.
pub const TASK_TOPIC: &str = "/task";
/// The radio's row of every tick (`[radio]` only), as `radio.csv`: `{"tick":
/// k, "alive", "links", "weak_components", "strong_components",
/// "largest_share", "silenced", "sent", "heard", "lost", "refused",
/// "late"}`, at tick k's time. Tick k's row is complete (its messages
/// counted) only at the frame after it, so it is logged then, at k·dt.
pub const RADIO_TOPIC: &str = "/radio";
/// The radio graph (`[radio]` only): the links that could carry a message
/// at the tick, drawn as `/links` draws the sensing graph, in amber.
pub const RADIO_LINKS_TOPIC: &str = "/radio/links";

pub const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";
pub const LOG_SCHEMA: &str = "foxglove.Log";
const TIMING_SCHEMA: &str = "swarm.TickTiming";
const CONNECTIVITY_SCHEMA: &str = "swarm.Connectivity";
const TASK_SCHEMA: &str = "swarm.TaskMetrics";
const RADIO_SCHEMA: &str = "swarm.Radio";

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("cannot write recording {path}: {source}")]
    Write { path: PathBuf, source: McapError },
    #[error("cannot read recording {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a whole MCAP file (truncated, or not MCAP at all): {source}")]
    NotMcap { path: PathBuf, source: McapError },
    #[error("{path} has no MCAP summary section (truncated, or not written by swarm)")]
    NoSummary { path: PathBuf },
    #[error("{path} has no `{name}` metadata with a `json` entry (not a swarm recording)")]
    MissingMetadata { path: PathBuf, name: &'static str },
    #[error("{path}: bad {what}: {detail}")]
    Invalid {
        path: PathBuf,
        what: String,
        detail: String,
    },
}

/// A recording as [`read`] gives it back.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The scenario as written (JSON), for a replay to show or re-run.
    pub scenario_json: String,
    pub summary: swarm_results::Summary,
    /// From `/state`, in the file's order (ticks 0..=final).
    pub frames: Vec<RecordedFrame>,
    /// From `/connectivity`, as `connectivity.csv` has it (empty in files
    /// written before the topic).
    pub connectivity: Vec<swarm_results::ConnectivityRow>,
    /// From `/velocity`, as `velocity.csv` has it (empty in files written
    /// before the topic).
    pub velocities: Vec<swarm_results::VelocityRow>,
    /// From every `/agents/ID/values`, as `agent_values.csv` has it.
    pub agent_values: Vec<swarm_results::AgentValueRow>,
    /// From `/radio`, as `radio.csv` has it (empty without `[radio]`).
    pub radio: Vec<swarm_results::RadioRow>,
    /// (topic, schema name, message count), by channel id.
    pub channels: Vec<(String, String, u64)>,
}

/// One tick of ground truth; also the `/state` message itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedFrame {
    pub tick: u64,
    /// Every robot, dead ones too, by id.
    pub robots: Vec<RecordedRobot>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedRobot {
    pub id: u32,
    pub position_km: [f64; 3],
    pub range_km: f64,
    pub alive: bool,
}

impl RecordedFrame {
    /// The frame's rows of `trajectory.csv`.
    pub fn rows(&self) -> impl Iterator<Item = swarm_results::TrajectoryRow> + '_ {
        self.robots.iter().map(move |r| {
            let [x_km, y_km, z_km] = r.position_km;
            swarm_results::TrajectoryRow {
                tick: self.tick,
                robot: r.id,
                x_km,
                y_km,
                z_km,
                range_km: r.range_km,
                alive: r.alive,
            }
        })
    }
}

#[cfg(test)]
mod tests;

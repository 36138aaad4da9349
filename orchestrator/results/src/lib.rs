//! The results schema: everything a run or a campaign writes, as serde
//! types, with one way to write each file (atomically, [`atomic`]) and one
//! way to read it back. The engine writes these files, the reports (plots,
//! recordings) read them, and neither knows how the other works.
//!
//! | file | type | written by |
//! |---|---|---|
//! | `summary.json`, `--json` | [`Summary`] | `swarm run` |
//! | `trajectory.csv` | [`TrajectoryRow`] | `swarm run --out`, `swarm replay --trajectory` |
//! | `connectivity.csv` | [`ConnectivityRow`] | `swarm run --out` |
//! | `timing.csv` | [`TimingRow`] | `swarm run --out` |
//! | `velocity.csv` | [`VelocityRow`] | `swarm run --out`, `swarm replay --velocity` |
//! | `task.csv` | [`TaskWriter`]'s rows (a task other than the rendezvous) | `swarm run --out` |
//! | `radio.csv` | [`RadioRow`] (a run with `[radio]`) | `swarm run --out` |
//! | `agent_values.csv` | [`AgentValueRow`] | `swarm run --out`, `swarm replay --agent-values`, `swarm campaign --keep-agent-values` |
//! | `scenario.toml` | the engine's `Scenario`, as TOML | `swarm run --out` |
//! | `runs.jsonl` | [`RunRecord`] | `swarm campaign` |
//! | `table.csv` | [`CellRow`] | `swarm campaign` |

pub mod agent_values;
pub mod atomic;
pub mod campaign;
pub mod connectivity;
pub mod controllers;
pub mod radio;
pub mod run_folder;
pub mod shown;
pub mod summary;
pub mod task;
pub mod task_scores;
pub mod tick;
pub mod timing;
pub mod trajectory;
pub mod velocity;

mod csv_io;
mod error;

pub use agent_values::{AgentValueRow, AgentValuesFile, AgentValuesWriter, DroppedValues};
pub use atomic::{AtomicFile, check_outputs, commit_all, output_target, prepare_dir, write_atomic};
pub use campaign::{CellRow, Failures, Fault, MetricCell, RunOutcome, RunRecord};
pub use connectivity::{ConnectivityRow, ConnectivityWriter};
pub use controllers::{ControllerGroup, RanBy};
pub use csv_io::{CsvRow, RowWriter};
pub use error::ResultsError;
pub use radio::{RadioCounts, RadioRow, RadioSummary, RadioWriter};
pub use run_folder::RunFolder;
pub use summary::{DeathEvent, Intervention, JamEvent, Resilience, Split, Summary};
pub use swarm_model::Corrections;
pub use swarm_model::task::TaskSummary;
pub use task::{TaskTable, TaskWriter};
pub use task_scores::{SCORE_ERROR_KEY, TaskScores};
pub use tick::{Tick, TickSink};
pub use timing::{HostTiming, Quantiles, RobotTiming, Timing, TimingRow, TimingWriter};
pub use trajectory::{TrajectoryRow, TrajectoryWriter};
pub use velocity::{VelocityRow, VelocityWriter};

/// The files a run's `--out` folder holds.
pub const SUMMARY_FILE: &str = "summary.json";
pub const TRAJECTORY_FILE: &str = "trajectory.csv";
pub const CONNECTIVITY_FILE: &str = "connectivity.csv";
pub const TIMING_FILE: &str = "timing.csv";
pub const RADIO_FILE: &str = "radio.csv";
pub const SCENARIO_FILE: &str = "scenario.toml";
pub const VELOCITY_FILE: &str = "velocity.csv";
pub const AGENT_VALUES_FILE: &str = "agent_values.csv";
/// Only for a task other than the rendezvous.
pub const TASK_FILE: &str = "task.csv";
/// The files a campaign's folder holds.
pub const CAMPAIGN_FILE: &str = "campaign.toml";
pub const RUNS_FILE: &str = "runs.jsonl";
pub const TABLE_CSV_FILE: &str = "table.csv";
pub const TABLE_MD_FILE: &str = "table.md";

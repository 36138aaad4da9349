//! A run's MCAP recording, as `swarm run --record`, a campaign's recorded
//! cells and `swarm bench` make it, and what a recording or a live view
//! needs of the scenario. Its own module so that the commands and the
//! benchmark both use it without either importing the other.

use std::path::Path;

use swarm_campaign::Recorder;
use swarm_engine::scenario::Scenario;
use swarm_reports::recording::{self, RunInfo};
use swarm_results::{ResultsError, TickSink};

/// What a recording or a live view needs of the scenario.
pub fn run_info(scenario: &Scenario) -> RunInfo {
    RunInfo {
        scenario_json: serde_json::to_string_pretty(scenario).expect("a scenario serialises"),
        dt_s: scenario.dt_s,
        anchor: scenario.dynamics.anchor,
        jams: swarm_engine::wire::jams(scenario),
        task_metrics: match scenario.task().is_default() {
            true => &[],
            false => scenario.task().metric_names(),
        },
    }
}

/// A run's recording.
pub fn recorder_for(path: &Path, scenario: &Scenario) -> Result<Box<dyn TickSink>, ResultsError> {
    let recorder = recording::Recorder::create(path, run_info(scenario))
        .map_err(|e| ResultsError::bad_file(path, e.to_string()))?;
    Ok(Box::new(recorder))
}

/// The binary's recorder, for the campaign's recorded cells.
pub struct McapRecorder;

impl Recorder for McapRecorder {
    fn recorder(
        &self,
        path: &Path,
        scenario: &Scenario,
    ) -> Result<Box<dyn TickSink>, ResultsError> {
        recorder_for(path, scenario)
    }
}

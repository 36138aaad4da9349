//! A run's `--out DIR`: `scenario.toml` (the run's scenario, resolved)
//! written at the start, `trajectory.csv`, `connectivity.csv`,
//! `timing.csv`, `velocity.csv` and `agent_values.csv` as the ticks arrive,
//! `task.csv` too for a task other than the rendezvous, `summary.json`
//! when the run is finished (or interrupted), all put in place only then (a run that fails leaves none of them half written).

use std::path::{Path, PathBuf};

use std::io::Write;

use crate::{
    AGENT_VALUES_FILE, AgentValuesWriter, AtomicFile, CONNECTIVITY_FILE, ConnectivityWriter,
    RADIO_FILE, RadioWriter, ResultsError, SCENARIO_FILE, SUMMARY_FILE, Summary, TASK_FILE,
    TIMING_FILE, TRAJECTORY_FILE, TaskWriter, Tick, TickSink, TimingWriter, TrajectoryWriter,
    VELOCITY_FILE, VelocityWriter, commit_all,
};

/// The files a run folder holds when its run completed (and `task.csv`
/// for a task other than the rendezvous).
pub const RUN_FILES: [&str; 7] = [
    SCENARIO_FILE,
    TRAJECTORY_FILE,
    CONNECTIVITY_FILE,
    TIMING_FILE,
    VELOCITY_FILE,
    AGENT_VALUES_FILE,
    SUMMARY_FILE,
];

/// The scenario a run's interventions become (given its summary).
pub type Replay = Box<dyn Fn(&Summary) -> String>;

pub struct RunFolder {
    dir: PathBuf,
    scenario: AtomicFile,
    replay: Option<Replay>,
    trajectory: TrajectoryWriter<AtomicFile>,
    connectivity: ConnectivityWriter<AtomicFile>,
    timing: TimingWriter<AtomicFile>,
    velocity: VelocityWriter<AtomicFile>,
    agent_values: AgentValuesWriter<AtomicFile>,
    task: Option<TaskWriter<AtomicFile>>,
    radio: Option<RadioWriter<AtomicFile>>,
}

impl RunFolder {
    /// Starts the files of a run in `dir` (which must exist), its scenario
    /// file holding `scenario_toml`.
    pub fn create(dir: &Path, scenario_toml: &str) -> Result<Self, ResultsError> {
        let trajectory = dir.join(TRAJECTORY_FILE);
        let connectivity = dir.join(CONNECTIVITY_FILE);
        let timing = dir.join(TIMING_FILE);
        let velocity = dir.join(VELOCITY_FILE);
        let agent_values = dir.join(AGENT_VALUES_FILE);
        let scenario_path = dir.join(SCENARIO_FILE);
        let mut scenario = AtomicFile::create(&scenario_path)?;
        scenario
            .write_all(scenario_toml.as_bytes())
            .map_err(|e| ResultsError::write(&scenario_path, e))?;
        Ok(Self {
            scenario,
            replay: None,
            timing: TimingWriter::new(&timing, AtomicFile::create(&timing)?)?,
            dir: dir.to_path_buf(),
            trajectory: TrajectoryWriter::new(&trajectory, AtomicFile::create(&trajectory)?)?,
            connectivity: ConnectivityWriter::new(
                &connectivity,
                AtomicFile::create(&connectivity)?,
            )?,
            velocity: VelocityWriter::new(&velocity, AtomicFile::create(&velocity)?)?,
            agent_values: AgentValuesWriter::new(
                &agent_values,
                AtomicFile::create(&agent_values)?,
            )?,
            task: None,
            radio: None,
        })
    }

    /// Keeps `radio.csv` too (a run with `[radio]`).
    pub fn with_radio(mut self) -> Result<Self, ResultsError> {
        let path = self.dir.join(RADIO_FILE);
        self.radio = Some(RadioWriter::new(&path, AtomicFile::create(&path)?)?);
        Ok(self)
    }

    /// Keeps `task.csv` too, under the task's metric names.
    pub fn with_task(mut self, names: &[&str]) -> Result<Self, ResultsError> {
        let path = self.dir.join(TASK_FILE);
        self.task = Some(TaskWriter::new(&path, AtomicFile::create(&path)?, names)?);
        Ok(self)
    }
}

impl RunFolder {
    /// A run that was steered keeps, as its `scenario.toml`, the scenario
    /// `replay` gives from its summary (the interventions made entries).
    pub fn with_replay(mut self, replay: Replay) -> Self {
        self.replay = Some(replay);
        self
    }
}

impl TickSink for RunFolder {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        self.trajectory.write_tick(tick.tick, tick.bodies)?;
        self.connectivity.write(&tick.connectivity)?;
        self.timing.write(&tick.timing)?;
        for row in tick.velocities {
            self.velocity.write(row)?;
        }
        for row in tick.agent_values {
            self.agent_values.write(row)?;
        }
        if let Some(task) = &mut self.task {
            task.write(tick.tick, tick.task_metrics)?;
        }
        if let Some(radio) = &mut self.radio {
            for row in tick.radio {
                radio.write(row)?;
            }
        }
        Ok(())
    }

    /// Puts all seven files in place, or none (a full disk fails before
    /// any is renamed).
    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError> {
        let path = self.dir.join(SUMMARY_FILE);
        let mut summary_file = AtomicFile::create(&path)?;
        summary_file
            .write_all(summary.to_json_pretty().as_bytes())
            .map_err(|e| ResultsError::write(&path, e))?;
        let scenario = match &self.replay {
            Some(replay) if !summary.interventions.is_empty() => {
                let path = self.dir.join(SCENARIO_FILE);
                drop(self.scenario);
                let mut file = AtomicFile::create(&path)?;
                file.write_all(replay(summary).as_bytes())
                    .map_err(|e| ResultsError::write(&path, e))?;
                file
            }
            _ => self.scenario,
        };
        let mut files = vec![
            scenario,
            self.trajectory.into_inner()?,
            self.connectivity.into_inner()?,
            self.timing.into_inner()?,
            self.velocity.into_inner()?,
            self.agent_values.into_inner()?,
        ];
        if let Some(radio) = self.radio {
            files.push(radio.into_inner()?);
        }
        if let Some(task) = self.task {
            files.push(task.into_inner()?);
        }
        files.push(summary_file);
        commit_all(files)?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ConnectivityRow;
    use swarm_model::{Body, DVec3};

    #[test]
    fn the_files_appear_only_when_the_run_is_finished() {
        let dir = tempfile::tempdir().unwrap();
        let mut folder: Box<dyn TickSink> =
            Box::new(RunFolder::create(dir.path(), "robots = 1\n").unwrap());
        let bodies = [Body::new(DVec3::new(1.0, 2.0, 3.0), 5.0)];
        let tick = Tick {
            tick: 0,
            published_ns: 0,
            bodies: &bodies,
            adjacency: &[vec![]],
            connectivity: ConnectivityRow {
                tick: 0,
                alive: 1,
                weak_components: 1,
                strong_components: 1,
                largest_share: 1.0,
                jammed: 0,
            },
            deaths: &[],
            timing: crate::TimingRow::default(),
            missed: &[],
            interventions: &[],
            velocities: &[],
            agent_values: &[],
            task_metrics: &[],
            radio: &[],
            radio_links: None,
        };
        folder.tick(&tick).unwrap();
        assert!(!dir.path().join(TRAJECTORY_FILE).exists());
        folder.finish(&crate::summary::tests::example()).unwrap();
        let text = std::fs::read_to_string(dir.path().join(TRAJECTORY_FILE)).unwrap();
        assert_eq!(
            text,
            "tick,robot,x_km,y_km,z_km,range_km,alive\n0,1,1.000000000,2.000000000,3.000000000,5.000000000,1\n"
        );
        let rows = crate::connectivity::read(&dir.path().join(CONNECTIVITY_FILE)).unwrap();
        assert_eq!(rows.len(), 1);
        assert!(Summary::read(&dir.path().join(SUMMARY_FILE)).is_ok());
        let scenario = std::fs::read_to_string(dir.path().join(SCENARIO_FILE)).unwrap();
        assert_eq!(scenario, "robots = 1\n");
    }

    #[test]
    fn a_run_dropped_unfinished_leaves_its_folder_empty() {
        let dir = tempfile::tempdir().unwrap();
        drop(RunFolder::create(dir.path(), "robots = 1\n").unwrap());
        assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 0);
    }
}

//! `[task]` as a scenario holds it: the task itself (its `kind` and keys,
//! which every process gets in `SWARM_TASK`) and, for the orchestrator
//! alone, a score of the user's own (`score`, `score_timeout_s`).

use std::path::PathBuf;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize};
use swarm_model::task::Task;

use super::ScenarioError;
use super::error::ensure;

/// A score command's time limit when `score_timeout_s` is not given (s).
pub const DEFAULT_SCORE_TIMEOUT_S: f64 = 60.0;
/// The longest limit a scenario may give (s): an hour.
pub const MAX_SCORE_TIMEOUT_S: f64 = 3600.0;

/// `[task]`: the task, then the score command run on each finished run's
/// folder (`score_command`), if any. A `[task]` with only score keys is
/// the rendezvous's: a score of one's own needs no `kind`.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct TaskSection {
    /// `kind` and the task's own keys (an unknown one is refused by the
    /// task's own struct, naming it).
    #[serde(flatten)]
    pub task: Task,
    /// The program and its arguments; the run folder is appended. Empty:
    /// no score of one's own.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub score: Vec<String>,
    /// Wall time the score command may take (s); default
    /// [`DEFAULT_SCORE_TIMEOUT_S`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score_timeout_s: Option<f64>,
    /// The key `score_folder`: the folder to run the score command in
    /// instead of the scenario file's, relative to that one unless
    /// absolute. A run's `scenario.toml` gives it absolute.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub score_folder: Option<PathBuf>,
    /// The folder the score command runs in and finds a relative program
    /// or script from: `score_folder`, or the folder of the scenario file
    /// (without a file, the working directory). Not a key.
    #[serde(skip)]
    pub dir: PathBuf,
}

impl<'de> Deserialize<'de> for TaskSection {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        struct Keys {
            /// The task's: `kind` and its own keys.
            #[serde(flatten)]
            task: serde_json::Map<String, serde_json::Value>,
            #[serde(default)]
            score: Vec<String>,
            #[serde(default)]
            score_timeout_s: Option<f64>,
            #[serde(default)]
            score_folder: Option<PathBuf>,
        }
        let keys = Keys::deserialize(deserializer)?;
        let task = match keys.task.is_empty() {
            true => Task::default(),
            // Task keys without `kind` are refused as before, naming it.
            false => {
                Task::deserialize(serde_json::Value::Object(keys.task)).map_err(D::Error::custom)?
            }
        };
        Ok(Self {
            task,
            score: keys.score,
            score_timeout_s: keys.score_timeout_s,
            score_folder: keys.score_folder,
            dir: PathBuf::new(),
        })
    }
}

impl TaskSection {
    /// The paper's rendezvous with no score of its own: every scenario
    /// before tasks, written back without `[task]`.
    pub fn is_default(&self) -> bool {
        self.task.is_default()
            && self.score.is_empty()
            && self.score_timeout_s.is_none()
            && self.score_folder.is_none()
    }

    /// Sets [`dir`](Self::dir) from the folder of the file that names the
    /// score command (as [`super::Agent::dir`] is set).
    /// Without a score command there is nothing to run, and no folder.
    pub(super) fn set_dir(&mut self, file_dir: &std::path::Path) {
        if self.score.is_empty() {
            return;
        }
        self.dir = match &self.score_folder {
            Some(folder) => file_dir.join(folder),
            None => file_dir.to_path_buf(),
        };
    }

    /// The folder the score command runs in: [`dir`](Self::dir), or the
    /// working directory if it is empty.
    pub fn working_dir(&self) -> PathBuf {
        if self.dir.as_os_str().is_empty() {
            std::env::current_dir().unwrap_or_default()
        } else {
            self.dir.clone()
        }
    }

    /// The score command's limit.
    pub fn score_timeout(&self) -> std::time::Duration {
        std::time::Duration::from_secs_f64(self.score_timeout_s.unwrap_or(DEFAULT_SCORE_TIMEOUT_S))
    }

    /// Refuses a score command that cannot run and a limit out of bounds,
    /// naming the key (the task's own keys are the task's to check).
    pub(super) fn validate_score(&self) -> Result<(), ScenarioError> {
        if let Some(program) = self.score.first() {
            ensure(
                !program.trim().is_empty(),
                "task.score[0]",
                format!("{program:?}"),
                "the score command's program must be named",
            )?;
        }
        if let Some(limit) = self.score_timeout_s {
            ensure(
                limit.is_finite() && limit > 0.0 && limit <= MAX_SCORE_TIMEOUT_S,
                "task.score_timeout_s",
                limit,
                format!("must be in (0, {MAX_SCORE_TIMEOUT_S}] s"),
            )?;
            ensure(
                !self.score.is_empty(),
                "task.score_timeout_s",
                limit,
                "limits the score command, but task.score names none",
            )?;
        }
        if let Some(folder) = &self.score_folder {
            ensure(
                !self.score.is_empty(),
                "task.score_folder",
                folder.display(),
                "is where the score command runs, but task.score names none",
            )?;
        }
        Ok(())
    }
}

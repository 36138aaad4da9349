//! The run's task as every process of it gets it: the environment variable
//! `SWARM_TASK` (PROTOCOL.md "Environment"), `[task]` as one JSON object
//! with every key resolved (`{"kind":"flocking","spacing_km":5.0,...}`),
//! set at spawn for the processes' life, so a pool serves only runs of the
//! same task. Its meaning is the model's ([`swarm_model::task::Task`]).

use swarm_model::task::Task;

/// The environment variable the task comes in.
pub const TASK_VARIABLE: &str = "SWARM_TASK";

/// `SWARM_TASK` is not the JSON object of a task.
#[derive(Debug, thiserror::Error)]
#[error("{TASK_VARIABLE} is not a task's JSON object ({detail}): {text}")]
pub struct TaskEnvError {
    pub detail: String,
    /// What it held, cut to a line.
    pub text: String,
}

/// The task in `text` (`SWARM_TASK`'s value).
pub fn parse_task(text: &str) -> Result<Task, TaskEnvError> {
    serde_json::from_str(text).map_err(|e| TaskEnvError {
        detail: e.to_string(),
        text: text.chars().take(200).collect(),
    })
}

/// The task in `SWARM_TASK`; the rendezvous when it is unset (a process
/// started by hand, or by a `swarm` without tasks).
pub fn task_from_env() -> Result<Task, TaskEnvError> {
    match std::env::var(TASK_VARIABLE) {
        Ok(text) => parse_task(&text),
        Err(_) => Ok(Task::default()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::task::Flocking;

    #[test]
    fn a_task_round_trips_and_a_wrong_one_is_named() {
        let task = Task::Flocking(Flocking::default());
        let text = serde_json::to_string(&task).unwrap();
        assert_eq!(parse_task(&text).unwrap(), task);
        assert_eq!(
            parse_task(r#"{"kind":"rendezvous"}"#).unwrap(),
            Task::default()
        );
        let e = parse_task(r#"{"kind":"swarming"}"#)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("SWARM_TASK is not") && e.contains("swarming"),
            "{e}"
        );
        assert!(parse_task("[1]").is_err());
    }
}

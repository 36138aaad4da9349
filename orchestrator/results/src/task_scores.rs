//! The summary's `task`: a task's own scores (none for the rendezvous,
//! whose are the summary's fields) and, beside them in the same object,
//! what a score command of the user's own printed (`[task] score`), or why
//! it gave none (`score_error`). So `task.NAME` names either kind of score
//! (a campaign's `metrics`), and a summary without a score command is
//! written as before.

use std::collections::BTreeMap;

use serde::de::Error as _;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};
use swarm_model::task::TaskSummary;

/// The key of a score command's error in the summary's `task`.
pub const SCORE_ERROR_KEY: &str = "score_error";

#[derive(Debug, Clone, PartialEq, Default)]
pub struct TaskScores {
    /// The task's own (flocking's, dispersion's).
    pub builtin: Option<TaskSummary>,
    /// The score command's numbers, by the names it printed.
    pub own: BTreeMap<String, f64>,
    /// Why the score command gave no score: it failed, timed out or
    /// printed something else than a JSON object of finite numbers.
    pub score_error: Option<String>,
}

impl TaskScores {
    /// The names a score command may not print: the task's own scores'
    /// and [`SCORE_ERROR_KEY`].
    pub fn taken_names(&self) -> Vec<String> {
        let mut names: Vec<String> = self.builtin_object().keys().cloned().collect();
        names.push(SCORE_ERROR_KEY.to_owned());
        names
    }

    fn builtin_object(&self) -> Map<String, Value> {
        match self.builtin.as_ref().map(serde_json::to_value) {
            Some(Ok(Value::Object(object))) => object,
            _ => Map::new(),
        }
    }
}

impl Serialize for TaskScores {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut object = self.builtin_object();
        for (name, value) in &self.own {
            object.insert(name.clone(), Value::from(*value));
        }
        if let Some(error) = &self.score_error {
            object.insert(SCORE_ERROR_KEY.to_owned(), Value::from(error.as_str()));
        }
        object.serialize(serializer)
    }
}

impl<'de> Deserialize<'de> for TaskScores {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let mut object = Map::deserialize(deserializer)?;
        let score_error = match object.remove(SCORE_ERROR_KEY) {
            None => None,
            Some(Value::String(error)) => Some(error),
            Some(other) => {
                return Err(D::Error::custom(format!(
                    "task.{SCORE_ERROR_KEY} must be a string, not {other}"
                )));
            }
        };
        // A task's own scores carry its kind; the rest are the command's.
        let builtin = match object.contains_key("kind") {
            true => Some(
                TaskSummary::deserialize(Value::Object(object.clone()))
                    .map_err(D::Error::custom)?,
            ),
            false => None,
        };
        let mut scores = Self {
            builtin,
            own: BTreeMap::new(),
            score_error,
        };
        for name in scores.builtin_object().keys() {
            object.remove(name);
        }
        for (name, value) in object {
            let number = value
                .as_f64()
                .ok_or_else(|| D::Error::custom(format!("task.{name} = {value}: not a number")))?;
            scores.own.insert(name, number);
        }
        Ok(scores)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::task::{Outcome, rendezvous};

    fn outcome() -> Outcome {
        Outcome {
            success: true,
            time_to_success_s: Some(4.0),
            success_at_end: true,
            score: "diameter_km".into(),
            failure_s: None,
            score_before_failure: None,
            score_after_failure: None,
            time_to_success_after_failure_s: None,
        }
    }

    #[test]
    fn a_command_s_scores_sit_beside_the_task_s_own_and_read_back_apart() {
        let scores = TaskScores {
            builtin: Some(TaskSummary::Rendezvous(rendezvous::Summary {
                outcome: outcome(),
                diameter_km: 2.5,
            })),
            own: BTreeMap::from([("spread".to_owned(), 0.25), ("n".to_owned(), 3.0)]),
            score_error: None,
        };
        let json = serde_json::to_value(&scores).unwrap();
        assert_eq!(json["kind"], "rendezvous");
        assert_eq!(json["diameter_km"], 2.5);
        assert_eq!(json["spread"], 0.25);
        let back: TaskScores = serde_json::from_value(json).unwrap();
        assert_eq!(back, scores);
        assert!(back.taken_names().contains(&"diameter_km".to_owned()));
        assert!(!back.taken_names().contains(&"spread".to_owned()));
    }

    #[test]
    fn a_score_alone_or_its_error_alone_reads_back() {
        let own = TaskScores {
            own: BTreeMap::from([("x".to_owned(), -1.5e-300)]),
            ..TaskScores::default()
        };
        let text = serde_json::to_string(&own).unwrap();
        assert_eq!(text, r#"{"x":-1.5e-300}"#);
        assert_eq!(serde_json::from_str::<TaskScores>(&text).unwrap(), own);
        let failed = TaskScores {
            score_error: Some("the score command `./s` exited with exit status: 1".into()),
            ..TaskScores::default()
        };
        let text = serde_json::to_string(&failed).unwrap();
        assert_eq!(serde_json::from_str::<TaskScores>(&text).unwrap(), failed);
        let bad = serde_json::from_str::<TaskScores>(r#"{"x":"high"}"#).unwrap_err();
        assert!(bad.to_string().contains("task.x"), "{bad}");
    }
}

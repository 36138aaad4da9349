//! One line of `runs.jsonl`: a finished run, completed or not.
//!
//! A completed run's line holds every field of its `swarm run --json`
//! summary at the top level (its `seed` among them), plus `cell`,
//! `cell_index`, `run` and `status`; a failed run's line holds those, `seed`
//! and its `reason`.

use serde_json::{Map, Value};

use crate::score::Summary;

#[derive(Debug, Clone, PartialEq)]
pub struct RunRecord {
    /// The grid keys and their values for this run's cell.
    pub cell: Map<String, Value>,
    /// The cell's position in the campaign's list of cells.
    pub cell_index: usize,
    /// The run's index j within its cell, from 0.
    pub run: u32,
    /// The run's seed: the same for run j of every cell.
    pub seed: u64,
    /// The summary of a completed run, or why it could not complete.
    pub outcome: Result<Summary, String>,
}

impl RunRecord {
    pub fn completed(&self) -> Option<&Summary> {
        self.outcome.as_ref().ok()
    }

    /// The record as one line of JSON (no newline).
    pub fn to_json_line(&self) -> String {
        let mut map = match &self.outcome {
            Ok(summary) => match serde_json::to_value(summary) {
                Ok(Value::Object(m)) => m,
                _ => Map::new(),
            },
            Err(reason) => {
                let mut m = Map::new();
                m.insert("reason".into(), Value::String(reason.clone()));
                m
            }
        };
        let status = if self.outcome.is_ok() {
            "completed"
        } else {
            "failed"
        };
        map.insert("status".into(), status.into());
        map.insert("seed".into(), self.seed.into());
        map.insert("run".into(), self.run.into());
        map.insert("cell_index".into(), self.cell_index.into());
        map.insert("cell".into(), Value::Object(self.cell.clone()));
        serde_json::to_string(&map).expect("a record always serialises")
    }

    /// Reads a line written by [`to_json_line`](Self::to_json_line).
    pub fn from_json_line(line: &str) -> Result<Self, String> {
        let mut map: Map<String, Value> =
            serde_json::from_str(line).map_err(|e| format!("not a JSON object: {e}"))?;
        let field = |map: &Map<String, Value>, key: &str| {
            map.get(key)
                .cloned()
                .ok_or_else(|| format!("missing `{key}`"))
        };
        let cell = match map.remove("cell") {
            Some(Value::Object(m)) => m,
            _ => return Err("missing `cell`".into()),
        };
        let cell_index = field(&map, "cell_index")?
            .as_u64()
            .ok_or("`cell_index` is not a number")? as usize;
        let run = field(&map, "run")?
            .as_u64()
            .ok_or("`run` is not a number")? as u32;
        let seed = field(&map, "seed")?
            .as_u64()
            .ok_or("`seed` is not a number")?;
        let status = field(&map, "status")?;
        let outcome = match status.as_str() {
            Some("completed") => {
                for key in ["status", "run", "cell_index"] {
                    map.remove(key);
                }
                Ok(serde_json::from_value(Value::Object(map))
                    .map_err(|e| format!("bad summary: {e}"))?)
            }
            Some("failed") => Err(field(&map, "reason")?
                .as_str()
                .unwrap_or_default()
                .to_string()),
            _ => return Err(format!("unknown status {status}")),
        };
        Ok(Self {
            cell,
            cell_index,
            run,
            seed,
            outcome,
        })
    }
}

//! The resolved campaign: what a campaign's folder records of it
//! (`campaign.toml`) and what its run records say of a cell.

use toml::{Table, Value};

use super::{Campaign, Cell};

impl Cell {
    /// The `cell` field of a run record: grid key → value.
    pub fn settings_json(&self) -> serde_json::Map<String, serde_json::Value> {
        self.settings
            .iter()
            .map(|(key, value)| (key.clone(), to_json(value)))
            .collect()
    }
}

impl Campaign {
    /// The resolved campaign as TOML: name, runs, seed, the base as an
    /// inline `[base]` (keys sorted), the grid and the paper rows, but not
    /// the file's path, so a moved file still resumes its folder. `load`
    /// reads it back to the same cells.
    pub fn resolved_toml(&self) -> String {
        let mut root = Table::new();
        root.insert("name".into(), Value::from(self.name.as_str()));
        root.insert("runs".into(), Value::from(i64::from(self.runs)));
        // Loaded seeds come from TOML, so they fit its signed integers.
        root.insert("seed".into(), Value::Integer(self.seed as i64));
        root.insert("base".into(), sorted(&Value::Table(self.base.clone())));

        if !self.labels.is_empty() {
            let labels: Table = self
                .labels
                .iter()
                .map(|(k, v)| {
                    (
                        k.clone(),
                        Value::Array(v.iter().map(|s| Value::from(s.as_str())).collect()),
                    )
                })
                .collect();
            root.insert("labels".into(), Value::Table(labels));
        }
        let paper: Vec<Value> = self
            .cells
            .iter()
            .filter_map(|cell| {
                let values = cell.paper?;
                let mut row = Table::new();
                let settings: Table = cell.settings.iter().cloned().collect();
                row.insert("cell".into(), Value::Table(settings));
                let fields = [
                    ("success", values.success),
                    ("rendezvous_time_s", values.rendezvous_time_s),
                    ("wall_s", values.wall_s),
                ];
                for (field, value) in fields {
                    if let Some(value) = value {
                        row.insert(field.into(), Value::Float(value));
                    }
                }
                Some(Value::Table(row))
            })
            .collect();
        if !paper.is_empty() {
            root.insert("paper".into(), Value::Array(paper));
        }
        if !self.metrics.is_empty() {
            let names = self.metrics.iter().map(|m| Value::from(m.as_str()));
            root.insert("metrics".into(), Value::Array(names.collect()));
        }
        let mut text = toml::to_string(&root).expect("a campaign always serialises");
        // The grid last, each axis one inline line in axis order: TOML
        // would move an axis of cases (a list of tables) after the others
        // as [[grid.key]] sections, and the cells' order with it.
        text.push_str("\n[grid]\n");
        for (key, values) in &self.axes {
            let key = Value::from(key.as_str());
            text.push_str(&format!("{key} = {}\n", Value::Array(values.clone())));
        }
        text
    }

    /// Cells × runs.
    pub fn total_runs(&self) -> usize {
        self.cells.len() * self.runs as usize
    }
}

/// The value with every table's keys sorted, so equal bases print alike
/// whatever order their file used.
fn sorted(value: &Value) -> Value {
    match value {
        Value::Table(table) => {
            let mut keys: Vec<&String> = table.keys().collect();
            keys.sort();
            Value::Table(
                keys.into_iter()
                    .map(|key| (key.clone(), sorted(&table[key])))
                    .collect(),
            )
        }
        Value::Array(items) => Value::Array(items.iter().map(sorted).collect()),
        other => other.clone(),
    }
}

/// A TOML value as JSON, for run records.
pub(super) fn to_json(value: &Value) -> serde_json::Value {
    use serde_json::Value as Json;
    match value {
        Value::String(s) => Json::String(s.clone()),
        Value::Integer(i) => Json::from(*i),
        Value::Float(f) => serde_json::Number::from_f64(*f).map_or(Json::Null, Json::Number),
        Value::Boolean(b) => Json::Bool(*b),
        Value::Datetime(d) => Json::String(d.to_string()),
        Value::Array(items) => Json::Array(items.iter().map(to_json).collect()),
        Value::Table(table) => Json::Object(
            table
                .iter()
                .map(|(key, value)| (key.clone(), to_json(value)))
                .collect(),
        ),
    }
}

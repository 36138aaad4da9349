//! The JSON Schemas of `/timing`, `/connectivity`, `/task` and `/radio`
//! (the scenes and logs use the Foxglove SDK's protobuf schemas, `/state`
//! its IDL). Foxglove derives its message-path datatypes from it, so every
//! field has a `type` and every array its `items`.

use serde_json::{Value, json};

use super::{CONNECTIVITY_SCHEMA, RADIO_SCHEMA, TASK_SCHEMA, TIMING_SCHEMA};

fn typed(name: &str) -> Value {
    json!({ "type": name })
}

/// An object whose fields are all required.
fn object(title: &str, fields: Vec<(&str, Value)>) -> Value {
    let required: Vec<&str> = fields.iter().map(|(name, _)| *name).collect();
    let properties: serde_json::Map<String, Value> = fields
        .into_iter()
        .map(|(n, v)| (n.to_string(), v))
        .collect();
    json!({ "title": title, "type": "object", "properties": properties, "required": required })
}

fn array(items: Value) -> Value {
    json!({ "type": "array", "items": items })
}

pub(super) fn tick_timing_schema() -> Value {
    let n = || typed("number");
    let i = || typed("integer");
    object(
        TIMING_SCHEMA,
        vec![
            ("tick", i()),
            ("due_ms", n()),
            ("start_late_us", i()),
            ("overrun", i()),
            ("missed", array(i())),
            ("late", i()),
            ("latency_mean_us", n()),
            ("latency_max_us", i()),
            ("lost_wakeups", i()),
        ],
    )
}

/// `/task`: the tick, then each of the task's metrics, a number.
pub(super) fn task_schema(names: &[&str]) -> Value {
    let fields = std::iter::once(("tick", typed("integer")))
        .chain(names.iter().map(|name| (*name, typed("number"))))
        .collect();
    object(TASK_SCHEMA, fields)
}

pub(super) fn connectivity_schema() -> Value {
    let i = || typed("integer");
    object(
        CONNECTIVITY_SCHEMA,
        vec![
            ("tick", i()),
            ("alive", i()),
            ("weak_components", i()),
            ("strong_components", i()),
            ("largest_share", typed("number")),
            ("jammed", i()),
        ],
    )
}

/// `/radio`: radio.csv's row, field for field.
pub(super) fn radio_schema() -> Value {
    let i = || typed("integer");
    object(
        RADIO_SCHEMA,
        vec![
            ("tick", i()),
            ("alive", i()),
            ("links", i()),
            ("weak_components", i()),
            ("strong_components", i()),
            ("largest_share", typed("number")),
            ("silenced", i()),
            ("sent", i()),
            ("heard", i()),
            ("lost", i()),
            ("refused", i()),
            ("late", i()),
        ],
    )
}

//! Foxglove's published JSON Schemas, cut down to the fields a recording
//! emits (the primitive arrays it leaves empty are declared with no
//! fields), and the schema of `/state`. Foxglove derives its message-path
//! datatypes from them, so every field has a `type` (or a `oneOf` of
//! numeric constants) and every array its `items`.

use serde_json::{Value, json};

use super::{LOG_SCHEMA, SCENE_SCHEMA, STATE_SCHEMA, TIMING_SCHEMA};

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

fn enumeration(title: &str, values: &[&str]) -> Value {
    let one_of: Vec<Value> = (0..)
        .zip(values)
        .map(|(value, name)| json!({ "title": name, "const": value }))
        .collect();
    json!({ "title": title, "oneOf": one_of })
}

fn time_schema(title: &str) -> Value {
    object(
        title,
        vec![("sec", typed("integer")), ("nsec", typed("integer"))],
    )
}

fn xyz_schema(title: &str) -> Value {
    let n = || typed("number");
    object(title, vec![("x", n()), ("y", n()), ("z", n())])
}

fn color_schema() -> Value {
    let n = || typed("number");
    object(
        "foxglove.Color",
        vec![("r", n()), ("g", n()), ("b", n()), ("a", n())],
    )
}

fn pose_schema() -> Value {
    let n = || typed("number");
    let orientation = object(
        "foxglove.Quaternion",
        vec![("x", n()), ("y", n()), ("z", n()), ("w", n())],
    );
    object(
        "foxglove.Pose",
        vec![
            ("position", xyz_schema("foxglove.Vector3")),
            ("orientation", orientation),
        ],
    )
}

pub(super) fn scene_update_schema() -> Value {
    let sphere = object(
        "foxglove.SpherePrimitive",
        vec![
            ("pose", pose_schema()),
            ("size", xyz_schema("foxglove.Vector3")),
            ("color", color_schema()),
        ],
    );
    let line = object(
        "foxglove.LinePrimitive",
        vec![
            (
                "type",
                enumeration(
                    "foxglove.LineType",
                    &["LINE_STRIP", "LINE_LOOP", "LINE_LIST"],
                ),
            ),
            ("pose", pose_schema()),
            ("thickness", typed("number")),
            ("scale_invariant", typed("boolean")),
            ("points", array(xyz_schema("foxglove.Point3"))),
            ("color", color_schema()),
            ("colors", array(color_schema())),
            ("indices", array(typed("integer"))),
        ],
    );
    let unused = |title: &str| array(object(title, vec![]));
    let key_value = object(
        "foxglove.KeyValuePair",
        vec![("key", typed("string")), ("value", typed("string"))],
    );
    let entity = object(
        "foxglove.SceneEntity",
        vec![
            ("timestamp", time_schema("time")),
            ("frame_id", typed("string")),
            ("id", typed("string")),
            ("lifetime", time_schema("duration")),
            ("frame_locked", typed("boolean")),
            ("metadata", array(key_value)),
            ("arrows", unused("foxglove.ArrowPrimitive")),
            ("cubes", unused("foxglove.CubePrimitive")),
            ("spheres", array(sphere)),
            ("cylinders", unused("foxglove.CylinderPrimitive")),
            ("lines", array(line)),
            ("triangles", unused("foxglove.TriangleListPrimitive")),
            ("texts", unused("foxglove.TextPrimitive")),
            ("models", unused("foxglove.ModelPrimitive")),
        ],
    );
    let deletion = object(
        "foxglove.SceneEntityDeletion",
        vec![
            ("timestamp", time_schema("time")),
            (
                "type",
                enumeration("foxglove.SceneEntityDeletionType", &["MATCHING_ID", "ALL"]),
            ),
            ("id", typed("string")),
        ],
    );
    object(
        SCENE_SCHEMA,
        vec![("deletions", array(deletion)), ("entities", array(entity))],
    )
}

pub(super) fn log_schema() -> Value {
    let level = enumeration(
        "foxglove.LogLevel",
        &["UNKNOWN", "DEBUG", "INFO", "WARNING", "ERROR", "FATAL"],
    );
    object(
        LOG_SCHEMA,
        vec![
            ("timestamp", time_schema("time")),
            ("level", level),
            ("message", typed("string")),
            ("name", typed("string")),
            ("file", typed("string")),
            ("line", typed("integer")),
        ],
    )
}

pub(super) fn robot_states_schema() -> Value {
    let robot = object(
        "swarm.RobotState",
        vec![
            ("id", typed("integer")),
            ("position_km", array(typed("number"))),
            ("range_km", typed("number")),
            ("alive", typed("boolean")),
        ],
    );
    object(
        STATE_SCHEMA,
        vec![("tick", typed("integer")), ("robots", array(robot))],
    )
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

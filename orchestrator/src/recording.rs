//! MCAP recordings of a finished run, for Foxglove and for replay.
//!
//! A recording holds the run's frames twice: as Foxglove scenes (`/robots`,
//! `/links`), which its 3D panel draws without a plugin, and as the exact
//! data (`/state`), from which [`read`] rebuilds the trajectory bit for bit.
//! `/events` logs the deaths and the end. The scenario and the summary ride
//! along as metadata. Every time in the file is `tick·dt`, never wall time,
//! so the same run gives the same file.
//!
//! Pure like `score.rs`: it works from the frames and the summary alone.

use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use mcap::McapError;
use mcap::records::{MessageHeader, Metadata};
use serde::{Deserialize, Serialize};
use serde_json::{Value, json};

use crate::scenario::Scenario;
use crate::score::{Frame, Summary};

pub const ROBOTS_TOPIC: &str = "/robots";
pub const LINKS_TOPIC: &str = "/links";
pub const STATE_TOPIC: &str = "/state";
pub const EVENTS_TOPIC: &str = "/events";

const SCENE_SCHEMA: &str = "foxglove.SceneUpdate";
const LOG_SCHEMA: &str = "foxglove.Log";
const STATE_SCHEMA: &str = "swarm.RobotStates";

/// The scene's frame of reference; scene units are km.
const FRAME_ID: &str = "world";
/// Large enough to see from across the workspace, small beside δ.
const ROBOT_DIAMETER_KM: f64 = 0.6;

#[derive(Debug, thiserror::Error)]
pub enum RecordingError {
    #[error("cannot write recording {path}: {source}")]
    Write { path: PathBuf, source: McapError },
    #[error("cannot read recording {path}: {source}")]
    Read {
        path: PathBuf,
        source: std::io::Error,
    },
    #[error("{path} is not a whole MCAP file (truncated, or not MCAP at all): {source}")]
    NotMcap { path: PathBuf, source: McapError },
    #[error("{path} has no MCAP summary section (truncated, or not written by swarm)")]
    NoSummary { path: PathBuf },
    #[error("{path} has no `{name}` metadata with a `json` entry (not a swarm recording)")]
    MissingMetadata { path: PathBuf, name: &'static str },
    #[error("{path}: bad {what}: {detail}")]
    Invalid {
        path: PathBuf,
        what: String,
        detail: String,
    },
}

/// A recording as [`read`] gives it back.
#[derive(Debug, Clone, PartialEq)]
pub struct Recording {
    /// The scenario as written (JSON), for a replay to show or re-run.
    pub scenario_json: String,
    pub summary: Summary,
    /// From `/state`, in the file's order (ticks 0..=final).
    pub frames: Vec<RecordedFrame>,
    /// (topic, schema name, message count), by channel id.
    pub channels: Vec<(String, String, u64)>,
}

/// One tick of ground truth; also the `/state` message itself.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedFrame {
    pub tick: u64,
    /// Every robot, dead ones too, by id.
    pub robots: Vec<RecordedRobot>,
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RecordedRobot {
    pub id: u32,
    pub position_km: [f64; 3],
    pub range_km: f64,
    pub alive: bool,
}

/// Writes the run to `path` (through a temporary name, so a reader never
/// sees half a file).
pub fn write(
    path: &Path,
    scenario: &Scenario,
    summary: &Summary,
    frames: &[Frame],
) -> Result<(), RecordingError> {
    let name = path.file_name().unwrap_or_default().to_string_lossy();
    let tmp = path.with_file_name(format!(".{name}.tmp"));
    let result = write_mcap(&tmp, scenario, summary, frames)
        .and_then(|()| std::fs::rename(&tmp, path).map_err(McapError::from));
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result.map_err(|source| RecordingError::Write {
        path: path.to_path_buf(),
        source,
    })
}

fn write_mcap(
    path: &Path,
    scenario: &Scenario,
    summary: &Summary,
    frames: &[Frame],
) -> mcap::McapResult<()> {
    // One compression thread: the same bytes on every machine, and no
    // competition with a campaign's runs.
    let mut out = mcap::WriteOptions::new()
        .compression_threads(0)
        .create(BufWriter::new(File::create(path)?))?;
    let schema = |s: Value| serde_json::to_vec_pretty(&s).expect("a JSON value serialises");
    let scene = out.add_schema(SCENE_SCHEMA, "jsonschema", &schema(scene_update_schema()))?;
    let log = out.add_schema(LOG_SCHEMA, "jsonschema", &schema(log_schema()))?;
    let state = out.add_schema(STATE_SCHEMA, "jsonschema", &schema(robot_states_schema()))?;
    let none = BTreeMap::new();
    let robots_channel = out.add_channel(scene, ROBOTS_TOPIC, "json", &none)?;
    let links_channel = out.add_channel(scene, LINKS_TOPIC, "json", &none)?;
    let state_channel = out.add_channel(state, STATE_TOPIC, "json", &none)?;
    let events_channel = out.add_channel(log, EVENTS_TOPIC, "json", &none)?;

    let scenario_json = serde_json::to_string_pretty(scenario).expect("a scenario serialises");
    out.write_metadata(&json_metadata("scenario", scenario_json))?;
    // The same text as summary.json, so a replay can write that file again.
    out.write_metadata(&json_metadata(
        "summary",
        crate::output::summary_json(summary),
    ))?;

    let log_time = |tick: u64| (tick as f64 * scenario.dt_s * 1e9).round() as u64;
    let mut events = 0;
    for (index, frame) in frames.iter().enumerate() {
        let ns = log_time(frame.tick);
        let stamp = time(ns);
        let sequence = index as u32;
        let scene_robots = robots_scene(frame, scenario.dynamics.anchor, &stamp);
        put(&mut out, robots_channel, sequence, ns, &scene_robots)?;
        put(
            &mut out,
            links_channel,
            sequence,
            ns,
            &links_scene(frame, &stamp),
        )?;
        put(&mut out, state_channel, sequence, ns, &recorded(frame))?;
        for death in summary.deaths.iter().filter(|d| d.tick == frame.tick) {
            let text = format!(
                "robot {} destroyed at tick {} ({}): {}",
                death.robot, death.tick, death.cause, death.how
            );
            put(
                &mut out,
                events_channel,
                events,
                ns,
                &log_entry(&stamp, 3, &text),
            )?;
            events += 1;
        }
    }
    if let Some(last) = frames.last() {
        let ns = log_time(last.tick);
        let text = end_message(summary);
        put(
            &mut out,
            events_channel,
            events,
            ns,
            &log_entry(&time(ns), 2, &text),
        )?;
    }
    out.finish()?;
    // Flushes the buffer, with its error if any.
    out.into_inner().into_inner().map_err(|e| e.into_error())?;
    Ok(())
}

fn put(
    out: &mut mcap::Writer<BufWriter<File>>,
    channel_id: u16,
    sequence: u32,
    log_time: u64,
    message: &impl Serialize,
) -> mcap::McapResult<()> {
    let data = serde_json::to_vec(message).expect("a message serialises");
    let header = MessageHeader {
        channel_id,
        sequence,
        log_time,
        publish_time: log_time,
    };
    out.write_to_known_channel(&header, &data)
}

fn json_metadata(name: &str, json: String) -> Metadata {
    Metadata {
        name: name.into(),
        metadata: BTreeMap::from([("json".to_string(), json)]),
    }
}

fn end_message(summary: &Summary) -> String {
    let outcome = match summary.rendezvous_time_s {
        Some(tr) if summary.success => format!("success, rendezvous at Tr = {tr} s"),
        _ => format!("failure, no rendezvous by T = {} s", summary.horizon_s),
    };
    format!(
        "run ended at tick {}: {outcome} ({} of {} robots alive)",
        summary.ticks, summary.alive, summary.robots
    )
}

fn recorded(frame: &Frame) -> RecordedFrame {
    RecordedFrame {
        tick: frame.tick,
        robots: frame
            .bodies
            .iter()
            .enumerate()
            .map(|(index, b)| RecordedRobot {
                id: index as u32 + 1,
                position_km: b.position_km,
                range_km: b.range_km,
                alive: b.is_alive(),
            })
            .collect(),
    }
}

// ---- Foxglove messages ----

/// A Foxglove `time` (or `duration`) from ns.
fn time(ns: u64) -> Value {
    json!({ "sec": ns / 1_000_000_000, "nsec": ns % 1_000_000_000 })
}

fn color(r: f64, g: f64, b: f64, a: f64) -> Value {
    json!({ "r": r, "g": g, "b": b, "a": a })
}

fn point([x, y, z]: [f64; 3]) -> Value {
    json!({ "x": x, "y": y, "z": z })
}

fn pose(position: [f64; 3]) -> Value {
    json!({ "position": point(position), "orientation": { "x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0 } })
}

fn sphere(center: [f64; 3], diameter: f64, color: Value) -> Value {
    json!({ "pose": pose(center), "size": point([diameter; 3]), "color": color })
}

/// A scene entity; a lifetime of zero keeps it until the next tick's entity
/// of the same id replaces it.
fn entity(id: &str, stamp: &Value, spheres: Vec<Value>, lines: Vec<Value>) -> Value {
    json!({
        "timestamp": stamp, "frame_id": FRAME_ID, "id": id,
        "lifetime": time(0), "frame_locked": false, "metadata": [],
        "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [],
        "lines": lines, "triangles": [], "texts": [], "models": [],
    })
}

/// The live robots (the anchor in orange) and their range shells.
fn robots_scene(frame: &Frame, anchor: u32, stamp: &Value) -> Value {
    let live = || {
        frame
            .bodies
            .iter()
            .enumerate()
            .filter(|(_, b)| b.is_alive())
    };
    let robots = live()
        .map(|(index, b)| {
            let c = if index as u32 + 1 == anchor {
                color(1.0, 0.55, 0.1, 1.0)
            } else {
                color(0.2, 0.6, 1.0, 1.0)
            };
            sphere(b.position_km, ROBOT_DIAMETER_KM, c)
        })
        .collect();
    let shells = live()
        .map(|(_, b)| sphere(b.position_km, 2.0 * b.range_km, color(0.2, 0.6, 1.0, 0.06)))
        .collect();
    json!({
        "deletions": [],
        "entities": [entity("robots", stamp, robots, vec![]), entity("ranges", stamp, shells, vec![])],
    })
}

/// One segment per directed edge i→j of the true graph, bright at the
/// observer i and faint at the robot it sees, so direction shows.
fn links_scene(frame: &Frame, stamp: &Value) -> Value {
    let (mut points, mut colors) = (Vec::new(), Vec::new());
    for (i, seen) in frame.adjacency().iter().enumerate() {
        for &j in seen {
            points.push(point(frame.bodies[i].position_km));
            points.push(point(frame.bodies[j].position_km));
            colors.push(color(0.3, 0.9, 0.4, 0.9));
            colors.push(color(0.3, 0.9, 0.4, 0.15));
        }
    }
    let line = json!({
        "type": 2, "pose": pose([0.0; 3]), "thickness": 2.0, "scale_invariant": true,
        "points": points, "color": color(0.3, 0.9, 0.4, 0.9), "colors": colors, "indices": [],
    });
    json!({ "deletions": [], "entities": [entity("links", stamp, vec![], vec![line])] })
}

/// A `foxglove.Log` entry; level 2 INFO, 3 WARNING.
fn log_entry(stamp: &Value, level: u32, message: &str) -> Value {
    json!({ "timestamp": stamp, "level": level, "message": message, "name": "swarm", "file": "", "line": 0 })
}

// ---- Schemas ----
//
// Foxglove's published JSON Schemas, cut down to the fields we emit (the
// primitive arrays we leave empty are declared with no fields). Foxglove
// derives its message-path datatypes from them, so every field has a `type`
// (or a `oneOf` of numeric constants) and every array its `items`.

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

fn scene_update_schema() -> Value {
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

fn log_schema() -> Value {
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

fn robot_states_schema() -> Value {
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

// ---- Reading ----

/// Reads a recording written by [`write`]; every error names the file.
pub fn read(path: &Path) -> Result<Recording, RecordingError> {
    let path_buf = || path.to_path_buf();
    let bytes = std::fs::read(path).map_err(|source| RecordingError::Read {
        path: path_buf(),
        source,
    })?;
    let not_mcap = |source| RecordingError::NotMcap {
        path: path_buf(),
        source,
    };
    let invalid = |what: String, detail: String| RecordingError::Invalid {
        path: path_buf(),
        what,
        detail,
    };
    // The summary section is at the end: reading it first refuses a
    // truncated file before any message is parsed.
    let index = mcap::Summary::read(&bytes)
        .map_err(not_mcap)?
        .ok_or_else(|| RecordingError::NoSummary { path: path_buf() })?;
    let metadata = |name: &'static str| {
        let missing = || RecordingError::MissingMetadata {
            path: path_buf(),
            name,
        };
        let entry = index
            .metadata_indexes
            .iter()
            .find(|m| m.name == name)
            .ok_or_else(missing)?;
        let mut record = mcap::read::metadata(&bytes, entry).map_err(not_mcap)?;
        record.metadata.remove("json").ok_or_else(missing)
    };
    let scenario_json = metadata("scenario")?;
    let summary = serde_json::from_str(&metadata("summary")?)
        .map_err(|e| invalid("`summary` metadata".into(), e.to_string()))?;

    let mut counts: BTreeMap<u16, u64> = BTreeMap::new();
    let mut frames = Vec::new();
    for message in mcap::MessageStream::new(&bytes).map_err(not_mcap)? {
        let message = message.map_err(not_mcap)?;
        *counts.entry(message.channel.id).or_default() += 1;
        if message.channel.topic == STATE_TOPIC {
            let frame = serde_json::from_slice(&message.data).map_err(|e| {
                let what = format!("{STATE_TOPIC} message {}", message.sequence);
                invalid(what, e.to_string())
            })?;
            frames.push(frame);
        }
    }
    if frames.is_empty() {
        return Err(invalid(
            format!("{STATE_TOPIC} topic"),
            "no messages".into(),
        ));
    }

    let mut channels: Vec<_> = index.channels.values().collect();
    channels.sort_by_key(|c| c.id);
    let channels = channels
        .into_iter()
        .map(|c| {
            let schema = c
                .schema
                .as_ref()
                .map_or_else(String::new, |s| s.name.clone());
            let count = counts.get(&c.id).copied().unwrap_or(0);
            (c.topic.clone(), schema, count)
        })
        .collect();
    Ok(Recording {
        scenario_json,
        summary,
        frames,
        channels,
    })
}

/// The trajectory CSV of `output::trajectory_csv`, byte for byte, from a
/// recording: the same format string over the same exact values.
pub fn trajectory_csv(recording: &Recording) -> String {
    let robots = recording.frames.first().map_or(0, |f| f.robots.len());
    let mut out = String::with_capacity(64 * robots * recording.frames.len() + 64);
    out.push_str("tick,robot,x_km,y_km,z_km,range_km,alive\n");
    for frame in &recording.frames {
        for r in &frame.robots {
            let [x, y, z] = r.position_km;
            let _ = writeln!(
                out,
                "{},{},{x:.9},{y:.9},{z:.9},{:.9},{}",
                frame.tick,
                r.id,
                r.range_km,
                u8::from(r.alive)
            );
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::DeathCause;
    use swarm_protocol::{BodyState, RunStatus};

    /// A file in the temp dir, removed when dropped (even if a test fails).
    struct TempFile(PathBuf);

    impl TempFile {
        fn new(name: &str) -> Self {
            let file = format!("swarm-recording-{}-{name}.mcap", std::process::id());
            Self(std::env::temp_dir().join(file))
        }
    }

    impl Drop for TempFile {
        fn drop(&mut self) {
            let _ = std::fs::remove_file(&self.0);
        }
    }

    fn body(position_km: [f64; 3], range_km: f64, alive: bool) -> BodyState {
        BodyState {
            position_km,
            range_km,
            alive: alive as u32,
            death_cause: if alive {
                0
            } else {
                DeathCause::Scheduled as u32
            },
            ..BodyState::default()
        }
    }

    /// 3 robots, ticks 0..=3 at dt = 0.5 s; robot 2 dies at tick 2; the
    /// others meet at tick 3. Positions have long decimal expansions, to
    /// test the exact round trip.
    fn run() -> (Scenario, Vec<Frame>, Summary) {
        let scenario = Scenario {
            robots: 3,
            dt_s: 0.5,
            ..Scenario::default()
        };
        let frames: Vec<Frame> = (0..4u64)
            .map(|tick| {
                let t = tick as f64;
                let s = 1.0 / (t + 3.0);
                let bodies = vec![
                    body([0.1 + 0.2, 1.0 / 3.0, -2.0 / 7.0], 5.0, true),
                    body([4.0 - t * s, 0.7 * t, 1e-7 * t], 5.0 + t / 3.0, tick < 2),
                    body([6.0 - t * 1.7, -0.3 * t * s, 2.0f64.sqrt()], 10.0, true),
                ];
                Frame {
                    tick,
                    published_ns: 1_000 * tick,
                    status: if tick == 3 {
                        RunStatus::Rendezvous
                    } else {
                        RunStatus::Running
                    },
                    no_cut_vertex: 0,
                    bodies,
                }
            })
            .collect();
        let summary = crate::score::summarize(&scenario, &frames, 0.0, 0.0, &BTreeMap::new());
        assert_eq!(summary.deaths.len(), 1, "the helper has one death");
        (scenario, frames, summary)
    }

    fn written(name: &str) -> (TempFile, Scenario, Vec<Frame>, Summary) {
        let (scenario, frames, summary) = run();
        let file = TempFile::new(name);
        write(&file.0, &scenario, &summary, &frames).unwrap();
        (file, scenario, frames, summary)
    }

    /// Every message on `topic`, read with the mcap crate directly.
    fn messages(bytes: &[u8], topic: &str) -> Vec<mcap::Message<'static>> {
        mcap::MessageStream::new(bytes)
            .unwrap()
            .map(Result::unwrap)
            .filter(|m| m.channel.topic == topic)
            .collect()
    }

    #[test]
    fn channels_schemas_and_counts_as_documented() {
        let (file, _, frames, summary) = written("channels");
        let bytes = std::fs::read(&file.0).unwrap();
        let index = mcap::Summary::read(&bytes).unwrap().unwrap();
        let mut channels: Vec<_> = index
            .channels
            .values()
            .map(|c| {
                let schema = c.schema.as_ref().unwrap();
                assert_eq!(c.message_encoding, "json");
                assert_eq!(schema.encoding, "jsonschema");
                let text: Value = serde_json::from_slice(&schema.data).unwrap();
                assert_eq!(text["title"], schema.name.as_str());
                (c.topic.as_str(), schema.name.as_str())
            })
            .collect();
        channels.sort();
        assert_eq!(
            channels,
            [
                ("/events", "foxglove.Log"),
                ("/links", "foxglove.SceneUpdate"),
                ("/robots", "foxglove.SceneUpdate"),
                ("/state", "swarm.RobotStates"),
            ]
        );
        for topic in [ROBOTS_TOPIC, LINKS_TOPIC, STATE_TOPIC] {
            let on_topic = messages(&bytes, topic);
            assert_eq!(on_topic.len(), frames.len(), "{topic}");
            // Times are tick·dt, dt = 0.5 s.
            let times: Vec<u64> = on_topic.iter().map(|m| m.log_time).collect();
            assert_eq!(times, [0, 500_000_000, 1_000_000_000, 1_500_000_000]);
        }
        let events = messages(&bytes, EVENTS_TOPIC);
        assert_eq!(events.len(), summary.deaths.len() + 1);
        let death: Value = serde_json::from_slice(&events[0].data).unwrap();
        assert_eq!(death["level"], 3);
        assert_eq!(death["name"], "swarm");
        let text = death["message"].as_str().unwrap();
        assert!(
            text.starts_with("robot 2 destroyed at tick 2 (scheduled): killed by"),
            "{text}"
        );
        assert_eq!(events[0].log_time, 1_000_000_000);
        let end: Value = serde_json::from_slice(&events[1].data).unwrap();
        assert_eq!(end["level"], 2);
        let text = end["message"].as_str().unwrap();
        assert!(
            text.contains("success") && text.contains("Tr = 1.5 s"),
            "{text}"
        );
    }

    #[test]
    fn state_round_trips_exactly() {
        let (file, scenario, frames, summary) = written("round-trip");
        let recording = read(&file.0).unwrap();
        assert_eq!(recording.frames.len(), frames.len());
        for (recorded, frame) in recording.frames.iter().zip(&frames) {
            assert_eq!(recorded.tick, frame.tick);
            for (r, b) in recorded.robots.iter().zip(&frame.bodies) {
                assert_eq!(r.position_km, b.position_km);
                assert_eq!(r.range_km, b.range_km);
                assert_eq!(r.alive, b.is_alive());
            }
        }
        assert_eq!(
            trajectory_csv(&recording),
            crate::output::trajectory_csv(&frames)
        );
        assert_eq!(recording.summary, summary);
        let back: Scenario = serde_json::from_str(&recording.scenario_json).unwrap();
        assert_eq!(back, scenario);
        let n = frames.len() as u64;
        let channels: Vec<(&str, &str, u64)> = recording
            .channels
            .iter()
            .map(|(t, s, c)| (t.as_str(), s.as_str(), *c))
            .collect();
        assert_eq!(
            channels,
            [
                ("/robots", "foxglove.SceneUpdate", n),
                ("/links", "foxglove.SceneUpdate", n),
                ("/state", "swarm.RobotStates", n),
                ("/events", "foxglove.Log", 2),
            ]
        );
    }

    #[test]
    fn summary_metadata_parses_back_equal() {
        let (file, _, _, summary) = written("metadata");
        let bytes = std::fs::read(&file.0).unwrap();
        let index = mcap::Summary::read(&bytes).unwrap().unwrap();
        let entry = index
            .metadata_indexes
            .iter()
            .find(|m| m.name == "summary")
            .unwrap();
        let record = mcap::read::metadata(&bytes, entry).unwrap();
        let back: Summary = serde_json::from_str(&record.metadata["json"]).unwrap();
        assert_eq!(back, summary);
    }

    #[test]
    fn scenes_draw_the_live_robots_and_the_true_graph() {
        let (file, _, frames, _) = written("scenes");
        let bytes = std::fs::read(&file.0).unwrap();
        let robots = messages(&bytes, ROBOTS_TOPIC);
        let links = messages(&bytes, LINKS_TOPIC);
        for ((scene, link), frame) in robots.iter().zip(&links).zip(&frames) {
            let live = frame.bodies.iter().filter(|b| b.is_alive()).count();
            let scene: Value = serde_json::from_slice(&scene.data).unwrap();
            assert_eq!(scene["entities"][0]["id"], "robots");
            assert_eq!(scene["entities"][0]["frame_id"], "world");
            assert_eq!(
                scene["entities"][0]["spheres"].as_array().unwrap().len(),
                live
            );
            assert_eq!(scene["entities"][1]["id"], "ranges");
            let shells = scene["entities"][1]["spheres"].as_array().unwrap();
            assert_eq!(shells.len(), live);
            // Robot 1 is alive throughout: its shell's diameter is 2·S_1.
            assert_eq!(shells[0]["size"]["x"], 2.0 * frame.bodies[0].range_km);

            let edges: usize = frame.adjacency().iter().map(Vec::len).sum();
            let link: Value = serde_json::from_slice(&link.data).unwrap();
            let line = &link["entities"][0]["lines"][0];
            assert_eq!(line["type"], 2, "LINE_LIST");
            assert_eq!(line["points"].as_array().unwrap().len(), 2 * edges);
            assert_eq!(line["colors"].as_array().unwrap().len(), 2 * edges);
        }
    }

    #[test]
    fn the_same_run_gives_the_same_bytes() {
        let (first, scenario, frames, summary) = written("same-1");
        let second = TempFile::new("same-2");
        write(&second.0, &scenario, &summary, &frames).unwrap();
        assert_eq!(
            std::fs::read(&first.0).unwrap(),
            std::fs::read(&second.0).unwrap()
        );
    }

    /// Foxglove's JSON Schema reader needs a `type` (or a `oneOf` of numeric
    /// constants) on every field, `properties` on every object and `items`
    /// on every array.
    fn check_schema(schema: &Value, at: &str) {
        if let Some(one_of) = schema.get("oneOf") {
            let all_numbers = one_of
                .as_array()
                .unwrap()
                .iter()
                .all(|v| v["const"].is_u64());
            assert!(all_numbers, "{at}: oneOf of numeric constants");
            return;
        }
        match schema["type"].as_str() {
            Some("object") => {
                for (name, field) in schema["properties"].as_object().unwrap() {
                    check_schema(field, &format!("{at}.{name}"));
                }
            }
            Some("array") => check_schema(&schema["items"], &format!("{at}[]")),
            Some("string" | "number" | "integer" | "boolean") => {}
            other => panic!("{at}: unsupported type {other:?}"),
        }
    }

    #[test]
    fn schemas_are_readable_by_foxglove() {
        check_schema(&scene_update_schema(), SCENE_SCHEMA);
        check_schema(&log_schema(), LOG_SCHEMA);
        check_schema(&robot_states_schema(), STATE_SCHEMA);
    }

    #[test]
    fn bad_files_are_refused_by_name() {
        let (good, _, _, _) = written("good");
        let bytes = std::fs::read(&good.0).unwrap();
        let missing = TempFile::new("missing");
        let empty = TempFile::new("empty");
        std::fs::write(&empty.0, b"").unwrap();
        let random = TempFile::new("random");
        // Fixed "random" bytes (an LCG), so a failure reproduces.
        let mut x = 12345u32;
        let noise: Vec<u8> = (0..4096)
            .map(|_| {
                x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
                (x >> 16) as u8
            })
            .collect();
        std::fs::write(&random.0, noise).unwrap();
        let truncated = TempFile::new("truncated");
        std::fs::write(&truncated.0, &bytes[..bytes.len() / 2]).unwrap();
        for file in [&missing, &empty, &random, &truncated] {
            let err = read(&file.0).expect_err("a bad file is refused");
            let text = err.to_string();
            assert!(text.contains(&file.0.display().to_string()), "{text}");
        }
        assert!(matches!(read(&missing.0), Err(RecordingError::Read { .. })));
        assert!(matches!(
            read(&truncated.0),
            Err(RecordingError::NotMcap { .. })
        ));
    }

    #[test]
    fn writing_into_a_missing_folder_names_the_file() {
        let (scenario, frames, summary) = run();
        let path = std::env::temp_dir().join("swarm-no-such-dir-for-recording/run.mcap");
        let err = write(&path, &scenario, &summary, &frames).unwrap_err();
        assert!(
            err.to_string().contains(&path.display().to_string()),
            "{err}"
        );
    }
}

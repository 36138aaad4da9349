//! Writing a recording tick by tick: a [`Recorder`] is one of a run's
//! outputs, fed each tick as the frame arrives, finished with the summary.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use mcap::McapError;
use mcap::records::{MessageHeader, Metadata};
use serde::Serialize;
use swarm_results::{AtomicFile, ResultsError, Summary, Tick, TickSink};

use super::scene::{links_scene, log_entry, robots_scene, time};
use super::schemas::{log_schema, robot_states_schema, scene_update_schema, tick_timing_schema};
use super::{
    EVENTS_TOPIC, LINKS_TOPIC, LOG_SCHEMA, ROBOTS_TOPIC, RecordedFrame, RecordedRobot,
    RecordingError, SCENE_SCHEMA, STATE_SCHEMA, STATE_TOPIC, TIMING_SCHEMA, TIMING_TOPIC,
};

/// What a recording needs to know of its run besides the ticks.
#[derive(Debug, Clone)]
pub struct RunInfo {
    /// The scenario as JSON, stored as the `scenario` metadata.
    pub scenario_json: String,
    /// dt: message times are tick·dt.
    pub dt_s: f64,
    /// The static robot's id (drawn apart), 0 for none.
    pub anchor: u32,
}

struct Channels {
    robots: u16,
    links: u16,
    state: u16,
    events: u16,
    timing: u16,
}

/// An MCAP recording being written (zstd, one compression thread: the same
/// bytes on every machine, and no competition with a campaign's runs). It
/// appears under its name only when the run is finished.
pub struct Recorder {
    path: PathBuf,
    out: mcap::Writer<AtomicFile>,
    channels: Channels,
    info: RunInfo,
    sequence: u32,
    events: u32,
    last_tick: u64,
}

fn write_err(path: &Path) -> impl Fn(McapError) -> RecordingError + '_ {
    move |source| RecordingError::Write {
        path: path.to_path_buf(),
        source,
    }
}

/// A recorder's error as one of the run's output errors.
fn output_err(e: RecordingError) -> ResultsError {
    match e {
        RecordingError::Write { path, source } => {
            ResultsError::write(path, std::io::Error::other(source))
        }
        other => ResultsError::bad_file("recording", other.to_string()),
    }
}

impl Recorder {
    /// Starts writing the recording of a run to `path`.
    pub fn create(path: &Path, info: RunInfo) -> Result<Self, RecordingError> {
        let err = write_err(path);
        let file = AtomicFile::create(path).map_err(|e| match e {
            ResultsError::Write { source, .. } => err(McapError::Io(source)),
            other => err(McapError::Io(std::io::Error::other(other.to_string()))),
        })?;
        let mut out = mcap::WriteOptions::new()
            .compression_threads(0)
            .create(file)
            .map_err(&err)?;
        let schema = |s: serde_json::Value| serde_json::to_vec_pretty(&s).expect("JSON serialises");
        let scene = out
            .add_schema(SCENE_SCHEMA, "jsonschema", &schema(scene_update_schema()))
            .map_err(&err)?;
        let log = out
            .add_schema(LOG_SCHEMA, "jsonschema", &schema(log_schema()))
            .map_err(&err)?;
        let state = out
            .add_schema(STATE_SCHEMA, "jsonschema", &schema(robot_states_schema()))
            .map_err(&err)?;
        let timing = out
            .add_schema(TIMING_SCHEMA, "jsonschema", &schema(tick_timing_schema()))
            .map_err(&err)?;
        let none = BTreeMap::new();
        let channels = Channels {
            robots: out
                .add_channel(scene, ROBOTS_TOPIC, "json", &none)
                .map_err(&err)?,
            links: out
                .add_channel(scene, LINKS_TOPIC, "json", &none)
                .map_err(&err)?,
            state: out
                .add_channel(state, STATE_TOPIC, "json", &none)
                .map_err(&err)?,
            events: out
                .add_channel(log, EVENTS_TOPIC, "json", &none)
                .map_err(&err)?,
            timing: out
                .add_channel(timing, TIMING_TOPIC, "json", &none)
                .map_err(&err)?,
        };
        Ok(Self {
            path: path.to_path_buf(),
            out,
            channels,
            info,
            sequence: 0,
            events: 0,
            last_tick: 0,
        })
    }

    fn log_time(&self, tick: u64) -> u64 {
        (tick as f64 * self.info.dt_s * 1e9).round() as u64
    }

    fn put(
        &mut self,
        channel_id: u16,
        sequence: u32,
        log_time: u64,
        message: &impl Serialize,
    ) -> Result<(), McapError> {
        let data = serde_json::to_vec(message).expect("a message serialises");
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time,
            publish_time: log_time,
        };
        self.out.write_to_known_channel(&header, &data)
    }

    fn write_tick(&mut self, tick: &Tick) -> Result<(), McapError> {
        let ns = self.log_time(tick.tick);
        let stamp = time(ns);
        let sequence = self.sequence;
        let scene = robots_scene(tick.bodies, self.info.anchor, tick.missed, &stamp);
        self.put(self.channels.robots, sequence, ns, &scene)?;
        let links = links_scene(tick.bodies, tick.adjacency, &stamp);
        self.put(self.channels.links, sequence, ns, &links)?;
        let state = RecordedFrame {
            tick: tick.tick,
            robots: (1..)
                .zip(tick.bodies)
                .map(|(id, b)| RecordedRobot {
                    id,
                    position_km: b.position.to_array(),
                    range_km: b.range_km,
                    alive: b.is_alive(),
                })
                .collect(),
        };
        self.put(self.channels.state, sequence, ns, &state)?;
        let t = tick.timing;
        let timing = serde_json::json!({
            "tick": t.tick, "due_ms": t.due_ms, "start_late_us": t.start_late_us,
            "overrun": t.overrun, "missed": tick.missed, "late": t.late,
            "latency_mean_us": t.latency_mean_us, "latency_max_us": t.latency_max_us,
            "lost_wakeups": t.lost_wakeups,
        });
        self.put(self.channels.timing, sequence, ns, &timing)?;
        for death in tick.deaths {
            let text = format!(
                "robot {} destroyed at tick {} ({}): {}",
                death.robot, death.tick, death.cause, death.how
            );
            let events = self.events;
            self.put(
                self.channels.events,
                events,
                ns,
                &log_entry(&stamp, 3, &text),
            )?;
            self.events += 1;
        }
        self.sequence += 1;
        self.last_tick = tick.tick;
        Ok(())
    }

    fn write_end(mut self, summary: &Summary) -> Result<AtomicFile, McapError> {
        let ns = self.log_time(self.last_tick);
        let events = self.events;
        self.put(
            self.channels.events,
            events,
            ns,
            &log_entry(&time(ns), 2, &end_message(summary)),
        )?;
        let scenario_json = std::mem::take(&mut self.info.scenario_json);
        self.out
            .write_metadata(&json_metadata("scenario", scenario_json))?;
        // The same text as summary.json, so a replay can write that file again.
        self.out
            .write_metadata(&json_metadata("summary", summary.to_json_pretty()))?;
        self.out.finish()?;
        Ok(self.out.into_inner())
    }
}

impl TickSink for Recorder {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        self.write_tick(tick)
            .map_err(|e| output_err(write_err(&self.path)(e)))
    }

    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError> {
        let path = self.path.clone();
        let file = self
            .write_end(summary)
            .map_err(|e| output_err(write_err(&path)(e)))?;
        file.commit()?;
        Ok(())
    }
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

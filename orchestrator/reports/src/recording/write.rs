//! Writing a recording tick by tick through the Foxglove SDK: a
//! [`Recorder`] is one of a run's outputs, fed each tick as the frame
//! arrives, finished with the summary. The same channels feed a live view
//! ([`SceneChannels`] on another sink).

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use foxglove::messages::{Log, SceneUpdate, log};
use foxglove::{
    Channel, Context, McapCompression, McapWriteOptions, McapWriterHandle, PartialMetadata,
    RawChannel, Schema,
};
use swarm_model::area::Jam;
use swarm_results::{AtomicFile, ResultsError, Summary, Tick, TickSink};

use super::scene::{links_scene, log_entry, radio_links_scene, robots_scene};
use super::schemas::{connectivity_schema, radio_schema, task_schema, tick_timing_schema};
use super::{
    CONNECTIVITY_SCHEMA, CONNECTIVITY_TOPIC, EVENTS_TOPIC, LINKS_TOPIC, RADIO_LINKS_TOPIC,
    RADIO_SCHEMA, RADIO_TOPIC, ROBOTS_TOPIC, RecordedFrame, RecordedRobot, RecordingError,
    STATE_TOPIC, TASK_SCHEMA, TASK_TOPIC, TIMING_SCHEMA, TIMING_TOPIC, VELOCITY_TOPIC,
    agent_values, state, velocity,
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
    /// The run's jams, drawn on `/robots` while active and logged on
    /// `/events` when they start and end.
    pub jams: Vec<Jam>,
    /// The task's metric names, for `/task`: none (no topic) for the
    /// rendezvous.
    pub task_metrics: &'static [&'static str],
}

/// A run's topics on one Foxglove context: what a recording writes and a
/// live view streams. Every message time is tick·dt, never wall time.
pub struct SceneChannels {
    robots: Channel<SceneUpdate>,
    links: Channel<SceneUpdate>,
    events: Channel<Log>,
    state: Arc<RawChannel>,
    timing: Arc<RawChannel>,
    connectivity: Arc<RawChannel>,
    velocity: Arc<RawChannel>,
    /// Each robot's `/agents/ID/values`, made at its first value.
    agents: BTreeMap<u32, Arc<RawChannel>>,
    /// `/task` and its metric names, for a task other than the rendezvous.
    task: Option<(Arc<RawChannel>, &'static [&'static str])>,
    /// `/radio` and `/radio/links`, made at the first tick with a radio
    /// (none in a run without `[radio]`).
    radio: Option<RadioChannels>,
    context: Arc<Context>,
    dt_s: f64,
    anchor: u32,
    jams: Vec<Jam>,
    last_ns: u64,
}

/// A radio run's topics.
struct RadioChannels {
    rows: Arc<RawChannel>,
    links: Channel<SceneUpdate>,
}

fn sdk_err(e: foxglove::FoxgloveError) -> String {
    e.to_string()
}

impl SceneChannels {
    pub fn new(ctx: &Arc<Context>, info: &RunInfo) -> Result<Self, String> {
        let state = ctx
            .channel_builder(STATE_TOPIC)
            .message_encoding(state::ENCODING)
            .schema(Schema::new(
                state::SCHEMA_NAME,
                state::SCHEMA_ENCODING,
                state::IDL.as_bytes().to_vec(),
            ))
            .build_raw()
            .map_err(sdk_err)?;
        let timing_schema =
            serde_json::to_vec_pretty(&tick_timing_schema()).expect("JSON serialises");
        let timing = ctx
            .channel_builder(TIMING_TOPIC)
            .message_encoding("json")
            .schema(Schema::new(TIMING_SCHEMA, "jsonschema", timing_schema))
            .build_raw()
            .map_err(sdk_err)?;
        let connectivity_schema =
            serde_json::to_vec_pretty(&connectivity_schema()).expect("JSON serialises");
        let connectivity = ctx
            .channel_builder(CONNECTIVITY_TOPIC)
            .message_encoding("json")
            .schema(Schema::new(
                CONNECTIVITY_SCHEMA,
                "jsonschema",
                connectivity_schema,
            ))
            .build_raw()
            .map_err(sdk_err)?;
        let velocity = ctx
            .channel_builder(VELOCITY_TOPIC)
            .message_encoding(state::ENCODING)
            .schema(Schema::new(
                velocity::SCHEMA_NAME,
                state::SCHEMA_ENCODING,
                velocity::IDL.as_bytes().to_vec(),
            ))
            .build_raw()
            .map_err(sdk_err)?;
        let task = match info.task_metrics {
            [] => None,
            names => {
                let schema =
                    serde_json::to_vec_pretty(&task_schema(names)).expect("JSON serialises");
                let channel = ctx
                    .channel_builder(TASK_TOPIC)
                    .message_encoding("json")
                    .schema(Schema::new(TASK_SCHEMA, "jsonschema", schema))
                    .build_raw()
                    .map_err(sdk_err)?;
                Some((channel, names))
            }
        };
        Ok(Self {
            connectivity,
            velocity,
            agents: BTreeMap::new(),
            task,
            radio: None,
            context: ctx.clone(),
            robots: ctx.channel_builder(ROBOTS_TOPIC).build(),
            links: ctx.channel_builder(LINKS_TOPIC).build(),
            state,
            events: ctx.channel_builder(EVENTS_TOPIC).build(),
            timing,
            dt_s: info.dt_s,
            anchor: info.anchor,
            jams: info.jams.clone(),
            last_ns: 0,
        })
    }

    fn log_time(&self, tick: u64) -> u64 {
        (tick as f64 * self.dt_s * 1e9).round() as u64
    }

    /// Logs one tick on every topic; fails only if a robot's values topic
    /// could not be made.
    pub fn log_tick(&mut self, tick: &Tick) -> Result<(), String> {
        let ns = self.log_time(tick.tick);
        self.last_ns = ns;
        let robots = robots_scene(
            tick.bodies,
            self.anchor,
            tick.missed,
            &self.jams,
            tick.tick,
            ns,
        );
        self.robots.log_with_time(&robots, ns);
        self.links
            .log_with_time(&links_scene(tick.bodies, tick.adjacency, ns), ns);
        if tick.radio_links.is_some() || !tick.radio.is_empty() {
            self.make_radio_channels()?;
        }
        if let (Some(radio), Some(graph)) = (&self.radio, tick.radio_links) {
            radio
                .links
                .log_with_time(&radio_links_scene(tick.bodies, graph, ns), ns);
        }
        let frame = RecordedFrame {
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
        self.state
            .log_with_meta(&state::encode(&frame), PartialMetadata::with_log_time(ns));
        let t = tick.timing;
        let timing = serde_json::json!({
            "tick": t.tick, "due_ms": t.due_ms, "start_late_us": t.start_late_us,
            "overrun": t.overrun, "missed": tick.missed, "late": t.late,
            "latency_mean_us": t.latency_mean_us, "latency_max_us": t.latency_max_us,
            "lost_wakeups": t.lost_wakeups,
        });
        self.timing.log_with_meta(
            &serde_json::to_vec(&timing).expect("JSON serialises"),
            PartialMetadata::with_log_time(ns),
        );
        let c = tick.connectivity;
        let connectivity = serde_json::json!({
            "tick": c.tick, "alive": c.alive,
            "weak_components": c.weak_components, "strong_components": c.strong_components,
            "largest_share": c.largest_share, "jammed": c.jammed,
        });
        self.connectivity.log_with_meta(
            &serde_json::to_vec(&connectivity).expect("JSON serialises"),
            PartialMetadata::with_log_time(ns),
        );
        if let Some((channel, names)) = &self.task {
            let mut metrics = serde_json::Map::new();
            metrics.insert("tick".into(), tick.tick.into());
            for (name, value) in names.iter().zip(tick.task_metrics) {
                metrics.insert((*name).into(), (*value).into());
            }
            channel.log_with_meta(
                &serde_json::to_vec(&metrics).expect("JSON serialises"),
                PartialMetadata::with_log_time(ns),
            );
        }
        if let Some(radio) = &self.radio {
            // Each row at its own tick's time: frame k brings tick k − 1's,
            // and the final frame its own too.
            for row in tick.radio {
                radio.rows.log_with_meta(
                    &serde_json::to_vec(row).expect("JSON serialises"),
                    PartialMetadata::with_log_time(self.log_time(row.tick)),
                );
            }
        }
        if let Some(step) = tick.velocities.first().map(|r| r.tick) {
            self.velocity.log_with_meta(
                &velocity::encode(step, tick.velocities),
                PartialMetadata::with_log_time(self.log_time(step)),
            );
        }
        for (at, robot, json) in agent_values::messages(tick.agent_values) {
            let time = PartialMetadata::with_log_time(self.log_time(at));
            self.agent_channel(robot)?.log_with_meta(&json, time);
        }
        for death in tick.deaths {
            let text = format!(
                "robot {} destroyed at tick {} ({}): {}",
                death.robot, death.tick, death.cause, death.how
            );
            self.events
                .log_with_time(&log_entry(ns, log::Level::Warning, &text), ns);
        }
        for i in tick.interventions {
            let text = format!("steered at tick {} by {}: {}", i.tick, i.by, i.what);
            self.events
                .log_with_time(&log_entry(ns, log::Level::Info, &text), ns);
        }
        for (index, jam) in self.jams.iter().enumerate() {
            let [x, y, z] = jam.sphere.center.to_array();
            let text = if tick.tick == jam.from_tick {
                let silenced = tick
                    .bodies
                    .iter()
                    .filter(|b| b.jammed && jam.sphere.holds(b.position))
                    .count();
                format!(
                    "jam {index} starts at tick {}: {} robots silenced within {} km of ({x}, {y}, {z}) until tick {}",
                    tick.tick, silenced, jam.sphere.radius_km, jam.until_tick
                )
            } else if tick.tick == jam.until_tick {
                format!("jam {index} ends at tick {}", tick.tick)
            } else {
                continue;
            };
            self.events
                .log_with_time(&log_entry(ns, log::Level::Warning, &text), ns);
        }
        Ok(())
    }

    /// Makes the radio's topics, the first time.
    fn make_radio_channels(&mut self) -> Result<(), String> {
        if self.radio.is_none() {
            let schema = serde_json::to_vec_pretty(&radio_schema()).expect("JSON serialises");
            let rows = self
                .context
                .channel_builder(RADIO_TOPIC)
                .message_encoding("json")
                .schema(Schema::new(RADIO_SCHEMA, "jsonschema", schema))
                .build_raw()
                .map_err(sdk_err)?;
            let links = self.context.channel_builder(RADIO_LINKS_TOPIC).build();
            self.radio = Some(RadioChannels { rows, links });
        }
        Ok(())
    }

    /// Robot `robot`'s values topic, made the first time.
    fn agent_channel(&mut self, robot: u32) -> Result<&Arc<RawChannel>, String> {
        if !self.agents.contains_key(&robot) {
            let schema =
                serde_json::to_vec_pretty(&agent_values::schema()).expect("JSON serialises");
            let channel = self
                .context
                .channel_builder(agent_values::topic(robot))
                .message_encoding("json")
                .schema(Schema::new(agent_values::SCHEMA_NAME, "jsonschema", schema))
                .build_raw()
                .map_err(sdk_err)?;
            self.agents.insert(robot, channel);
        }
        Ok(&self.agents[&robot])
    }

    /// Logs the run's end on `/events`.
    pub fn log_end(&self, summary: &Summary) {
        let ns = self.last_ns;
        self.events
            .log_with_time(&log_entry(ns, log::Level::Info, &end_message(summary)), ns);
    }
}

/// An MCAP recording being written (zstd, one compression thread: the same
/// bytes on every machine, and no competition with a campaign's runs). It
/// appears under its name only when the run is finished.
pub struct Recorder {
    path: PathBuf,
    // Dropped last: the channels and the writer are bound to it.
    channels: SceneChannels,
    mcap: McapWriterHandle<AtomicFile>,
    scenario_json: String,
    _context: Arc<Context>,
}

fn write_err(path: &Path, error: impl std::error::Error) -> RecordingError {
    RecordingError::Write {
        path: path.to_path_buf(),
        source: mcap::McapError::Io(std::io::Error::other(causes(&error))),
    }
}

/// An error with every cause under it, down to the system's word ("No
/// space left on device") that the writers' own messages wrap.
fn causes(error: &dyn std::error::Error) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        let more = cause.to_string();
        if !text.contains(&more) {
            text = format!("{text}: {more}");
        }
        source = cause.source();
    }
    text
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
        let file = AtomicFile::create(path).map_err(|e| match e {
            ResultsError::Write { source, .. } => write_err(path, source),
            other => write_err(path, other),
        })?;
        // A context of its own: nothing else logged in this process (another
        // run of a campaign, a live view) reaches this file.
        let context = Context::new();
        let options = McapWriteOptions::new()
            .compression(Some(McapCompression::Zstd))
            .compression_threads(0);
        let mcap = context
            .mcap_writer_with_options(options)
            .create(file)
            .map_err(|e| write_err(path, e))?;
        let channels = SceneChannels::new(&context, &info)
            .map_err(|e| write_err(path, std::io::Error::other(e)))?;
        Ok(Self {
            path: path.to_path_buf(),
            channels,
            mcap,
            scenario_json: info.scenario_json,
            _context: context,
        })
    }

    fn write_end(self, summary: &Summary) -> Result<AtomicFile, RecordingError> {
        let path = self.path.clone();
        let err = |e: foxglove::FoxgloveError| write_err(&path, e);
        self.channels.log_end(summary);
        self.mcap
            .write_metadata("scenario", json_metadata(self.scenario_json))
            .map_err(err)?;
        // The same text as summary.json, so a replay can write that file again.
        self.mcap
            .write_metadata("summary", json_metadata(summary.to_json_pretty()))
            .map_err(err)?;
        self.mcap.close().map_err(err)
    }
}

impl TickSink for Recorder {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        self.channels
            .log_tick(tick)
            .map_err(|e| output_err(write_err(&self.path, std::io::Error::other(e))))
    }

    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError> {
        let file = self.write_end(summary).map_err(output_err)?;
        file.commit()?;
        Ok(())
    }
}

fn json_metadata(json: String) -> BTreeMap<String, String> {
    BTreeMap::from([("json".to_string(), json)])
}

fn end_message(summary: &Summary) -> String {
    // "No rendezvous" only when a rendezvous was asked for.
    let task = summary.task_summary().map(|t| (t.kind(), t.outcome()));
    let outcome = match (task, summary.rendezvous_time_s) {
        (Some(_), _) if summary.interrupted => "interrupted".to_string(),
        (Some((kind, o)), _) => match o.time_to_success_s {
            Some(t) => format!("{kind}: success at t = {t} s"),
            None => format!("{kind}: no success by T = {} s", summary.horizon_s),
        },
        (None, _) if summary.interrupted => "interrupted, no rendezvous by then".to_string(),
        (None, Some(tr)) if summary.success => format!("success, rendezvous at Tr = {tr} s"),
        (None, _) => format!("failure, no rendezvous by T = {} s", summary.horizon_s),
    };
    format!(
        "run ended at tick {}: {outcome} ({} of {} robots alive)",
        summary.ticks, summary.alive, summary.robots
    )
}

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use foxglove::messages::{Log, SceneUpdate};
use prost::Message as _;
use swarm_model::{Body, Corrections, DVec3, DeathCause, graph};
use swarm_results::{
    AgentValueRow, ConnectivityRow, DeathEvent, RadioRow, Summary, Tick, TickSink, VelocityRow,
};

use super::*;

/// 3 robots, ticks 0..=3 at dt = 0.5 s; robot 2 dies at tick 2; the
/// others meet at tick 3. Positions have long decimal expansions, to test
/// the exact round trip.
fn ticks() -> Vec<Vec<Body>> {
    (0..4u64)
        .map(|tick| {
            let t = tick as f64;
            let s = 1.0 / (t + 3.0);
            let mut second = Body::new(DVec3::new(4.0 - t * s, 0.7 * t, 1e-7 * t), 5.0 + t / 3.0);
            if tick >= 2 {
                second.destroy(DeathCause::Scheduled);
            }
            vec![
                Body::new(DVec3::new(0.1 + 0.2, 1.0 / 3.0, -2.0 / 7.0), 5.0),
                second,
                Body::new(DVec3::new(6.0 - t * 1.7, -0.3 * t * s, 2.0f64.sqrt()), 10.0),
            ]
        })
        .collect()
}

/// The velocity rows each tick completes: of the tick before, for the
/// robots alive then (robot 2 moved into tick 2, where it is dead).
fn velocities(tick: u64) -> Vec<VelocityRow> {
    let Some(step) = tick.checked_sub(1) else {
        return Vec::new();
    };
    let robots: &[u32] = if step < 2 { &[1, 2, 3] } else { &[1, 3] };
    let t = step as f64;
    robots
        .iter()
        .map(|&r| VelocityRow::new(step, r, [0.1 * f64::from(r), -t / 3.0, 0.0]))
        .collect()
}

/// The agents' values each tick completes: robot 3 logs two values at
/// every step, robot 1 one at step 1.
fn agent_values(tick: u64) -> Vec<AgentValueRow> {
    let Some(step) = tick.checked_sub(1) else {
        return Vec::new();
    };
    let row = |robot, name: &str, value| AgentValueRow {
        tick: step,
        robot,
        name: name.into(),
        value,
    };
    let mut rows = Vec::new();
    if step == 1 {
        rows.push(row(1, "mode", 2.0));
    }
    rows.push(row(3, "estimate", 1.0 / (step as f64 + 3.0)));
    rows.push(row(3, "a \"quoted\" name", -0.0));
    rows
}

fn death() -> DeathEvent {
    DeathEvent {
        tick: 2,
        robot: 2,
        cause: "scheduled".into(),
        how: "killed by the orchestrator (SIGKILL)".into(),
    }
}

fn summary() -> Summary {
    Summary {
        success: true,
        interrupted: false,
        rendezvous_time_s: Some(1.5),
        ticks: 3,
        robots: 3,
        alive: 2,
        controller: "P".into(),
        controllers: Vec::new(),
        planar: false,
        seed: 1,
        wall_s: 0.0,
        startup_s: 0.0,
        horizon_s: 300.0,
        rendezvous_km: 3.0,
        anchor: 1,
        final_ranges_km: BTreeMap::from([
            ("1".into(), 5.0),
            ("2".into(), 5.0 + 2.0 / 3.0),
            ("3".into(), 10.0),
        ]),
        radar_energy: BTreeMap::new(),
        corrected_commands: Corrections::default(),
        corrected_commands_by_robot: BTreeMap::new(),
        dropped_agent_values: BTreeMap::new(),
        deaths: vec![death()],
        no_cut_vertex_ticks: vec![],
        split: false,
        recovered: false,
        time_to_recover_s: None,
        splits: vec![],
        resilience: Default::default(),
        jams: Vec::new(),
        timing: None,
        interventions: Vec::new(),
        task: None,
        radio: None,
    }
}

fn info() -> RunInfo {
    RunInfo {
        scenario_json: "{\"robots\": 3, \"dt_s\": 0.5}".into(),
        dt_s: 0.5,
        anchor: 1,
        jams: Vec::new(),
        task_metrics: &[],
    }
}

/// The radio graph at a tick: every live robot linked both ways to every
/// other live robot (denser than the true graph, which ranges limit).
fn radio_graph(bodies: &[Body]) -> Vec<Vec<usize>> {
    let live = |j: &usize| bodies[*j].is_alive();
    (0..bodies.len())
        .map(|i| match bodies[i].is_alive() {
            true => (0..bodies.len()).filter(live).filter(|&j| j != i).collect(),
            false => Vec::new(),
        })
        .collect()
}

/// radio.csv's row of `tick`: 2 messages sent by each live robot, one of
/// them lost at tick 1, one refused at tick 2.
fn radio_row(tick: u64) -> RadioRow {
    let alive = if tick < 2 { 3 } else { 2 };
    RadioRow {
        tick,
        alive,
        links: alive * (alive - 1),
        weak_components: 1,
        strong_components: 1,
        largest_share: 1.0,
        silenced: u32::from(tick == 1),
        sent: 2 * alive,
        heard: if tick == 0 { 0 } else { 2 * alive - 1 },
        lost: u32::from(tick == 1),
        refused: u32::from(tick == 2),
        late: 0,
    }
}

/// The radio rows the frame of `tick` completes: tick − 1's, and at the
/// final tick (3) its own too.
fn radio_rows(tick: u64) -> Vec<RadioRow> {
    let mut rows: Vec<RadioRow> = tick.checked_sub(1).map(radio_row).into_iter().collect();
    if tick == 3 {
        rows.push(radio_row(3));
    }
    rows
}

/// Records the run into `path` the way a run does, tick by tick.
fn record(path: &Path) {
    record_with(path, info(), &[]);
}

/// [`record`], with `info`, and `task_metrics` at every tick.
fn record_with(path: &Path, info: RunInfo, task_metrics: &[f64]) {
    record_run(path, info, task_metrics, false);
}

/// [`record`] of a run with `[radio]`.
fn record_radio(path: &Path) {
    record_run(path, info(), &[], true);
}

/// [`record_with`], with a radio when `radio`.
fn record_run(path: &Path, info: RunInfo, task_metrics: &[f64], radio: bool) {
    let mut recorder: Box<dyn TickSink> = Box::new(Recorder::create(path, info).unwrap());
    let deaths = [death()];
    let steered = [swarm_results::Intervention {
        tick: 2,
        what: "kill 2".into(),
        by: "swarm control (pid 7)".into(),
        destroyed: Some(1),
        center_km: None,
    }];
    for (tick, bodies) in (0..).zip(ticks()) {
        let adjacency = graph::adjacency(&bodies);
        let (velocities, agent_values) = (velocities(tick), agent_values(tick));
        let (radio_rows, radio_links) = match radio {
            true => (radio_rows(tick), Some(radio_graph(&bodies))),
            false => (Vec::new(), None),
        };
        let row = ConnectivityRow {
            tick,
            alive: bodies.iter().filter(|b| b.is_alive()).count() as u32,
            weak_components: 1,
            strong_components: 1,
            largest_share: 1.0,
            jammed: 0,
        };
        recorder
            .tick(&Tick {
                tick,
                published_ns: 1_000 * tick,
                bodies: &bodies,
                adjacency: &adjacency,
                connectivity: row,
                deaths: if tick == 2 { &deaths } else { &[] },
                timing: swarm_results::TimingRow {
                    tick,
                    missed: u32::from(tick == 1),
                    ..Default::default()
                },
                missed: if tick == 1 { &[3] } else { &[] },
                interventions: if tick == 2 { &steered } else { &[] },
                velocities: &velocities,
                agent_values: &agent_values,
                task_metrics,
                radio: &radio_rows,
                radio_links: radio_links.as_deref(),
            })
            .unwrap();
    }
    recorder.finish(&summary()).unwrap();
}

/// A file in a temporary folder of its own, removed with it.
struct TempFile(tempfile::TempDir, PathBuf);

impl TempFile {
    fn new(name: &str) -> Self {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join(format!("{name}.mcap"));
        Self(dir, path)
    }
}

fn written(name: &str) -> TempFile {
    let file = TempFile::new(name);
    record(&file.1);
    file
}

/// The tick of a scene (its timestamp at dt = 0.5 s).
fn frame_tick(scene: &SceneUpdate) -> u64 {
    scene.entities[0].timestamp.unwrap().total_nanos() / 500_000_000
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
    let file = written("channels");
    let bytes = std::fs::read(&file.1).unwrap();
    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let mut channels: Vec<_> = index
        .channels
        .values()
        .map(|c| {
            let schema = c.schema.as_ref().unwrap();
            (
                c.topic.as_str(),
                schema.name.as_str(),
                c.message_encoding.as_str(),
                schema.encoding.as_str(),
            )
        })
        .collect();
    channels.sort();
    assert_eq!(
        channels,
        [
            (
                "/agents/1/values",
                "swarm.AgentValues",
                "json",
                "jsonschema"
            ),
            (
                "/agents/3/values",
                "swarm.AgentValues",
                "json",
                "jsonschema"
            ),
            ("/connectivity", "swarm.Connectivity", "json", "jsonschema"),
            ("/events", "foxglove.Log", "protobuf", "protobuf"),
            ("/links", "foxglove.SceneUpdate", "protobuf", "protobuf"),
            ("/robots", "foxglove.SceneUpdate", "protobuf", "protobuf"),
            ("/state", "swarm::RobotStates", "cdr", "omgidl"),
            ("/timing", "swarm.TickTiming", "json", "jsonschema"),
            ("/velocity", "swarm::RobotVelocities", "cdr", "omgidl"),
        ]
    );
    // A step's velocities and values at the step's own time, from tick 0
    // to the last but one.
    for topic in [VELOCITY_TOPIC, "/agents/3/values"] {
        let times: Vec<u64> = messages(&bytes, topic).iter().map(|m| m.log_time).collect();
        assert_eq!(times, [0, 500_000_000, 1_000_000_000], "{topic}");
    }
    let mode = messages(&bytes, "/agents/1/values");
    assert_eq!(
        (mode.len(), mode[0].log_time, &mode[0].data[..]),
        (1, 500_000_000, &br#"{"mode":2.0}"#[..])
    );
    for topic in [
        ROBOTS_TOPIC,
        LINKS_TOPIC,
        STATE_TOPIC,
        TIMING_TOPIC,
        CONNECTIVITY_TOPIC,
    ] {
        let on_topic = messages(&bytes, topic);
        assert_eq!(on_topic.len(), 4, "{topic}");
        // Times are tick·dt, dt = 0.5 s.
        let times: Vec<u64> = on_topic.iter().map(|m| m.log_time).collect();
        assert_eq!(times, [0, 500_000_000, 1_000_000_000, 1_500_000_000]);
    }
    let events = messages(&bytes, EVENTS_TOPIC);
    assert_eq!(events.len(), 3);
    let death = Log::decode(&events[0].data[..]).unwrap();
    assert_eq!(death.level, 3, "WARNING");
    assert_eq!(death.name, "swarm");
    assert!(
        death
            .message
            .starts_with("robot 2 destroyed at tick 2 (scheduled): killed by"),
        "{}",
        death.message
    );
    assert_eq!(events[0].log_time, 1_000_000_000);
    let steered = Log::decode(&events[1].data[..]).unwrap();
    assert_eq!(
        steered.message,
        "steered at tick 2 by swarm control (pid 7): kill 2"
    );
    assert_eq!(events[1].log_time, 1_000_000_000);
    let end = Log::decode(&events[2].data[..]).unwrap();
    assert_eq!(end.level, 2, "INFO");
    assert!(
        end.message.contains("success") && end.message.contains("Tr = 1.5 s"),
        "{}",
        end.message
    );
}

#[test]
fn state_and_metadata_round_trip_exactly() {
    let file = written("round-trip");
    let recording = read(&file.1).unwrap();
    let ticks = ticks();
    assert_eq!(recording.frames.len(), ticks.len());
    for (recorded, bodies) in recording.frames.iter().zip(&ticks) {
        for (r, b) in recorded.robots.iter().zip(bodies) {
            assert_eq!(r.position_km, b.position.to_array());
            assert_eq!(r.range_km, b.range_km);
            assert_eq!(r.alive, b.is_alive());
        }
        let rows: Vec<_> = recorded.rows().collect();
        assert_eq!(rows.len(), 3);
        assert_eq!(rows[2].robot, 3);
    }
    assert_eq!(recording.summary, summary());
    assert_eq!(recording.scenario_json, info().scenario_json);
    // /connectivity comes back as connectivity.csv's rows: robot 2 died at tick 2.
    let alive: Vec<(u64, u32)> = recording
        .connectivity
        .iter()
        .map(|c| (c.tick, c.alive))
        .collect();
    assert_eq!(alive, [(0, 3), (1, 3), (2, 2), (3, 2)]);
    // /velocity and /agents/ID/values come back as their files' rows, bit
    // for bit and in order.
    let velocity_rows: Vec<VelocityRow> = (0..4).flat_map(velocities).collect();
    assert_eq!(recording.velocities, velocity_rows);
    let value_rows: Vec<AgentValueRow> = (0..4).flat_map(agent_values).collect();
    assert_eq!(recording.agent_values, value_rows);
    assert_eq!(
        recording.agent_values[1].value.to_bits(),
        (-0.0f64).to_bits()
    );
    let channels: Vec<(&str, &str, u64)> = recording
        .channels
        .iter()
        .map(|(t, s, c)| (t.as_str(), s.as_str(), *c))
        .collect();
    assert_eq!(
        channels,
        [
            ("/robots", "foxglove.SceneUpdate", 4),
            ("/links", "foxglove.SceneUpdate", 4),
            ("/state", "swarm::RobotStates", 4),
            ("/timing", "swarm.TickTiming", 4),
            ("/connectivity", "swarm.Connectivity", 4),
            ("/velocity", "swarm::RobotVelocities", 3),
            ("/agents/3/values", "swarm.AgentValues", 3),
            ("/agents/1/values", "swarm.AgentValues", 1),
            ("/events", "foxglove.Log", 3),
        ]
    );
}

#[test]
fn scenes_draw_the_live_robots_and_the_true_graph() {
    let file = written("scenes");
    let bytes = std::fs::read(&file.1).unwrap();
    let robots = messages(&bytes, ROBOTS_TOPIC);
    let links = messages(&bytes, LINKS_TOPIC);
    for ((scene, link), bodies) in robots.iter().zip(&links).zip(ticks()) {
        let live = bodies.iter().filter(|b| b.is_alive()).count();
        let scene = SceneUpdate::decode(&scene.data[..]).unwrap();
        let (dots, shells) = (&scene.entities[0], &scene.entities[1]);
        assert_eq!(
            (dots.id.as_str(), dots.frame_id.as_str()),
            ("robots", "world")
        );
        assert_eq!(dots.spheres.len(), live);
        assert_eq!(shells.id, "ranges");
        assert_eq!(shells.spheres.len(), live);
        // Robot 3 missed tick 0's cutoff: drawn red in frame 1.
        let red = dots.spheres[live - 1].color.unwrap().r;
        assert_eq!(red == 0.9, frame_tick(&scene) == 1, "{scene:?}");
        // Robot 1 is alive throughout: its shell's diameter is 2·S_1.
        assert_eq!(shells.spheres[0].size.unwrap().x, 2.0 * bodies[0].range_km);

        let edges: usize = graph::adjacency(&bodies).iter().map(Vec::len).sum();
        let link = SceneUpdate::decode(&link.data[..]).unwrap();
        let line = &link.entities[0].lines[0];
        assert_eq!(line.r#type, 2, "LINE_LIST");
        assert_eq!(line.points.len(), 2 * edges);
        assert_eq!(line.colors.len(), 2 * edges);
    }
}

#[test]
fn links_beyond_the_budget_keep_each_robots_nearest() {
    // 100 robots on a line 1 km apart, each seeing every other: 9,900
    // edges, more than the budget; each keeps its budget/N nearest.
    let bodies: Vec<Body> = (0..100)
        .map(|i| Body::new(DVec3::new(f64::from(i), 0.0, 0.0), 500.0))
        .collect();
    let adjacency = graph::adjacency(&bodies);
    let drawn = scene::drawn_links(&bodies, &adjacency);
    let per_robot = scene::LINK_BUDGET / 100;
    assert_eq!(drawn.len(), 100 * per_robot);
    assert!(drawn.len() <= scene::LINK_BUDGET);
    // Robot 50 keeps its 40 nearest: 30..=70 without itself.
    let of_50: Vec<usize> = drawn
        .iter()
        .filter(|(i, _)| *i == 50)
        .map(|&(_, j)| j)
        .collect();
    assert_eq!(of_50.len(), per_robot);
    assert!(
        of_50.iter().all(|&j| j.abs_diff(50) <= per_robot / 2),
        "{of_50:?}"
    );
    // Within the budget every edge is drawn.
    let few = &bodies[..10];
    let edges: usize = graph::adjacency(few).iter().map(Vec::len).sum();
    assert_eq!(scene::drawn_links(few, &graph::adjacency(few)).len(), edges);
}

#[test]
fn the_same_run_gives_the_same_bytes() {
    let (first, second) = (written("same-1"), written("same-2"));
    assert_eq!(
        std::fs::read(&first.1).unwrap(),
        std::fs::read(&second.1).unwrap()
    );
}

#[test]
fn a_recording_appears_only_when_its_run_is_finished() {
    let file = TempFile::new("unfinished");
    {
        let recorder = Recorder::create(&file.1, info()).unwrap();
        assert!(!file.1.exists());
        drop(recorder);
    }
    assert!(!file.1.exists());
    assert_eq!(std::fs::read_dir(file.0.path()).unwrap().count(), 0);
}

#[test]
fn the_state_schema_names_what_the_bytes_hold() {
    let file = written("idl");
    let bytes = std::fs::read(&file.1).unwrap();
    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let state = index
        .channels
        .values()
        .find(|c| c.topic == STATE_TOPIC)
        .unwrap();
    let schema = state.schema.as_ref().unwrap();
    let idl = std::str::from_utf8(&schema.data).unwrap();
    assert!(idl.contains("struct RobotStates") && idl.contains("sequence<RobotState> robots"));
    // The first message: tick 0, three robots of 40 bytes after the header.
    let first = &messages(&bytes, STATE_TOPIC)[0];
    assert_eq!(first.data.len(), 4 + 8 + 4 + 4 + 3 * 40 - 3);
}

/// A recording written before the Foxglove SDK (JSON messages and
/// schemas): replay still reads it.
#[test]
fn a_recording_of_the_json_era_is_still_read() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fixtures/json-era.mcap");
    let recording = read(&path).unwrap();
    assert_eq!(recording.frames.len() as u64, recording.summary.ticks + 1);
    assert_eq!(
        recording.frames[0].robots.len() as u32,
        recording.summary.robots
    );
    let last = recording.frames.last().unwrap();
    let alive = last.robots.iter().filter(|r| r.alive).count() as u32;
    assert_eq!(alive, recording.summary.alive);
}

#[test]
fn bad_files_are_refused_by_name() {
    let good = written("good");
    let bytes = std::fs::read(&good.1).unwrap();
    let missing = TempFile::new("missing");
    let empty = TempFile::new("empty");
    std::fs::write(&empty.1, b"").unwrap();
    let random = TempFile::new("random");
    // Fixed "random" bytes (an LCG), so a failure reproduces.
    let mut x = 12345u32;
    let noise: Vec<u8> = (0..4096)
        .map(|_| {
            x = x.wrapping_mul(1_103_515_245).wrapping_add(12345);
            (x >> 16) as u8
        })
        .collect();
    std::fs::write(&random.1, noise).unwrap();
    let truncated = TempFile::new("truncated");
    std::fs::write(&truncated.1, &bytes[..bytes.len() / 2]).unwrap();
    for file in [&missing, &empty, &random, &truncated] {
        let err = read(&file.1).expect_err("a bad file is refused");
        let text = err.to_string();
        assert!(text.contains(&file.1.display().to_string()), "{text}");
    }
    assert!(matches!(read(&missing.1), Err(RecordingError::Read { .. })));
    assert!(matches!(
        read(&truncated.1),
        Err(RecordingError::NotMcap { .. })
    ));
}

#[test]
fn writing_into_a_missing_folder_names_the_file() {
    let path = std::env::temp_dir().join("swarm-no-such-dir-for-recording/run.mcap");
    let err = Recorder::create(&path, info()).err().expect("refused");
    assert!(
        err.to_string().contains(&path.display().to_string()),
        "{err}"
    );
}

#[test]
fn a_tasks_metrics_are_a_topic_of_their_own_and_the_rendezvous_has_none() {
    let file = TempFile::new("task");
    let info = RunInfo {
        task_metrics: &["deviation_energy", "order"],
        ..info()
    };
    record_with(&file.1, info, &[0.25, -0.0]);
    let bytes = std::fs::read(&file.1).unwrap();
    let task = messages(&bytes, TASK_TOPIC);
    assert_eq!(task.len(), 4);
    for (tick, message) in task.iter().enumerate() {
        let json: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        assert_eq!(
            json,
            serde_json::json!({"tick": tick, "deviation_energy": 0.25, "order": -0.0})
        );
        // At tick·dt, as every topic.
        assert_eq!(message.log_time, tick as u64 * 500_000_000);
    }
    assert_eq!(
        task[0].channel.schema.as_ref().unwrap().name,
        "swarm.TaskMetrics"
    );
    // The recording reads back as before: /task is beside the rest.
    assert_eq!(read(&file.1).unwrap().frames.len(), 4);
    let plain = written("task-none");
    assert!(messages(&std::fs::read(&plain.1).unwrap(), TASK_TOPIC).is_empty());
}

fn written_radio(name: &str) -> TempFile {
    let file = TempFile::new(name);
    record_radio(&file.1);
    file
}

#[test]
fn a_radio_run_has_its_rows_and_its_links_on_topics_of_their_own() {
    let file = written_radio("radio");
    let bytes = std::fs::read(&file.1).unwrap();

    // /radio: radio.csv's rows, each at its own tick's time (tick 0's came
    // with frame 1, tick 2's and 3's both with the final frame 3).
    let radio = messages(&bytes, RADIO_TOPIC);
    assert_eq!(radio.len(), 4);
    let schema = radio[0].channel.schema.as_ref().unwrap();
    assert_eq!(
        (schema.name.as_str(), schema.encoding.as_str()),
        ("swarm.Radio", "jsonschema")
    );
    assert_eq!(radio[0].channel.message_encoding, "json");
    let schema: serde_json::Value = serde_json::from_slice(&schema.data).unwrap();
    let fields: Vec<&str> = schema["required"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert_eq!(fields, <RadioRow as swarm_results::CsvRow>::HEADER);
    for (tick, message) in (0..).zip(&radio) {
        assert_eq!(message.log_time, tick * 500_000_000);
        let json: serde_json::Value = serde_json::from_slice(&message.data).unwrap();
        let object = json.as_object().unwrap();
        // Every field the schema names, each of its type, and no other.
        assert_eq!(object.len(), fields.len(), "{json}");
        for field in &fields {
            let kind = &schema["properties"][field]["type"];
            let value = &object[*field];
            match kind.as_str().unwrap() {
                "integer" => assert!(value.is_u64(), "{field}: {json}"),
                _ => assert!(value.is_f64(), "{field}: {json}"),
            }
        }
        let row: RadioRow = serde_json::from_value(json).unwrap();
        assert_eq!(row, radio_row(tick));
    }
    let counts: Vec<(u64, u64, u64, u64)> = radio
        .iter()
        .map(|m| {
            let json: serde_json::Value = serde_json::from_slice(&m.data).unwrap();
            let n = |f: &str| json[f].as_u64().unwrap();
            (n("sent"), n("heard"), n("lost"), n("refused"))
        })
        .collect();
    assert_eq!(
        counts,
        [(6, 0, 0, 0), (6, 5, 1, 0), (4, 3, 0, 1), (4, 3, 0, 0)]
    );

    // /radio/links: every tick's radio graph, apart from /links and in
    // another colour.
    let links = messages(&bytes, LINKS_TOPIC);
    let radio_links = messages(&bytes, RADIO_LINKS_TOPIC);
    assert_eq!(radio_links.len(), 4);
    assert_eq!(radio_links[0].channel.message_encoding, "protobuf");
    assert_eq!(
        radio_links[0].channel.schema.as_ref().unwrap().name,
        SCENE_SCHEMA
    );
    for ((tick, message), (sensing, bodies)) in
        (0..).zip(&radio_links).zip(links.iter().zip(ticks()))
    {
        assert_eq!(message.log_time, tick * 500_000_000);
        let scene = SceneUpdate::decode(&message.data[..]).unwrap();
        let entity = &scene.entities[0];
        assert_eq!(
            (entity.id.as_str(), entity.frame_id.as_str()),
            ("radio-links", "world")
        );
        let line = &entity.lines[0];
        let edges: usize = radio_graph(&bodies).iter().map(Vec::len).sum();
        // 3 live robots: 6 links; 2: 2.
        assert_eq!(edges, if tick < 2 { 6 } else { 2 });
        assert_eq!(line.r#type, 2, "LINE_LIST");
        assert_eq!(line.points.len(), 2 * edges);
        assert_eq!(line.colors.len(), 2 * edges);
        let sensing = SceneUpdate::decode(&sensing.data[..]).unwrap();
        let sensing = &sensing.entities[0];
        assert_eq!(sensing.id, "links");
        let (c, s) = (line.color.unwrap(), sensing.lines[0].color.unwrap());
        assert_ne!((c.r, c.g, c.b), (s.r, s.g, s.b), "the same colour");
    }

    // Read back as radio.csv's rows; the rest as without a radio.
    let recording = read(&file.1).unwrap();
    let rows: Vec<RadioRow> = (0..4).map(radio_row).collect();
    assert_eq!(recording.radio, rows);
    assert_eq!(recording.frames.len(), 4);
    let channels: Vec<(&str, &str, u64)> = recording
        .channels
        .iter()
        .map(|(t, s, c)| (t.as_str(), s.as_str(), *c))
        .filter(|(t, ..)| t.starts_with("/radio"))
        .collect();
    assert_eq!(
        channels,
        [
            ("/radio/links", "foxglove.SceneUpdate", 4),
            ("/radio", "swarm.Radio", 4),
        ]
    );
    // The same run, the same bytes.
    let again = written_radio("radio-again");
    assert_eq!(bytes, std::fs::read(&again.1).unwrap());
}

#[test]
fn a_run_without_a_radio_has_no_radio_topics() {
    let plain = written("no-radio");
    let bytes = std::fs::read(&plain.1).unwrap();
    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = index.channels.values().map(|c| c.topic.as_str()).collect();
    assert!(
        !topics.iter().any(|t| t.starts_with("/radio")),
        "{topics:?}"
    );
    assert!(read(&plain.1).unwrap().radio.is_empty());
}

#[test]
fn radio_links_beyond_the_budget_are_thinned_as_the_sensing_links() {
    // 100 robots on a line, each in radio reach of every other: 9,900
    // links, more than the budget; each draws its budget/N nearest.
    let bodies: Vec<Body> = (0..100)
        .map(|i| Body::new(DVec3::new(f64::from(i), 0.0, 0.0), 1.0))
        .collect();
    let radio = radio_graph(&bodies);
    let scene = scene::radio_links_scene(&bodies, &radio, 0);
    let line = &scene.entities[0].lines[0];
    let drawn = scene::drawn_links(&bodies, &radio);
    assert_eq!(drawn.len(), 100 * (scene::LINK_BUDGET / 100));
    assert_eq!(line.points.len(), 2 * drawn.len());
    // Robot 0's first link goes to its nearest, robot 1.
    assert_eq!(line.points[1].x, 1.0);
    // The sensing graph of these robots (1 km ranges) is within it: drawn
    // whole, and the radio's is not.
    let sensing = graph::adjacency(&bodies);
    let edges: usize = sensing.iter().map(Vec::len).sum();
    let scene = scene::links_scene(&bodies, &sensing, 0);
    assert_eq!(scene.entities[0].lines[0].points.len(), 2 * edges);
}

#[test]
fn a_radio_recording_plots_the_radio_figure() {
    let file = written_radio("radio-plot");
    let out = tempfile::tempdir().unwrap();
    let files = crate::plot::plot_run(&file.1, Some(out.path())).unwrap();
    let names: Vec<String> = files
        .iter()
        .map(|f| f.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    assert!(names.contains(&"radio.svg".to_string()), "{names:?}");
    assert!(names.contains(&"radio.png".to_string()), "{names:?}");
    let svg = std::fs::read_to_string(out.path().join("radio.svg")).unwrap();
    // Beside the sensing graph of /connectivity, labelled in the legend.
    assert!(
        svg.contains("\nsensing\n") && svg.contains("\nrefused\n"),
        "{svg}"
    );
    // Without a radio, no radio figure.
    let plain = written("plain-plot");
    let out = tempfile::tempdir().unwrap();
    let files = crate::plot::plot_run(&plain.1, Some(out.path())).unwrap();
    assert!(
        files
            .iter()
            .all(|f| !f.ends_with("radio.svg") && !f.ends_with("radio.png"))
    );
}

//! Recordings: `swarm run --record`, `swarm replay`, campaign recordings.

use std::collections::BTreeMap;

use crate::harness::*;

#[test]
fn a_recording_holds_every_tick_and_replays_to_the_same_trajectory_and_summary() {
    let dir = TempDir::new("rec");
    let file = dir.path().join("run.mcap");
    let out = dir.path().join("out");
    let figure1 = scenario_path("figure1.toml");
    let r = run_swarm(
        "rec",
        &[
            "run",
            figure1.to_str().unwrap(),
            "--json",
            "--record",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let summary = json_of(&r);
    let ticks = summary["ticks"].as_u64().unwrap();

    // Read it back with the mcap crate itself: channels, schemas, counts.
    let bytes = std::fs::read(&file).unwrap();
    let mut counts: BTreeMap<String, (String, u64)> = BTreeMap::new();
    for message in mcap::MessageStream::new(&bytes).unwrap() {
        let message = message.unwrap();
        let schema = message
            .channel
            .schema
            .as_ref()
            .map_or(String::new(), |s| s.name.clone());
        counts
            .entry(message.channel.topic.clone())
            .or_insert((schema, 0))
            .1 += 1;
    }
    assert_eq!(
        counts["/robots"],
        ("foxglove.SceneUpdate".to_string(), ticks + 1)
    );
    assert_eq!(
        counts["/links"],
        ("foxglove.SceneUpdate".to_string(), ticks + 1)
    );
    assert_eq!(counts["/state"].1, ticks + 1);
    // The bridge's death and the run's end.
    assert_eq!(counts["/events"], ("foxglove.Log".to_string(), 2));

    let trajectory = dir.path().join("replayed.csv");
    let replay = command(SWARM)
        .args([
            "replay",
            file.to_str().unwrap(),
            "--json",
            "--trajectory",
            trajectory.to_str().unwrap(),
        ])
        .output()
        .unwrap();
    assert!(replay.status.success(), "{}", stderr(&replay));
    assert_eq!(json_of(&replay), summary);
    assert_eq!(
        std::fs::read(&trajectory).unwrap(),
        std::fs::read(out.join("trajectory.csv")).unwrap()
    );
}

#[test]
fn recording_does_not_change_the_run() {
    let dir = TempDir::new("recsame");
    let file = dir.path().join("run.mcap");
    let plain = json_of(&run_swarm("recsame", &["run", "--seed", "3", "--json"]));
    let recorded = json_of(&run_swarm(
        "recsame",
        &[
            "run",
            "--seed",
            "3",
            "--json",
            "--record",
            file.to_str().unwrap(),
        ],
    ));
    assert_eq!(deterministic_part(&plain), deterministic_part(&recorded));
}

#[test]
fn a_missing_or_truncated_recording_is_refused_naming_the_file() {
    let dir = TempDir::new("recbad");
    let good = dir.path().join("good.mcap");
    let r = run_swarm(
        "recbad",
        &[
            "run",
            "--set",
            "robots=4",
            "--record",
            good.to_str().unwrap(),
        ],
    );
    assert!(r.status.success(), "{}", stderr(&r));
    let bytes = std::fs::read(&good).unwrap();
    let truncated = dir.path().join("truncated.mcap");
    std::fs::write(&truncated, &bytes[..bytes.len() / 2]).unwrap();
    let garbage = dir.path().join("garbage.mcap");
    std::fs::write(&garbage, b"not an mcap file at all").unwrap();
    let missing = dir.path().join("missing.mcap");
    for file in [&truncated, &garbage, &missing] {
        let out = command(SWARM)
            .args(["replay", file.to_str().unwrap()])
            .output()
            .unwrap();
        assert_eq!(
            out.status.code(),
            Some(2),
            "{}: {}",
            file.display(),
            stderr(&out)
        );
        assert!(
            stderr(&out).contains(file.to_str().unwrap()),
            "{}",
            stderr(&out)
        );
    }
}

#[test]
fn a_campaign_records_the_runs_of_the_chosen_cells() {
    let out = TempDir::new("recamp");
    let r = command(SWARM)
        .args([
            "campaign",
            fixture_path("split-campaign.toml").to_str().unwrap(),
            "--out",
        ])
        .arg(out.path())
        .args(["--record-cells", "1", "--jobs", "1"])
        .output()
        .unwrap();
    assert!(r.status.success(), "{}", stderr(&r));
    let mut files: Vec<String> = std::fs::read_dir(out.path().join("recordings"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    files.sort();
    assert_eq!(
        files,
        ["cell1-run0.mcap", "cell1-run1.mcap", "cell1-run2.mcap"]
    );
    let bad = command(SWARM)
        .args([
            "campaign",
            fixture_path("split-campaign.toml").to_str().unwrap(),
            "--record-cells",
            "9",
        ])
        .output()
        .unwrap();
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(
        stderr(&bad).contains("--record-cells 9"),
        "{}",
        stderr(&bad)
    );
}

/// A recording read with the mcap crate alone, and one `/robots` message
/// decoded with nothing but the protobuf schema the file carries (no
/// Foxglove type of ours): what any MCAP tool or Foxglove itself does.
#[test]
fn a_recording_is_decoded_from_its_own_protobuf_schema_by_an_independent_reader() {
    use prost_reflect::{DescriptorPool, DynamicMessage, ReflectMessage, Value};

    let dir = TempDir::new("recschema");
    let file = dir.path().join("run.mcap");
    let out = run_swarm(
        "recschema",
        &[
            "run",
            "--set",
            "robots=6",
            "--record",
            file.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&file).unwrap();
    let robots = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/robots")
        .expect("a /robots message");
    let schema = robots.channel.schema.as_ref().expect("a schema");
    assert_eq!(schema.name, "foxglove.SceneUpdate");
    assert_eq!(schema.encoding, "protobuf");
    assert_eq!(robots.channel.message_encoding, "protobuf");
    let pool = DescriptorPool::decode(&schema.data[..]).expect("a FileDescriptorSet");
    let descriptor = pool
        .get_message_by_name("foxglove.SceneUpdate")
        .expect("the schema defines foxglove.SceneUpdate");
    let scene = DynamicMessage::decode(descriptor, &robots.data[..]).expect("it decodes");
    assert_eq!(scene.descriptor().full_name(), "foxglove.SceneUpdate");
    let entities = scene.get_field_by_name("entities").unwrap();
    let Value::List(entities) = entities.as_ref() else {
        panic!("entities is a list")
    };
    let first = entities[0].as_message().unwrap();
    assert_eq!(
        first.get_field_by_name("id").unwrap().as_str(),
        Some("robots")
    );
    assert_eq!(
        first.get_field_by_name("frame_id").unwrap().as_str(),
        Some("world")
    );
    let Value::List(spheres) = first.get_field_by_name("spheres").unwrap().into_owned() else {
        panic!("spheres is a list")
    };
    assert_eq!(spheres.len(), 6, "one sphere per live robot at tick 0");
}

/// The Foxglove layout in docs/ (README tells a newcomer to import it)
/// names only topics and fields a recording has.
#[test]
fn the_foxglove_layout_names_what_a_recording_has() {
    let layout_path =
        std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../docs/foxglove/swarm-layout.json");
    let layout: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&layout_path).unwrap()).unwrap();
    let dir = TempDir::new("reclayout");
    let file = dir.path().join("run.mcap");
    let out = run_swarm("reclayout", &["run", "--record", file.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let bytes = std::fs::read(&file).unwrap();
    let index = mcap::Summary::read(&bytes).unwrap().unwrap();
    let topics: Vec<&str> = index.channels.values().map(|c| c.topic.as_str()).collect();
    let panels = layout["configById"].as_object().unwrap();
    let three_d = &panels["3D!swarm"];
    assert_eq!(three_d["followTf"], "world");
    for topic in three_d["topics"].as_object().unwrap().keys() {
        assert!(
            topics.contains(&topic.as_str()),
            "{topic} not in {topics:?}"
        );
    }
    let log_topic = panels["RosOut!swarm"]["topicToRender"].as_str().unwrap();
    assert!(topics.contains(&log_topic));
    // A plotted path's field is in the messages of its topic.
    let connectivity = mcap::MessageStream::new(&bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == "/connectivity")
        .unwrap();
    let message: serde_json::Value = serde_json::from_slice(&connectivity.data).unwrap();
    for path in panels["Plot!swarm"]["paths"].as_array().unwrap() {
        let (topic, field) = path["value"].as_str().unwrap().split_once('.').unwrap();
        assert_eq!(topic, "/connectivity");
        assert!(message.get(field).is_some(), "{field} not in {message}");
    }
    // Every panel in the arrangement is configured.
    let text = layout["layout"].to_string();
    for id in panels.keys() {
        assert!(text.contains(id.as_str()), "{id} not placed");
    }
}

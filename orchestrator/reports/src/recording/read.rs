//! Reading a recording back: its metadata and its exact `/state`, from
//! the files the Foxglove SDK writes (CDR) and the older JSON ones.

use std::collections::BTreeMap;
use std::path::Path;

use super::{
    CONNECTIVITY_TOPIC, RADIO_TOPIC, Recording, RecordingError, STATE_TOPIC, VELOCITY_TOPIC,
    agent_values, state, velocity,
};

/// Reads a recording written by a [`Recorder`](super::Recorder); every error names the file.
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
    let mut connectivity = Vec::new();
    let mut velocities = Vec::new();
    let mut values = Vec::new();
    let mut radio = Vec::new();
    // An agent's values carry no tick: their time is tick·dt.
    let dt_ns = serde_json::from_str::<serde_json::Value>(&scenario_json)
        .ok()
        .and_then(|s| s["dt_s"].as_f64())
        .map(|dt| dt * 1e9)
        .filter(|dt| dt.is_finite() && *dt > 0.0);
    // Each channel's topic and encoding, as its record comes (before its
    // messages, as MCAP requires).
    let mut topics: BTreeMap<u16, (String, String)> = BTreeMap::new();
    for record in bounded_records(&bytes) {
        let (header, data) = match record.map_err(not_mcap)? {
            mcap::records::Record::Channel(c) => {
                topics.insert(c.id, (c.topic, c.message_encoding));
                continue;
            }
            mcap::records::Record::Message { header, data } => (header, data),
            _ => continue,
        };
        let Some((topic, encoding)) = topics.get(&header.channel_id) else {
            return Err(not_mcap(mcap::McapError::UnknownChannel(
                header.sequence,
                header.channel_id,
            )));
        };
        *counts.entry(header.channel_id).or_default() += 1;
        if topic == STATE_TOPIC {
            // CDR since the Foxglove SDK writes recordings; JSON before.
            let frame = match encoding.as_str() {
                "json" => serde_json::from_slice(&data).map_err(|e| e.to_string()),
                state::ENCODING => state::decode(&data),
                other => Err(format!("unknown message encoding {other:?}")),
            }
            .map_err(|e| invalid(format!("{STATE_TOPIC} message {}", header.sequence), e))?;
            frames.push(frame);
        } else if topic == CONNECTIVITY_TOPIC {
            let row = serde_json::from_slice(&data).map_err(|e| {
                invalid(
                    format!("{CONNECTIVITY_TOPIC} message {}", header.sequence),
                    e.to_string(),
                )
            })?;
            connectivity.push(row);
        } else if topic == RADIO_TOPIC {
            let row = serde_json::from_slice(&data).map_err(|e| {
                invalid(
                    format!("{RADIO_TOPIC} message {}", header.sequence),
                    e.to_string(),
                )
            })?;
            radio.push(row);
        } else if topic == VELOCITY_TOPIC {
            let rows = velocity::decode(&data)
                .map_err(|e| invalid(format!("{VELOCITY_TOPIC} message {}", header.sequence), e))?;
            velocities.extend(rows);
        } else if let Some(robot) = agent_values::robot_of(topic) {
            let what = || format!("{topic} message {}", header.sequence);
            let dt_ns = dt_ns.ok_or_else(|| invalid(what(), "the scenario has no dt_s".into()))?;
            let tick = (header.log_time as f64 / dt_ns).round() as u64;
            let rows = agent_values::rows(robot, tick, &data).map_err(|e| invalid(what(), e))?;
            values.extend(rows);
        }
    }
    // In the file's order already; by tick and robot whatever it was, the
    // order logged kept.
    values.sort_by_key(|r: &swarm_results::AgentValueRow| (r.tick, r.robot));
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
        connectivity,
        velocities,
        agent_values: values,
        radio,
        channels,
    })
}

/// The most bytes one record may claim, in the file or inside a chunk: the
/// file's size, or 64 MiB for a record inside a well-compressed chunk.
/// Without a limit the mcap crate's message stream allocates whatever a
/// record's (possibly damaged) length field claims, before reading it: one
/// bit flipped there aborted `swarm replay` with an allocation failure
/// (found by tests/fuzz).
const RECORD_LIMIT: usize = 64 << 20;

/// Every record of an MCAP file, those inside chunks decompressed, with
/// record lengths bounded by [`RECORD_LIMIT`] or the file's size.
fn bounded_records(
    bytes: &[u8],
) -> impl Iterator<Item = mcap::McapResult<mcap::records::Record<'static>>> + '_ {
    use mcap::sans_io::{LinearReadEvent, LinearReader, LinearReaderOptions};
    let mut reader = LinearReader::new_with_options(
        LinearReaderOptions::default().with_record_length_limit(bytes.len().max(RECORD_LIMIT)),
    );
    let mut rest = bytes;
    std::iter::from_fn(move || {
        while let Some(event) = reader.next_event() {
            match event {
                Ok(LinearReadEvent::ReadRequest(need)) => {
                    let len = need.min(rest.len());
                    reader.insert(len).copy_from_slice(&rest[..len]);
                    reader.notify_read(len);
                    rest = &rest[len..];
                }
                Ok(LinearReadEvent::Record { data, opcode }) => {
                    return Some(mcap::parse_record(opcode, data).map(|r| r.into_owned()));
                }
                Err(e) => return Some(Err(e)),
            }
        }
        None
    })
}

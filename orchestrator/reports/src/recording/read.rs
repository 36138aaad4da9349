//! Reading a recording back: its metadata and its exact `/state`, from
//! the files the Foxglove SDK writes (CDR) and the older JSON ones.

use std::collections::BTreeMap;
use std::path::Path;

use super::{Recording, RecordingError, STATE_TOPIC, state};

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
    for message in mcap::MessageStream::new(&bytes).map_err(not_mcap)? {
        let message = message.map_err(not_mcap)?;
        *counts.entry(message.channel.id).or_default() += 1;
        if message.channel.topic == STATE_TOPIC {
            // CDR since the Foxglove SDK writes recordings; JSON before.
            let frame = match message.channel.message_encoding.as_str() {
                "json" => serde_json::from_slice(&message.data).map_err(|e| e.to_string()),
                state::ENCODING => state::decode(&message.data),
                other => Err(format!("unknown message encoding {other:?}")),
            }
            .map_err(|e| invalid(format!("{STATE_TOPIC} message {}", message.sequence), e))?;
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

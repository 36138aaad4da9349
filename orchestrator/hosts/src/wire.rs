//! What travels between a run's home and a host: the open request and its
//! answer, and the two streams of a run (home → host, host → home), each
//! message one postcard-encoded enum. A tick's detections for a host go as
//! one message, and so do its commands back (with its robots' own values,
//! which go before the commands they came before); samples travel as the bytes of
//! their `#[repr(C)]` payloads, whose names, sizes and alignments the open
//! request carries and the host checks against its own.

use iceoryx2::prelude::ZeroCopySend;
use serde::{Deserialize, Serialize};
use swarm_protocol::{
    AgentValue, AgentValuesHeader, Command, Detection, DetectionHeader, InboxHeader,
    PROTOCOL_VERSION, RadioHeader, RobotSetup, RunConfig,
};

/// A payload type as both sides must see it.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct TypeDetail {
    pub name: String,
    pub size: usize,
    pub align: usize,
}

fn detail<T: ZeroCopySend>() -> TypeDetail {
    TypeDetail {
        // SAFETY: type_name only returns a static string.
        name: unsafe { <T as ZeroCopySend>::type_name() }.to_string(),
        size: size_of::<T>(),
        align: align_of::<T>(),
    }
}

/// The types a run's traffic carries, as this build defines them.
pub fn type_details() -> Vec<TypeDetail> {
    vec![
        detail::<RunConfig>(),
        detail::<RobotSetup>(),
        detail::<DetectionHeader>(),
        detail::<Detection>(),
        detail::<Command>(),
        detail::<AgentValuesHeader>(),
        detail::<AgentValue>(),
        detail::<RadioHeader>(),
        detail::<InboxHeader>(),
    ]
}

/// The `[[agent]]` of one of a host's robots, as the scenario names its
/// program (a declaration of many robots is sent once per robot of the
/// host's it runs).
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct AgentCommand {
    pub id: u32,
    /// Its command line as the scenario gives it; the host runs the entry
    /// of its own `--allow` list that is the same, never this itself.
    pub command: Vec<String>,
    /// Its parameters as the program gets them, `SWARM_PARAMS`'s JSON
    /// object (checked again by the host).
    pub params: String,
}

/// home → host, as a query: serve robots `robots` of a run of N.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Open {
    pub protocol_version: u32,
    pub types: Vec<TypeDetail>,
    /// The run's key: its Zenoh namespace on both sides.
    pub run_key: String,
    /// The host's name in the scenario (every message names it so).
    pub host: String,
    pub n: u32,
    pub robots: Vec<u32>,
    pub agents: Vec<AgentCommand>,
    pub iceoryx_log: String,
    /// A lockstep run (a host may pin a small one's robots).
    pub lockstep: bool,
    /// The run's task as its robots get it, `SWARM_TASK`'s JSON object.
    pub task: String,
    /// The run's radio as its robots get it, `SWARM_RADIO`'s JSON object
    /// (none: the run has no radio).
    pub radio: Option<String>,
}

impl Open {
    /// Why a host built from this source cannot serve the request, if so.
    pub fn incompatibility(&self) -> Option<String> {
        if self.protocol_version != PROTOCOL_VERSION {
            return Some(format!(
                "it speaks swarm protocol {PROTOCOL_VERSION}, the run {}: run the same version of swarm on both",
                self.protocol_version
            ));
        }
        let ours = type_details();
        (self.types != ours).then(|| {
            format!(
                "its payload types differ from the run's (theirs {:?}, ours {:?}): run the same build of swarm on both",
                self.types, ours
            )
        })
    }
}

/// host → home: the answer to [`Open`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum OpenReply {
    Ready,
    Refused(String),
}

/// One robot's detections of one tick.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotDetections {
    pub id: u32,
    // As bytes, not a sequence of numbers: a tick's detections of a large
    // run are hundreds of kB.
    #[serde(with = "serde_bytes")]
    pub header: Vec<u8>,
    #[serde(with = "serde_bytes")]
    pub detections: Vec<u8>,
    /// Its inbox of the same tick, published before the detections (a run
    /// with a radio; else empty).
    pub inbox: Option<RobotInbox>,
}

/// One robot's inbox sample, as bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotInbox {
    #[serde(with = "serde_bytes")]
    pub header: Vec<u8>,
    #[serde(with = "serde_bytes")]
    pub records: Vec<u8>,
}

/// One radio message of a host's robot, as bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotMessage {
    pub id: u32,
    #[serde(with = "serde_bytes")]
    pub header: Vec<u8>,
    #[serde(with = "serde_bytes")]
    pub payload: Vec<u8>,
}

/// home → host.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Down {
    /// Start the robots.
    Start,
    /// The next run's settings (`run/config`).
    Config {
        #[serde(with = "serde_bytes")]
        header: Vec<u8>,
        #[serde(with = "serde_bytes")]
        setups: Vec<u8>,
    },
    /// Detections of the host's robots (one tick's, normally).
    Detections(Vec<RobotDetections>),
    /// The world destroyed this robot: kill its process.
    Kill(u32),
    /// Nothing else to say for a while: home is still there.
    Heartbeat,
    /// The run is over: remove everything.
    End,
}

/// One sample of a robot's own values (`swarm/agents/values`), as bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RobotValues {
    #[serde(with = "serde_bytes")]
    pub header: Vec<u8>,
    #[serde(with = "serde_bytes")]
    pub values: Vec<u8>,
}

/// A tick's commands of a host's robots, and the values they sent before
/// them (a robot's values of a tick come before its command, so home
/// publishes them first).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct CommandBatch {
    /// `(id, Command bytes)`.
    pub commands: Vec<(u32, Vec<u8>)>,
    pub values: Vec<RobotValues>,
    /// Their radio messages, which go before their commands.
    pub messages: Vec<RobotMessage>,
}

impl CommandBatch {
    pub fn is_empty(&self) -> bool {
        self.commands.is_empty() && self.values.is_empty() && self.messages.is_empty()
    }
}

/// host → home.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Up {
    /// These robots are ready (their ports exist).
    Ready(Vec<u32>),
    /// Commands of the host's robots, with their values.
    Commands(CommandBatch),
    /// A robot's process ended.
    Ended {
        id: u32,
        status: String,
        killed: bool,
        output: String,
    },
    /// The host cannot go on with the run (it says why).
    Fault(String),
    Heartbeat,
}

pub fn encode<T: Serialize>(message: &T) -> Vec<u8> {
    postcard::to_stdvec(message).expect("messages always encode")
}

pub fn decode<'a, T: Deserialize<'a>>(bytes: &'a [u8]) -> Result<T, postcard::Error> {
    postcard::from_bytes(bytes)
}

/// The bytes of a payload of plain data.
pub fn bytes_of<T: ZeroCopySend + Copy>(value: &T) -> Vec<u8> {
    bytes_of_slice(std::slice::from_ref(value))
}

/// The bytes of a slice of plain data.
pub fn bytes_of_slice<T: ZeroCopySend + Copy>(values: &[T]) -> Vec<u8> {
    // SAFETY: the protocol's payloads are `#[repr(C)]` plain data without
    // padding (every gap is an explicit `_reserved` field), so every byte
    // is initialised.
    unsafe { std::slice::from_raw_parts(values.as_ptr().cast::<u8>(), size_of_val(values)) }
        .to_vec()
}

/// A payload from its bytes, if they are exactly one.
pub fn value_of<T: ZeroCopySend + Copy>(bytes: &[u8]) -> Option<T> {
    let values = slice_of::<T>(bytes)?;
    (values.len() == 1).then(|| values[0])
}

/// A slice of payloads from their bytes, if they are a whole number of them.
pub fn slice_of<T: ZeroCopySend + Copy>(bytes: &[u8]) -> Option<Vec<T>> {
    let size = size_of::<T>();
    if size == 0 || !bytes.len().is_multiple_of(size) {
        return None;
    }
    let values = bytes
        .chunks_exact(size)
        // SAFETY: each chunk is `size_of::<T>()` bytes of plain data, for
        // which every bit pattern is a value (the protocol's payloads carry
        // enums as integers); read unaligned, as a byte buffer may be.
        .map(|chunk| unsafe { std::ptr::read_unaligned(chunk.as_ptr().cast::<T>()) })
        .collect();
    Some(values)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn payloads_come_back_bit_for_bit() {
        let command = Command {
            run: 3,
            tick: 9,
            velocity_km_s: [0.1, -0.0, f64::MIN_POSITIVE],
            next_range_km: 2.5,
        };
        assert_eq!(value_of::<Command>(&bytes_of(&command)), Some(command));
        let detections = [
            Detection {
                relative_km: [1.0, 2.0, 3.0],
            },
            Detection {
                relative_km: [-1.0, 0.5, 1e-300],
            },
        ];
        let bytes = bytes_of_slice(&detections);
        assert_eq!(slice_of::<Detection>(&bytes).unwrap(), detections);
        assert_eq!(value_of::<Command>(&bytes[..5]), None);
    }

    #[test]
    fn messages_round_trip_and_garbage_is_refused() {
        let up = Up::Commands(CommandBatch {
            commands: vec![(11, vec![1, 2, 3]), (12, vec![])],
            values: vec![RobotValues {
                header: vec![4; 24],
                values: vec![5; 48],
            }],
            messages: vec![RobotMessage {
                id: 11,
                header: vec![6; 16],
                payload: b"hello".to_vec(),
            }],
        });
        assert_eq!(decode::<Up>(&encode(&up)).unwrap(), up);
        assert!(decode::<Down>(&[250, 1, 2]).is_err());
    }

    #[test]
    fn another_protocol_or_layout_is_named() {
        let mut open = Open {
            protocol_version: PROTOCOL_VERSION,
            types: type_details(),
            run_key: "k".into(),
            host: "b".into(),
            n: 2,
            robots: vec![2],
            agents: vec![],
            iceoryx_log: "Fatal".into(),
            lockstep: true,
            task: r#"{"kind":"rendezvous"}"#.into(),
            radio: None,
        };
        assert_eq!(open.incompatibility(), None);
        open.types[0].size += 8;
        assert!(
            open.incompatibility()
                .unwrap()
                .contains("payload types differ")
        );
        open.protocol_version += 1;
        assert!(open.incompatibility().unwrap().contains("swarm protocol"));
    }
}

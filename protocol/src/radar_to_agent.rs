//! radar-emulator → robot-agent: a robot's own detections, which double as
//! its tick signal.

use iceoryx2::prelude::*;

use crate::Vec3;

/// What the robot is asked to do with this sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SenseControl {
    /// Detections of tick `tick`: decide and answer with a [`Command`](crate::Command).
    Sense = 0,
    /// The processes are shutting down: leave cleanly.
    Stop = 1,
}

/// Header of a detection sample; the payload is a slice of [`Detection`].
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::DetectionHeader")]
pub struct DetectionHeader {
    pub run: u64,
    pub tick: u64,
    /// S_i(k), the range the radar sensed with (after clamping to [0, S_u]).
    pub range_km: f64,
    /// A [`SenseControl`] as u32 (plain data: an enum's invalid bit pattern
    /// must never be readable from shared memory).
    pub control: u32,
    pub _reserved: u32,
}

impl SenseControl {
    pub const ALL: [SenseControl; 2] = [Self::Sense, Self::Stop];

    /// Its name in `swarm protocol --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sense => "sense",
            Self::Stop => "stop",
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }
}

impl DetectionHeader {
    pub fn control(&self) -> Option<SenseControl> {
        SenseControl::ALL
            .into_iter()
            .find(|c| c.code() == self.control)
    }
}

/// One detected robot: a noisy relative position R_ji = u_j − u_i + n_R.
/// Deliberately carries no id: the radar cannot identify robots.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Detection")]
pub struct Detection {
    pub relative_km: Vec3,
}

/// Header of a robot's inbox sample (`robot/{id}/inbox`, only in a run with
/// `[radio]`): the messages it hears at tick `tick`, published just before
/// that tick's detections. The payload is bytes: `messages` records, each
/// a [`MessageHeader`] then its `len` bytes of payload, padded with zeros
/// to a multiple of 8 bytes (see [`inbox`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::InboxHeader")]
pub struct InboxHeader {
    pub run: u64,
    pub tick: u64,
    pub messages: u32,
    pub _reserved: u32,
}

/// One message heard, as a record of an inbox sample.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::MessageHeader")]
pub struct MessageHeader {
    /// The sender's id, stamped by the medium.
    pub sender: u32,
    /// Bytes of payload that follow this header.
    pub len: u32,
    /// The tick the sender sent it at.
    pub sent_tick: u64,
    /// Where the sender seemed to be, relative to the receiver, at the
    /// tick heard (km; noisy like a detection).
    pub relative_km: Vec3,
}

/// The inbox's byte layout: records of a [`MessageHeader`] and its payload.
pub mod inbox {
    use super::MessageHeader;

    /// A record's header in bytes.
    pub const HEADER_BYTES: usize = size_of::<MessageHeader>();

    /// Bytes a record of `len` bytes of payload takes (8-aligned, so every
    /// header lies aligned in the sample).
    pub const fn record_bytes(len: usize) -> usize {
        HEADER_BYTES + len.div_ceil(8) * 8
    }

    /// Appends one record to `out`.
    pub fn push(out: &mut Vec<u8>, header: &MessageHeader, payload: &[u8]) {
        out.extend_from_slice(&header.sender.to_ne_bytes());
        out.extend_from_slice(&header.len.to_ne_bytes());
        out.extend_from_slice(&header.sent_tick.to_ne_bytes());
        for x in header.relative_km {
            out.extend_from_slice(&x.to_ne_bytes());
        }
        out.extend_from_slice(payload);
        out.resize(
            out.len() + record_bytes(payload.len()) - HEADER_BYTES - payload.len(),
            0,
        );
    }

    /// The records of an inbox's bytes, in order; a record cut short ends
    /// the reading.
    pub fn records(bytes: &[u8]) -> impl Iterator<Item = (MessageHeader, &[u8])> {
        let mut at = 0;
        std::iter::from_fn(move || {
            let head = bytes.get(at..at + HEADER_BYTES)?;
            let u32_at = |i: usize| u32::from_ne_bytes(head[i..i + 4].try_into().expect("4"));
            let f64_at = |i: usize| f64::from_ne_bytes(head[i..i + 8].try_into().expect("8"));
            let header = MessageHeader {
                sender: u32_at(0),
                len: u32_at(4),
                sent_tick: u64::from_ne_bytes(head[8..16].try_into().expect("8")),
                relative_km: [f64_at(16), f64_at(24), f64_at(32)],
            };
            let start = at + HEADER_BYTES;
            let payload = bytes.get(start..start + header.len as usize)?;
            at += record_bytes(payload.len());
            Some((header, payload))
        })
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn records_read_back_as_written_each_header_aligned() {
            let mut out = Vec::new();
            let a = MessageHeader {
                sender: 3,
                len: 5,
                sent_tick: 9,
                relative_km: [1.0, -2.0, 0.5],
            };
            let b = MessageHeader {
                sender: 7,
                len: 0,
                ..a
            };
            push(&mut out, &a, b"hello");
            assert_eq!(out.len(), 48);
            push(&mut out, &b, b"");
            let got: Vec<(MessageHeader, Vec<u8>)> =
                records(&out).map(|(h, p)| (h, p.to_vec())).collect();
            assert_eq!(got, [(a, b"hello".to_vec()), (b, Vec::new())]);
            // A cut record is not read.
            assert_eq!(records(&out[..50]).count(), 1);
        }
    }
}

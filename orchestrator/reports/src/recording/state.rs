//! `/state`, the exact ground truth of each tick, in a compact binary
//! encoding Foxglove reads without a plugin: CDR (little-endian, XCDR1)
//! with its OMG IDL schema in the file. 40 bytes per robot, against
//! some 150 as JSON; [`decode`] gives back every bit.

use super::cdr::{Reader, Writer};
use super::{RecordedFrame, RecordedRobot};

pub const ENCODING: &str = "cdr";
pub const SCHEMA_ENCODING: &str = "omgidl";
pub const SCHEMA_NAME: &str = "swarm::RobotStates";

/// The schema as the file carries it.
pub const IDL: &str = "\
module swarm {
  // One robot at a tick: where it is, its radar range, alive or destroyed.
  struct RobotState {
    double position_km[3];
    double range_km;
    uint32 id;
    boolean alive;
  };
  // Every robot of the run, dead ones too, by id.
  struct RobotStates {
    uint64 tick;
    sequence<RobotState> robots;
  };
};
";

/// The CDR bytes of one frame.
pub fn encode(frame: &RecordedFrame) -> Vec<u8> {
    let mut w = Writer::with_capacity(12 + 48 * frame.robots.len());
    w.u64(frame.tick);
    w.u32(frame.robots.len() as u32);
    for r in &frame.robots {
        for v in r.position_km {
            w.f64(v);
        }
        w.f64(r.range_km);
        w.u32(r.id);
        w.bool(r.alive);
    }
    w.0
}

/// A frame back from its CDR bytes; the error says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<RecordedFrame, String> {
    let mut r = Reader::new(bytes)?;
    let tick = r.u64()?;
    // A robot takes at least 37 bytes.
    let n = r.len(37)?;
    let mut robots = Vec::with_capacity(n);
    for _ in 0..n {
        let position_km = [r.f64()?, r.f64()?, r.f64()?];
        let range_km = r.f64()?;
        let id = r.u32()?;
        let alive = r.bool()?;
        robots.push(RecordedRobot {
            id,
            position_km,
            range_km,
            alive,
        });
    }
    r.end()?;
    Ok(RecordedFrame { tick, robots })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame() -> RecordedFrame {
        RecordedFrame {
            tick: 7,
            robots: vec![
                RecordedRobot {
                    id: 1,
                    position_km: [1.5, -0.0, f64::MIN_POSITIVE],
                    range_km: 5.0,
                    alive: true,
                },
                RecordedRobot {
                    id: 2,
                    position_km: [1e300, 2.0, 3.0],
                    range_km: 50.0,
                    alive: false,
                },
            ],
        }
    }

    #[test]
    fn a_frame_comes_back_bit_for_bit() {
        let f = frame();
        let bytes = encode(&f);
        // header 4, tick 8, length 4, pad 4, then per robot 4 doubles, id 4,
        // alive 1 (and 3 of padding before the next robot's doubles).
        assert_eq!(bytes.len(), 4 + 8 + 4 + 4 + (32 + 4 + 1 + 3) + (32 + 4 + 1));
        let back = decode(&bytes).unwrap();
        assert_eq!(back, f);
        assert_eq!(back.robots[0].position_km[1].to_bits(), (-0.0f64).to_bits());
    }

    #[test]
    fn bad_bytes_are_refused_saying_why() {
        let bytes = encode(&frame());
        assert!(
            decode(&bytes[..bytes.len() - 1])
                .unwrap_err()
                .contains("truncated")
        );
        assert!(decode(b"{\"tick\":1}").unwrap_err().contains("header"));
        let mut extra = bytes.clone();
        extra.push(0);
        assert!(decode(&extra).unwrap_err().contains("left over"));
    }
}

//! `/state`, the exact ground truth of each tick, in a compact binary
//! encoding Foxglove reads without a plugin: CDR (little-endian, XCDR1)
//! with its OMG IDL schema in the file. 40 bytes per robot, against
//! some 150 as JSON; [`decode`] gives back every bit.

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

/// CDR_LE's encapsulation header; alignment counts from after it.
const HEADER: [u8; 4] = [0, 1, 0, 0];

struct Writer(Vec<u8>);

impl Writer {
    fn align(&mut self, n: usize) {
        while !(self.0.len() - HEADER.len()).is_multiple_of(n) {
            self.0.push(0);
        }
    }
    fn u32(&mut self, v: u32) {
        self.align(4);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn u64(&mut self, v: u64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
    fn f64(&mut self, v: f64) {
        self.align(8);
        self.0.extend_from_slice(&v.to_le_bytes());
    }
}

/// The CDR bytes of one frame.
pub fn encode(frame: &RecordedFrame) -> Vec<u8> {
    let mut w = Writer(Vec::with_capacity(16 + 48 * frame.robots.len()));
    w.0.extend_from_slice(&HEADER);
    w.u64(frame.tick);
    w.u32(frame.robots.len() as u32);
    for r in &frame.robots {
        for v in r.position_km {
            w.f64(v);
        }
        w.f64(r.range_km);
        w.u32(r.id);
        w.0.push(u8::from(r.alive));
    }
    w.0
}

struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl Reader<'_> {
    fn take(&mut self, align: usize, n: usize) -> Result<&[u8], String> {
        let body = self.at - HEADER.len();
        self.at += (align - body % align) % align;
        let end = self.at + n;
        let slice = self
            .bytes
            .get(self.at..end)
            .ok_or_else(|| format!("truncated at byte {}", self.at))?;
        self.at = end;
        Ok(slice)
    }
    fn u32(&mut self) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, 4)?.try_into().unwrap()))
    }
    fn u64(&mut self) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, 8)?.try_into().unwrap()))
    }
    fn f64(&mut self) -> Result<f64, String> {
        Ok(f64::from_le_bytes(self.take(8, 8)?.try_into().unwrap()))
    }
    fn bool(&mut self) -> Result<bool, String> {
        match self.take(1, 1)?[0] {
            0 => Ok(false),
            1 => Ok(true),
            b => Err(format!("boolean byte {b} at {}", self.at - 1)),
        }
    }
}

/// A frame back from its CDR bytes; the error says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<RecordedFrame, String> {
    if bytes.get(..4) != Some(&HEADER[..]) {
        return Err("not little-endian CDR (bad encapsulation header)".into());
    }
    let mut r = Reader { bytes, at: 4 };
    let tick = r.u64()?;
    let n = r.u32()? as usize;
    if n > bytes.len() / 37 {
        return Err(format!("{n} robots cannot fit in {} bytes", bytes.len()));
    }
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
    if r.at != bytes.len() {
        return Err(format!("{} bytes left over", bytes.len() - r.at));
    }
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

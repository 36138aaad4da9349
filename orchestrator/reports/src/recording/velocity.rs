//! `/velocity`: the velocity the world applied to each robot over each
//! step (as `velocity.csv`), in CDR with its IDL schema like `/state`:
//! 32 bytes a robot, every bit kept. Logged at tick k (time k·dt) for the
//! step k → k+1, once frame k+1 has come. A topic of its own rather than a
//! field of `/state`: `/state` at tick k is the state at k, which a step
//! not yet taken cannot be part of, and recordings made before keep
//! reading as they did. Foxglove plots robot 3's x velocity as
//! `/velocity.robots[:]{id==3}.vx_km_s`.

use swarm_results::VelocityRow;

use super::cdr::{Reader, Writer};

pub const SCHEMA_NAME: &str = "swarm::RobotVelocities";

/// The schema as the file carries it.
pub const IDL: &str = "\
module swarm {
  // One robot's velocity over the step from this tick to the next, as the
  // world applied it (km/s).
  struct RobotVelocity {
    uint32 id;
    double vx_km_s;
    double vy_km_s;
    double vz_km_s;
  };
  // Every robot alive at the tick, by id.
  struct RobotVelocities {
    uint64 tick;
    sequence<RobotVelocity> robots;
  };
};
";

/// The CDR bytes of one tick's rows (all of tick `tick`).
pub fn encode(tick: u64, rows: &[VelocityRow]) -> Vec<u8> {
    let mut w = Writer::with_capacity(12 + 32 * rows.len());
    w.u64(tick);
    w.u32(rows.len() as u32);
    for r in rows {
        w.u32(r.robot);
        for v in r.velocity_km_s() {
            w.f64(v);
        }
    }
    w.0
}

/// A tick's rows back from their CDR bytes; the error says what is wrong.
pub fn decode(bytes: &[u8]) -> Result<Vec<VelocityRow>, String> {
    let mut r = Reader::new(bytes)?;
    let tick = r.u64()?;
    let n = r.len(28)?;
    let mut rows = Vec::with_capacity(n);
    for _ in 0..n {
        let robot = r.u32()?;
        rows.push(VelocityRow::new(
            tick,
            robot,
            [r.f64()?, r.f64()?, r.f64()?],
        ));
    }
    r.end()?;
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_tick_comes_back_bit_for_bit_and_bad_bytes_are_named() {
        let rows = [
            VelocityRow::new(4, 1, [0.1, -0.0, f64::MIN_POSITIVE]),
            VelocityRow::new(4, 3, [0.2, 1e300, -0.05]),
        ];
        let bytes = encode(4, &rows);
        // header 4, tick 8, length 4, then per robot its id and (but the
        // first, which the length aligns) 4 of padding, 3 doubles.
        assert_eq!(bytes.len(), 4 + 8 + 4 + (4 + 24) + (4 + 4 + 24));
        let back = decode(&bytes).unwrap();
        assert_eq!(back, rows);
        assert_eq!(back[0].vy_km_s.to_bits(), (-0.0f64).to_bits());
        assert_eq!(decode(&encode(9, &[])).unwrap(), []);
        assert!(
            decode(&bytes[..bytes.len() - 3])
                .unwrap_err()
                .contains("truncated")
        );
        assert!(decode(b"{}").unwrap_err().contains("header"));
    }
}

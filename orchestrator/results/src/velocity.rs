//! `velocity.csv`: the velocity the world applied to each robot over each
//! step, `tick,robot,vx_km_s,vy_km_s,vz_km_s`. Row (k, i) is robot i's
//! velocity over the step k → k+1, after the world's corrections (NaN as
//! zero, over-speed scaled to Ms, the late policy, the anchor still), so
//! that u(k+1) = u(k) + v·dt + noise; a row for every robot alive at tick
//! k, and none for the final tick (no step follows it). Velocities are
//! written exactly (the shortest decimal that reads back as the same
//! number), so the same run gives the same bytes.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::ResultsError;
use crate::csv_io::{self, CsvRow, RowWriter};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct VelocityRow {
    /// k: the step is k → k+1.
    pub tick: u64,
    pub robot: u32,
    pub vx_km_s: f64,
    pub vy_km_s: f64,
    pub vz_km_s: f64,
}

impl CsvRow for VelocityRow {
    const HEADER: &'static [&'static str] = &["tick", "robot", "vx_km_s", "vy_km_s", "vz_km_s"];
}

impl VelocityRow {
    pub fn new(tick: u64, robot: u32, [vx_km_s, vy_km_s, vz_km_s]: [f64; 3]) -> Self {
        Self {
            tick,
            robot,
            vx_km_s,
            vy_km_s,
            vz_km_s,
        }
    }

    pub fn velocity_km_s(&self) -> [f64; 3] {
        [self.vx_km_s, self.vy_km_s, self.vz_km_s]
    }
}

/// Writes velocity rows as ticks arrive.
pub type VelocityWriter<W> = RowWriter<VelocityRow, W>;

/// Reads a velocity file; (tick, robot) must increase.
pub fn read(path: &Path) -> Result<Vec<VelocityRow>, ResultsError> {
    let key = |r: &VelocityRow| (r.tick, r.robot);
    csv_io::read_rows_in_order(path, key, true, "rows must go by tick, then robot")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn velocities_are_written_exactly_and_read_back_bit_for_bit() {
        let rows = [
            VelocityRow::new(0, 1, [0.1 + 0.2, -0.0, 0.2]),
            VelocityRow::new(0, 3, [1.0 / 3.0, 1e-300, -0.05]),
            VelocityRow::new(1, 1, [0.0, 0.0, 0.0]),
        ];
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("velocity.csv");
        let mut w = VelocityWriter::new(&path, Vec::new()).unwrap();
        for r in &rows {
            w.write(r).unwrap();
        }
        let text = String::from_utf8(w.into_inner().unwrap()).unwrap();
        assert_eq!(
            text.lines().take(2).collect::<Vec<_>>(),
            [
                "tick,robot,vx_km_s,vy_km_s,vz_km_s",
                "0,1,0.30000000000000004,-0.0,0.2"
            ]
        );
        std::fs::write(&path, &text).unwrap();
        let back = read(&path).unwrap();
        assert_eq!(back, rows);
        assert_eq!(back[0].vy_km_s.to_bits(), (-0.0f64).to_bits());
        std::fs::write(&path, text.replace("1,1,0.0", "0,1,0.0")).unwrap();
        assert!(read(&path).unwrap_err().to_string().contains("by tick"));
    }
}

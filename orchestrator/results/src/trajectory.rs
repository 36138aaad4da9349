//! `trajectory.csv`: every robot's true state at every tick,
//! `tick,robot,x_km,y_km,z_km,range_km,alive`, positions and ranges at a
//! fixed 1e-9 km (so the same run gives the same bytes), `alive` 0 or 1.

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use swarm_model::Body;

use crate::ResultsError;
use crate::csv_io::{self, CsvRow, RowWriter};

/// One row: robot `robot` at tick `tick`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct TrajectoryRow {
    pub tick: u64,
    pub robot: u32,
    #[serde(serialize_with = "fixed_nano")]
    pub x_km: f64,
    #[serde(serialize_with = "fixed_nano")]
    pub y_km: f64,
    #[serde(serialize_with = "fixed_nano")]
    pub z_km: f64,
    #[serde(serialize_with = "fixed_nano")]
    pub range_km: f64,
    #[serde(with = "zero_one")]
    pub alive: bool,
}

impl CsvRow for TrajectoryRow {
    const HEADER: &'static [&'static str] =
        &["tick", "robot", "x_km", "y_km", "z_km", "range_km", "alive"];
}

impl TrajectoryRow {
    /// Robot `index + 1`'s row at `tick`.
    pub fn of(tick: u64, index: usize, body: &Body) -> Self {
        let [x_km, y_km, z_km] = body.position.to_array();
        Self {
            tick,
            robot: index as u32 + 1,
            x_km,
            y_km,
            z_km,
            range_km: body.range_km,
            alive: body.is_alive(),
        }
    }

    pub fn position_km(&self) -> [f64; 3] {
        [self.x_km, self.y_km, self.z_km]
    }
}

fn fixed_nano<S: Serializer>(value: &f64, s: S) -> Result<S::Ok, S::Error> {
    s.collect_str(&format_args!("{value:.9}"))
}

mod zero_one {
    use super::*;

    pub fn serialize<S: Serializer>(value: &bool, s: S) -> Result<S::Ok, S::Error> {
        s.serialize_u8(u8::from(*value))
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<bool, D::Error> {
        match u8::deserialize(d)? {
            0 => Ok(false),
            1 => Ok(true),
            other => Err(serde::de::Error::custom(format!(
                "alive is {other}, not 0 or 1"
            ))),
        }
    }
}

/// Writes trajectory rows as ticks arrive.
pub type TrajectoryWriter<W> = RowWriter<TrajectoryRow, W>;

impl<W: Write> RowWriter<TrajectoryRow, W> {
    /// Every robot's row at `tick` (index = id − 1).
    pub fn write_tick(&mut self, tick: u64, bodies: &[Body]) -> Result<(), ResultsError> {
        for (index, body) in bodies.iter().enumerate() {
            self.write(&TrajectoryRow::of(tick, index, body))?;
        }
        Ok(())
    }
}

/// Reads a trajectory; ticks must increase for each robot.
pub fn read(path: &Path) -> Result<Vec<TrajectoryRow>, ResultsError> {
    let rows: Vec<TrajectoryRow> = csv_io::read_rows(path)?;
    let mut last_tick = std::collections::BTreeMap::new();
    for (line, row) in (2u64..).zip(&rows) {
        for (name, value) in [
            ("x_km", row.x_km),
            ("y_km", row.y_km),
            ("z_km", row.z_km),
            ("range_km", row.range_km),
        ] {
            if !value.is_finite() {
                return Err(ResultsError::BadRow {
                    path: path.to_path_buf(),
                    row: line,
                    reason: format!("{name} is {value}, not a finite number"),
                });
            }
        }
        if last_tick
            .insert(row.robot, row.tick)
            .is_some_and(|previous| previous >= row.tick)
        {
            return Err(ResultsError::BadRow {
                path: path.to_path_buf(),
                row: line,
                reason: "ticks of a robot must increase".into(),
            });
        }
    }
    if rows.is_empty() {
        return Err(ResultsError::bad_file(path, "no rows"));
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::{DVec3, DeathCause};

    fn written(ticks: &[(u64, Vec<Body>)]) -> String {
        let mut w = TrajectoryWriter::new(Path::new("t.csv"), Vec::new()).unwrap();
        for (tick, bodies) in ticks {
            w.write_tick(*tick, bodies).unwrap();
        }
        String::from_utf8(w.into_inner().unwrap()).unwrap()
    }

    #[test]
    fn rows_are_fixed_precision_one_per_robot_and_tick() {
        let b = Body::new(DVec3::new(1.0, 2.5, -3.0), 5.0);
        let mut dead = b;
        dead.destroy(DeathCause::Random);
        let csv = written(&[(0, vec![b, b]), (1, vec![b, dead])]);
        assert_eq!(
            csv,
            "tick,robot,x_km,y_km,z_km,range_km,alive\n\
             0,1,1.000000000,2.500000000,-3.000000000,5.000000000,1\n\
             0,2,1.000000000,2.500000000,-3.000000000,5.000000000,1\n\
             1,1,1.000000000,2.500000000,-3.000000000,5.000000000,1\n\
             1,2,1.000000000,2.500000000,-3.000000000,5.000000000,0\n"
        );
    }

    #[test]
    fn rows_read_back_to_the_written_precision() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trajectory.csv");
        let b = Body::new(DVec3::new(1.0 / 3.0, 2.0, 0.1 + 0.2), 7.25);
        std::fs::write(&path, written(&[(0, vec![b]), (4, vec![b])])).unwrap();
        let rows = read(&path).unwrap();
        assert_eq!(rows.len(), 2);
        assert_eq!(rows[1].tick, 4);
        assert_eq!(rows[0].x_km, 0.333333333);
        assert_eq!(rows[0].z_km, 0.3);
        assert!(rows[0].alive);
    }

    #[test]
    fn garbled_truncated_or_disordered_rows_are_named_with_their_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("trajectory.csv");
        let header = "tick,robot,x_km,y_km,z_km,range_km,alive\n";
        let good = "0,1,0,0,0,5,1\n";
        let cases = [
            (format!("{header}{good}0,2,x,0,0,5,1\n"), "bad row 3"),
            (format!("{header}{good}1,1,0,0\n"), "bad row 3"),
            (format!("{header}{good}0,1,0,0,0,5,1\n"), "must increase"),
            (format!("{header}{good}1,1,0,0,0,5,2\n"), "not 0 or 1"),
            (format!("{header}{good}1,1,0,inf,0,5,1\n"), "finite"),
            (header.to_string(), "no rows"),
            (String::new(), "empty"),
        ];
        for (text, needle) in cases {
            std::fs::write(&path, &text).unwrap();
            let err = read(&path).unwrap_err().to_string();
            assert!(
                err.contains(needle) && err.contains("trajectory.csv"),
                "{text:?}: {err}"
            );
        }
    }
}

//! What a run writes: `summary.json` and `trajectory.csv` in `--out DIR`.
//! Files are written to a temporary name and renamed, so a reader (or an
//! interrupted run) never sees half a file.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};

use crate::score::{Frame, Summary};

#[derive(Debug, thiserror::Error)]
#[error("cannot write {path}: {source}")]
pub struct OutputError {
    pub path: PathBuf,
    pub source: std::io::Error,
}

/// The trajectory as CSV: `tick,robot,x_km,y_km,z_km,range_km,alive`.
/// Fixed precision (1 µm, 1e-9 km), so the same run gives the same bytes.
pub fn trajectory_csv(frames: &[Frame]) -> String {
    let robots = frames.first().map_or(0, |f| f.bodies.len());
    let mut out = String::with_capacity(64 * robots * frames.len() + 64);
    out.push_str("tick,robot,x_km,y_km,z_km,range_km,alive\n");
    for frame in frames {
        for (index, b) in frame.bodies.iter().enumerate() {
            let [x, y, z] = b.position_km;
            let _ = writeln!(
                out,
                "{},{},{x:.9},{y:.9},{z:.9},{:.9},{}",
                frame.tick,
                index + 1,
                b.range_km,
                u8::from(b.is_alive())
            );
        }
    }
    out
}

pub fn summary_json(summary: &Summary) -> String {
    let mut text = serde_json::to_string_pretty(summary).expect("a summary always serialises");
    text.push('\n');
    text
}

/// Checks up front that `dir` can be written to, creating it if needed, so
/// a bad `--out` is refused before anything starts.
pub fn prepare_dir(dir: &Path) -> Result<(), OutputError> {
    let err = |source| OutputError {
        path: dir.to_path_buf(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    let probe = dir.join(".swarm-write-test");
    std::fs::write(&probe, b"").map_err(err)?;
    std::fs::remove_file(&probe).map_err(err)?;
    Ok(())
}

/// Writes `contents` to `dir/name` atomically.
pub fn write_file(dir: &Path, name: &str, contents: &str) -> Result<PathBuf, OutputError> {
    let path = dir.join(name);
    let tmp = dir.join(format!(".{name}.tmp"));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(contents.as_bytes())?;
        f.sync_all()?;
        std::fs::rename(&tmp, &path)
    })();
    result.map_err(|source| OutputError {
        path: path.clone(),
        source,
    })?;
    Ok(path)
}

/// Writes a run's files into `dir`.
pub fn write_run(dir: &Path, summary: &Summary, frames: &[Frame]) -> Result<(), OutputError> {
    write_file(dir, "trajectory.csv", &trajectory_csv(frames))?;
    let timeline = crate::connectivity::timeline(frames);
    write_file(
        dir,
        "connectivity.csv",
        &crate::connectivity::connectivity_csv(&timeline),
    )?;
    write_file(dir, "summary.json", &summary_json(summary))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::{BodyState, RunStatus};

    #[test]
    fn csv_has_one_row_per_robot_and_tick() {
        let b = BodyState {
            position_km: [1.0, 2.5, -3.0],
            range_km: 5.0,
            alive: 1,
            nonfinite_commands: 0,
            overspeed_commands: 0,
            invalid_range_commands: 0,
            wrong_tick_commands: 0,
            flood_commands: 0,
            death_cause: 0,
            _reserved: 0,
        };
        let frames = vec![
            Frame {
                tick: 0,
                published_ns: 0,
                no_cut_vertex: 0,
                status: RunStatus::Running,
                bodies: vec![b, b],
            },
            Frame {
                tick: 1,
                published_ns: 0,
                no_cut_vertex: 0,
                status: RunStatus::Horizon,
                bodies: vec![b, BodyState { alive: 0, ..b }],
            },
        ];
        let csv = trajectory_csv(&frames);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 5);
        assert_eq!(lines[0], "tick,robot,x_km,y_km,z_km,range_km,alive");
        assert_eq!(
            lines[4],
            "1,2,1.000000000,2.500000000,-3.000000000,5.000000000,0"
        );
    }
}

//! MCAP recordings, torn, bit-flipped, spliced or noise, given to the
//! reader `swarm replay` uses (in process) and to `swarm replay` itself
//! (a few cases): nothing panics, a refusal names the file, and a file
//! still read gives back frames.

use std::path::Path;

use proptest::prelude::*;
use swarm_reports::recording::read;

use crate::budget::cases;
use crate::garbage::mangled;
use crate::harness::{self, SWARM};
use crate::made::{LIMIT, made, run_bounded};

fn recording_seeds() -> Vec<Vec<u8>> {
    let json_era = Path::new(env!("CARGO_MANIFEST_DIR")).join("../tests/fixtures/json-era.mcap");
    vec![
        std::fs::read(&made().recording).unwrap(),
        std::fs::read(json_era).unwrap(),
    ]
}

fn written(bytes: &[u8]) -> (tempfile::TempDir, std::path::PathBuf) {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("fuzzed.mcap");
    std::fs::write(&path, bytes).unwrap();
    (dir, path)
}

proptest! {
    #![proptest_config(cases(500))]

    #[test]
    fn mangled_recordings_are_read_or_refused_naming_the_file(bytes in mangled(recording_seeds())) {
        let (_dir, path) = written(&bytes);
        match read(&path) {
            Ok(recording) => prop_assert!(!recording.frames.is_empty()),
            Err(e) => {
                let text = e.to_string();
                prop_assert!(text.contains(&path.display().to_string()), "{text}");
            }
        }
    }
}

proptest! {
    #![proptest_config(cases(6))]

    #[test]
    fn swarm_replay_of_a_mangled_recording_exits_0_or_2_naming_it(bytes in mangled(recording_seeds())) {
        let (dir, path) = written(&bytes);
        let trajectory = dir.path().join("trajectory.csv");
        let mut c = harness::command(SWARM);
        c.arg("replay").arg(&path).arg("--json").arg("--trajectory").arg(&trajectory);
        let out = run_bounded(c, LIMIT);
        let stderr = harness::stderr(&out);
        match out.status.code() {
            Some(0) => prop_assert!(trajectory.is_file(), "{stderr}"),
            Some(2) => prop_assert!(stderr.contains(&path.display().to_string()), "{stderr}"),
            other => prop_assert!(false, "exit {other:?}: {stderr}"),
        }
    }
}

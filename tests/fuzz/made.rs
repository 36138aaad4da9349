//! Real inputs to mangle, made once per test process by the real binary:
//! a campaign folder (whole, and as two shards) and a run's `--out`
//! folder with its recording. And a bounded way to run `swarm`.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

use crate::harness::{self, SWARM};

pub struct Made {
    _dir: tempfile::TempDir,
    /// The campaign run whole, and its two shards.
    pub whole: PathBuf,
    pub shards: [PathBuf; 2],
    /// A run's `--out` folder and its `--record` file.
    pub run: PathBuf,
    pub recording: PathBuf,
}

pub fn seed_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fuzz/seeds")
        .join(name)
}

/// Runs `command` with its output in files, killing it and failing the
/// test if it is still running after `limit` (a hang: the limit is
/// generous, never a timing assertion).
pub fn run_bounded(mut command: Command, limit: Duration) -> Output {
    let out = tempfile::tempfile().unwrap();
    let err = tempfile::tempfile().unwrap();
    command
        .stdout(out.try_clone().unwrap())
        .stderr(err.try_clone().unwrap());
    let mut child = command.spawn().expect("swarm starts");
    let began = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if began.elapsed() > limit {
            let _ = child.kill();
            let _ = child.wait();
            panic!("hung: still running after {limit:?}: {command:?}");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let read = |mut f: std::fs::File| {
        use std::io::{Read, Seek};
        let mut bytes = Vec::new();
        f.rewind().unwrap();
        f.read_to_end(&mut bytes).unwrap();
        bytes
    };
    Output {
        status,
        stdout: read(out),
        stderr: read(err),
    }
}

pub const LIMIT: Duration = Duration::from_secs(120);

fn succeed(command: Command) {
    let out = run_bounded(command, LIMIT);
    assert!(out.status.success(), "{}", harness::stderr(&out));
}

pub fn made() -> &'static Made {
    static MADE: OnceLock<Made> = OnceLock::new();
    MADE.get_or_init(|| {
        let dir = tempfile::Builder::new()
            .prefix("swarm-fuzz-made-")
            .tempdir()
            .unwrap();
        let campaign = seed_path("campaign.toml");
        let whole = dir.path().join("whole");
        let shards = [dir.path().join("shard1"), dir.path().join("shard2")];
        let mut c = harness::command(SWARM);
        c.arg("campaign").arg(&campaign).arg("--out").arg(&whole);
        succeed(c);
        for (i, shard) in (1..).zip(&shards) {
            let mut c = harness::command(SWARM);
            c.arg("campaign")
                .arg(&campaign)
                .arg("--out")
                .arg(shard)
                .arg("--shard")
                .arg(format!("{i}/2"));
            succeed(c);
        }
        let run = dir.path().join("run");
        let recording = dir.path().join("run.mcap");
        let tag = harness::fresh_tag("fuzzmade");
        let mut c = harness::swarm(
            &tag,
            &["run", "--set", "robots=5", "--set", "max_time_s=40"],
        );
        c.arg("--out").arg(&run).arg("--record").arg(&recording);
        succeed(c);
        Made {
            _dir: dir,
            whole,
            shards,
            run,
            recording,
        }
    })
}

/// A copy of a folder's files (not recursive), into `to`.
pub fn copy_folder(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap().filter_map(Result::ok) {
        if entry.path().is_file() {
            std::fs::copy(entry.path(), to.join(entry.file_name())).unwrap();
        }
    }
}

/// Every file of a folder (not recursive) with its bytes, sorted by name.
pub fn snapshot(dir: &Path) -> Vec<(std::ffi::OsString, Vec<u8>)> {
    let mut files: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.path().is_file())
        .map(|e| (e.file_name(), std::fs::read(e.path()).unwrap()))
        .collect();
    files.sort();
    files
}

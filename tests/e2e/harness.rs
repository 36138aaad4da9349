//! The end-to-end harness: runs the real `swarm` binary, each run in its own
//! iceoryx2 domain (tagged so that its leftovers can be found), waits for
//! conditions with deadlines, and never asserts a run time.

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

pub const SWARM: &str = env!("CARGO_BIN_EXE_swarm");

/// A fresh tag for one run of one test: names the run's domain.
pub fn fresh_tag(test: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let short: String = test
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .take(4)
        .collect();
    format!("{}{n:x}", short.to_lowercase())
}

pub fn scenario_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../scenarios")
        .join(name)
}

pub fn fixture_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../tests/fixtures")
        .join(name)
}

/// A scratch folder removed on drop.
pub struct TempDir(pub PathBuf);

impl TempDir {
    pub fn new(test: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("swarm-e2e-{}", fresh_tag(test)));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        Self(dir)
    }

    pub fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// `swarm` with the given arguments and a domain tag.
pub fn swarm(tag: &str, args: &[&str]) -> Command {
    let mut c = Command::new(SWARM);
    c.args(args)
        .arg("--domain-tag")
        .arg(tag)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    c
}

/// Runs `swarm run ...` to the end and checks it left nothing behind.
pub fn run_swarm(test: &str, args: &[&str]) -> Output {
    let tag = fresh_tag(test);
    let out = swarm(&tag, args).output().expect("swarm starts");
    assert_clean(&tag);
    out
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn json_of(o: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON object ({e}): {text:?}\nstderr: {}",
            stderr(o)
        )
    })
}

/// Live processes of the tagged runs (their command lines name the domain).
pub fn processes_with(tag: &str) -> Vec<(u32, String)> {
    swarm_engine::procs::in_domains(tag)
        .into_iter()
        .map(|p| (p.pid, p.cmdline))
        .collect()
}

/// iceoryx2 files of the tagged domain(s): shared memory in /dev/shm and
/// root folders under the temp dir.
pub fn leftovers_of(tag: &str) -> Vec<PathBuf> {
    let mut found = Vec::new();
    for dir in [
        PathBuf::from("/dev/shm"),
        std::env::temp_dir().join("swarm"),
    ] {
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for e in entries.filter_map(Result::ok) {
                if swarm_protocol::domain::has_tag(&e.file_name().to_string_lossy(), tag) {
                    found.push(e.path());
                }
            }
        }
    }
    found
}

/// No process of the run is alive and none of its files remain.
pub fn assert_clean(tag: &str) {
    // Children are reaped before the orchestrator exits; allow the kernel a
    // moment to finish tearing down processes killed by their parent's death.
    let procs = wait_for(Duration::from_secs(5), || {
        let p = processes_with(tag);
        p.is_empty().then_some(()).ok_or(p)
    });
    if let Err(p) = procs {
        panic!("processes of run {tag} survived it: {p:?}");
    }
    let files = leftovers_of(tag);
    assert!(files.is_empty(), "run {tag} left files behind: {files:?}");
}

/// Polls `f` until it returns Ok or `deadline` passes; returns the last Err.
pub fn wait_for<T, E>(deadline: Duration, mut f: impl FnMut() -> Result<T, E>) -> Result<T, E> {
    let end = Instant::now() + deadline;
    loop {
        match f() {
            Ok(v) => return Ok(v),
            Err(e) if Instant::now() >= end => return Err(e),
            Err(_) => std::thread::sleep(Duration::from_millis(10)),
        }
    }
}

/// Waits for a child with a deadline; kills it and fails the test if it hangs.
pub fn wait_with_deadline(mut child: Child, deadline: Duration) -> Output {
    let end = Instant::now() + deadline;
    loop {
        if child.try_wait().unwrap().is_some() {
            return child.wait_with_output().unwrap();
        }
        if Instant::now() >= end {
            let _ = child.kill();
            let out = child.wait_with_output().unwrap();
            panic!(
                "swarm did not finish within {deadline:?}; stderr: {}",
                stderr(&out)
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

/// The pid of robot `id` of the tagged run, once it is running.
pub fn robot_pid(tag: &str, id: u32) -> u32 {
    let needle = format!(" --id {id} ");
    wait_for(Duration::from_secs(20), || {
        processes_with(tag)
            .into_iter()
            .find(|(_, cmd)| cmd.starts_with("robot-agent ") && cmd.contains(&needle))
            .map(|(pid, _)| pid)
            .ok_or(())
    })
    .unwrap_or_else(|_| panic!("robot {id} of {tag} never appeared"))
}

/// A summary without the fields that measure the machine, not the run.
pub fn deterministic_part(summary: &serde_json::Value) -> serde_json::Value {
    let mut s = summary.clone();
    let obj = s.as_object_mut().unwrap();
    obj.remove("wall_s");
    obj.remove("startup_s");
    s
}

/// Sends a signal by name (`KILL`, `TERM`, `INT`) with kill(1).
pub fn send(signal: &str, pid: u32) {
    let status = Command::new("kill")
        .args([&format!("-{signal}"), &pid.to_string()])
        .status()
        .unwrap();
    assert!(status.success(), "kill -{signal} {pid} failed");
}

/// Live children of `parent`, with their command lines.
pub fn children_of(parent: u32) -> Vec<(u32, String)> {
    swarm_engine::procs::processes()
        .into_iter()
        .filter(|p| swarm_engine::procs::parent_of(p.pid) == Some(parent))
        .map(|p| (p.pid, p.cmdline))
        .collect()
}

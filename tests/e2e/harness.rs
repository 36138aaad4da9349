//! The end-to-end harness: runs the real `swarm` binary, each run in its own
//! iceoryx2 domain (tagged so that its leftovers can be found), waits for
//! conditions with deadlines, and never asserts a run time.
//!
//! Safe when tests run as separate processes (`cargo nextest run`) as well
//! as threads of one (`cargo test`): a tag holds the test process's pid, a
//! scratch folder is a `tempfile` folder of its own, and every `swarm` a
//! test starts dies with the test (a guard kills it on drop or panic, and a
//! parent-death signal if the test process itself is killed).

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::atomic::{AtomicU32, Ordering};
use std::time::{Duration, Instant};

pub const SWARM: &str = env!("CARGO_BIN_EXE_swarm");

/// A fresh tag for one run of one test: names the run's domain. Unique on
/// the machine while the test process lives: its letters come from the
/// test's name, then the process's pid and a counter, within the 10
/// characters a tag may have.
pub fn fresh_tag(test: &str) -> String {
    static N: AtomicU32 = AtomicU32::new(0);
    let n = N.fetch_add(1, Ordering::Relaxed);
    let unique = format!("{:x}{}", std::process::id(), base36(n));
    let short: String = test
        .chars()
        .filter(|c| c.is_ascii_alphanumeric())
        .map(|c| c.to_ascii_lowercase())
        .take(10usize.saturating_sub(unique.len()).max(1))
        .collect();
    format!("{short}{unique}")
}

fn base36(mut n: u32) -> String {
    let digits = b"0123456789abcdefghijklmnopqrstuvwxyz";
    let mut out = Vec::new();
    loop {
        out.push(digits[(n % 36) as usize]);
        n /= 36;
        if n == 0 {
            break;
        }
    }
    out.reverse();
    String::from_utf8(out).expect("ASCII digits")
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

/// A scratch folder of its own, removed on drop.
pub struct TempDir(tempfile::TempDir);

impl TempDir {
    pub fn new(test: &str) -> Self {
        let dir = tempfile::Builder::new()
            .prefix(&format!("swarm-e2e-{test}-"))
            .tempdir()
            .expect("a temporary folder");
        Self(dir)
    }

    pub fn path(&self) -> &Path {
        self.0.path()
    }
}

/// `program` with piped output, dying with the test process.
pub fn command(program: impl AsRef<std::ffi::OsStr>) -> Command {
    let mut c = Command::new(program);
    c.stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped());
    // SAFETY: one async-signal-safe system call between fork and exec.
    unsafe {
        c.pre_exec(|| {
            rustix::process::set_parent_process_death_signal(Some(rustix::process::Signal::KILL))
                .map_err(std::io::Error::from)
        });
    }
    c
}

/// `swarm` with the given arguments and a domain tag.
pub fn swarm(tag: &str, args: &[&str]) -> Command {
    let mut c = command(SWARM);
    c.args(args).arg("--domain-tag").arg(tag);
    c
}

/// A `swarm` started by a test: killed (SIGKILL; its children die with it)
/// if the test drops it still running, or panics.
pub struct Running(Option<Child>);

impl Running {
    pub fn id(&self) -> u32 {
        self.0.as_ref().expect("running").id()
    }
}

impl Drop for Running {
    fn drop(&mut self) {
        if let Some(mut child) = self.0.take() {
            let _ = child.kill();
            let _ = child.wait();
        }
    }
}

/// Starts `command` under a [`Running`] guard.
pub fn spawn(mut command: Command) -> Running {
    Running(Some(command.spawn().expect("the command starts")))
}

/// Runs `swarm run ...` to the end and checks it left nothing behind.
pub fn run_swarm(test: &str, args: &[&str]) -> Output {
    let tag = fresh_tag(test);
    let out = swarm(&tag, args).output().expect("swarm starts");
    assert_clean(&tag);
    assert_no_iceoryx_text(&out);
    out
}

/// The lines of `stderr` that are iceoryx2's log, as its console logger
/// writes them (`12 [W] origin`: a counter, then the level), alone or
/// after a process's `[label] ` prefix.
pub fn iceoryx_log_lines(stderr: &str) -> Vec<&str> {
    stderr
        .lines()
        .filter(|line| {
            let unprefixed = match line.strip_prefix('[') {
                Some(rest) => rest.split_once("] ").map_or(*line, |(_, text)| text),
                None => *line,
            };
            let mut words = unprefixed.split(' ');
            let counter = words.next().unwrap_or_default();
            let level = words.next().unwrap_or_default();
            !counter.is_empty()
                && counter.bytes().all(|b| b.is_ascii_digit())
                && ["[T]", "[D]", "[I]", "[W]", "[E]", "[F]"].contains(&level)
        })
        .collect()
}

/// No iceoryx2 log text reached `swarm`'s stderr: it is not for the user
/// (only `--verbose` asks for it). Every harness helper that hands a test
/// a `swarm`'s output checks this.
pub fn assert_no_iceoryx_text(out: &Output) {
    let text = stderr(out);
    let lines = iceoryx_log_lines(&text);
    assert!(
        lines.is_empty(),
        "iceoryx2's log reached stderr: {lines:?}\nwhole stderr:\n{text}"
    );
}

/// A run folder's `connectivity.csv` as numbers, a row per tick: tick,
/// alive, weak, strong, largest share, jammed.
pub fn connectivity_rows(dir: &Path) -> Vec<Vec<f64>> {
    std::fs::read_to_string(dir.join("connectivity.csv"))
        .unwrap()
        .lines()
        .skip(1)
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect()
}

pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

pub fn json_of(o: &Output) -> serde_json::Value {
    assert_no_iceoryx_text(o);
    let text = String::from_utf8_lossy(&o.stdout);
    serde_json::from_str(text.trim()).unwrap_or_else(|e| {
        panic!(
            "stdout is not one JSON object ({e}): {text:?}\nstderr: {}",
            stderr(o)
        )
    })
}

/// The files of a folder (which must exist), by name, sorted.
pub fn names_in(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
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
        swarm_protocol::domain::roots_dir(None),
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

/// Waits for a child with a deadline, reading its output meanwhile (so that
/// a full pipe cannot stall it); kills it and fails the test if it hangs.
pub fn wait_with_deadline(mut running: Running, deadline: Duration) -> Output {
    let mut child = running.0.take().expect("running");
    let (stdout, stderr_pipe) = (child.stdout.take(), child.stderr.take());
    let read = |pipe: Option<Box<dyn std::io::Read + Send>>| {
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(mut pipe) = pipe {
                let _ = pipe.read_to_end(&mut bytes);
            }
            bytes
        })
    };
    let stdout = read(stdout.map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let stderr_thread = read(stderr_pipe.map(|p| Box::new(p) as Box<dyn std::io::Read + Send>));
    let end = Instant::now() + deadline;
    let status = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break status;
        }
        if Instant::now() >= end {
            let _ = child.kill();
            let _ = child.wait();
            let err = stderr_thread.join().unwrap_or_default();
            panic!(
                "swarm did not finish within {deadline:?}; stderr: {}",
                String::from_utf8_lossy(&err)
            );
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    let out = Output {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr_thread.join().unwrap_or_default(),
    };
    assert_no_iceoryx_text(&out);
    out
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
    obj.remove("timing");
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

/// Held by the tests that load the whole machine (hundreds of robot
/// processes) and by those that measure its timing (realtime runs with a
/// few milliseconds of slack), so that no two of them share it: a 300-robot
/// start-up beside a realtime run made all its robots miss a 100 ms tick.
/// An `flock`, so it holds between test threads and between the processes
/// nextest runs the tests in; released when dropped.
pub struct MachineLock(#[allow(dead_code)] std::fs::File);

pub fn machine_lock() -> MachineLock {
    let path = std::env::temp_dir().join("swarm-e2e-machine.lock");
    let file = std::fs::OpenOptions::new()
        .create(true)
        .truncate(false)
        .write(true)
        .open(&path)
        .expect("the machine lock's file opens");
    rustix::fs::flock(&file, rustix::fs::FlockOperation::LockExclusive)
        .expect("the machine lock is taken");
    MachineLock(file)
}

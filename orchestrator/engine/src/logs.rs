//! What a run's processes print: every child's stdout and stderr go into a
//! pipe of its own, and one thread forwards each line to the engine's
//! [`console`](crate::console), labelled with the process it came from
//! (`swarm` prints it on its stderr, prefixed), and keeps the last few
//! kilobytes of each (the tail a start failure shows); a process given a
//! [`LogFile`] (an `[[agent]]`, in a run with `--out`) has its whole output
//! appended there too, as it comes. The orchestrator's stdout stays its own
//! (`--json` prints exactly one object there).

use std::collections::{BTreeMap, VecDeque};
use std::fs::File;
use std::io::Write;
use std::os::fd::{AsFd, OwnedFd};
use std::path::PathBuf;
use std::sync::{Arc, Condvar, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use rustix::event::{PollFd, PollFlags, poll};
use rustix::pipe::{PipeFlags, pipe_with};

use crate::console::{self, Text};
use crate::role::Role;

/// How much of each process's output is kept.
const TAIL_BYTES: usize = 4096;
/// At the end, the longest the output still in the pipes is read for.
const FINAL_DRAIN: Duration = Duration::from_secs(1);

/// A file a process's whole output is appended to, line by line as it
/// comes.
#[derive(Debug)]
pub struct LogFile {
    /// Named in a warning if writing fails.
    pub path: PathBuf,
    pub file: File,
}

#[derive(Default)]
struct Tail {
    bytes: VecDeque<u8>,
    /// The process's end of the pipe is closed: nothing more will come.
    closed: bool,
}

#[derive(Default)]
struct State {
    added: Vec<(Role, String, OwnedFd, Option<LogFile>)>,
    tails: BTreeMap<Role, Tail>,
    stop: bool,
}

struct Shared {
    state: Mutex<State>,
    closed: Condvar,
}

/// The output of a run's processes.
pub struct Logs {
    shared: Arc<Shared>,
    wake: OwnedFd,
    thread: Option<JoinHandle<()>>,
}

impl Logs {
    pub fn new() -> std::io::Result<Self> {
        let (wake_rx, wake) = pipe_with(PipeFlags::CLOEXEC | PipeFlags::NONBLOCK)?;
        let shared = Arc::new(Shared {
            state: Mutex::new(State::default()),
            closed: Condvar::new(),
        });
        let thread = {
            let shared = Arc::clone(&shared);
            std::thread::Builder::new()
                .name("swarm-logs".into())
                .spawn(move || forward(&shared, &wake_rx))?
        };
        Ok(Self {
            shared,
            wake,
            thread: Some(thread),
        })
    }

    /// A pipe for `role`'s output, forwarded under `label` and copied to
    /// `log` too if given: returns the end the process writes to.
    pub fn watch(
        &self,
        role: Role,
        label: String,
        log: Option<LogFile>,
    ) -> std::io::Result<OwnedFd> {
        let (read, write) = pipe_with(PipeFlags::CLOEXEC)?;
        let mut state = self.shared.state.lock().unwrap();
        state.tails.insert(role, Tail::default());
        state.added.push((role, label, read, log));
        drop(state);
        let _ = rustix::io::write(&self.wake, &[1]);
        Ok(write)
    }

    /// The last output of `role`, waiting up to `wait` for the rest of it
    /// to arrive (a process that just ended may still have lines in its
    /// pipe).
    pub fn tail(&self, role: Role, wait: Duration) -> String {
        let deadline = Instant::now() + wait;
        let mut state = self.shared.state.lock().unwrap();
        loop {
            let closed = state.tails.get(&role).is_none_or(|t| t.closed);
            let now = Instant::now();
            if closed || now >= deadline {
                break;
            }
            state = self
                .shared
                .closed
                .wait_timeout(state, deadline - now)
                .unwrap()
                .0;
        }
        let bytes: Vec<u8> = state
            .tails
            .get(&role)
            .map(|t| t.bytes.iter().copied().collect())
            .unwrap_or_default();
        String::from_utf8_lossy(&bytes).into_owned()
    }
}

impl Drop for Logs {
    fn drop(&mut self) {
        self.shared.state.lock().unwrap().stop = true;
        let _ = rustix::io::write(&self.wake, &[1]);
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// One process's pipe, the part of a line it has sent so far, and the
/// file its output is copied to.
struct Source {
    role: Role,
    label: String,
    fd: OwnedFd,
    line: Vec<u8>,
    log: Option<LogFile>,
}

fn forward(shared: &Shared, wake: &OwnedFd) {
    let mut sources: Vec<Source> = Vec::new();
    let mut buffer = vec![0u8; 64 * 1024];
    let mut stopping_since: Option<Instant> = None;
    loop {
        let stop = {
            let mut state = shared.state.lock().unwrap();
            sources.extend(state.added.drain(..).map(|(role, label, fd, log)| Source {
                role,
                label,
                fd,
                line: Vec::new(),
                log,
            }));
            state.stop
        };
        let ready: Vec<bool> = {
            let mut fds: Vec<PollFd> = std::iter::once(PollFd::new(wake, PollFlags::IN))
                .chain(sources.iter().map(|s| PollFd::new(&s.fd, PollFlags::IN)))
                .collect();
            // At the end, take what is there without waiting.
            let timeout = rustix::time::Timespec {
                tv_sec: 0,
                tv_nsec: if stop { 0 } else { 200_000_000 },
            };
            if poll(&mut fds, Some(&timeout)).is_err() {
                continue;
            }
            fds.iter().map(|f| !f.revents().is_empty()).collect()
        };
        if ready[0] {
            while rustix::io::read(wake, &mut buffer[..64]).is_ok_and(|n| n > 0) {}
        }
        let any_ready = ready[1..].iter().any(|r| *r);
        let mut index = 0;
        let mut ready = ready[1..].iter();
        sources.retain_mut(|source| {
            index += 1;
            if !ready.next().copied().unwrap_or(false) {
                return true;
            }
            match rustix::io::read(source.fd.as_fd(), &mut buffer) {
                Ok(n) if n > 0 => {
                    take(shared, source, &buffer[..n]);
                    true
                }
                Err(rustix::io::Errno::INTR | rustix::io::Errno::AGAIN) => true,
                _ => {
                    // The end: the last unterminated line, then closed.
                    if !source.line.is_empty() {
                        take(shared, source, b"\n");
                    }
                    let mut state = shared.state.lock().unwrap();
                    if let Some(tail) = state.tails.get_mut(&source.role) {
                        tail.closed = true;
                    }
                    shared.closed.notify_all();
                    false
                }
            }
        });
        if stop {
            // The processes have ended: read what their pipes still hold
            // (more than one read's worth, maybe), then the lines they left
            // unterminated, and leave.
            let since = *stopping_since.get_or_insert_with(Instant::now);
            if !any_ready || sources.is_empty() || since.elapsed() >= FINAL_DRAIN {
                for source in &mut sources {
                    if !source.line.is_empty() {
                        take(shared, source, b"\n");
                    }
                }
                return;
            }
        }
    }
}

/// Forwards the complete lines of `bytes` and keeps them in the tail.
fn take(shared: &Shared, source: &mut Source, bytes: &[u8]) {
    source.line.extend_from_slice(bytes);
    let Some(end) = source.line.iter().rposition(|&b| b == b'\n') else {
        return;
    };
    let lines: Vec<u8> = source.line.drain(..=end).collect();
    for line in lines.split(|&b| b == b'\n').filter(|l| !l.is_empty()) {
        console::emit(Text::Output {
            from: &source.label,
            line: &String::from_utf8_lossy(line),
        });
    }
    if let Some(log) = &mut source.log
        && let Err(e) = log.file.write_all(&lines)
    {
        console::warn(&format!(
            "cannot write {}'s output to {}: {e}",
            source.label,
            log.path.display()
        ));
        source.log = None;
    }
    let mut state = shared.state.lock().unwrap();
    if let Some(tail) = state.tails.get_mut(&source.role) {
        tail.bytes.extend(&lines);
        let excess = tail.bytes.len().saturating_sub(TAIL_BYTES);
        tail.bytes.drain(..excess);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_processes_lines_are_kept_until_its_end() {
        let logs = Logs::new().unwrap();
        let role = Role::Robot(3);
        let write = logs.watch(role, role.to_string(), None).unwrap();
        rustix::io::write(&write, b"first line\nsecond ").unwrap();
        rustix::io::write(&write, b"line\nno newline").unwrap();
        drop(write);
        let tail = logs.tail(role, Duration::from_secs(10));
        assert_eq!(tail, "first line\nsecond line\nno newline\n");
        assert_eq!(logs.tail(Role::World, Duration::ZERO), "");
    }

    #[test]
    fn a_copy_gets_the_whole_output_even_what_is_left_at_the_end() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("3.log");
        let file = std::fs::File::create(&path).unwrap();
        let logs = Logs::new().unwrap();
        let role = Role::Robot(3);
        let write = logs
            .watch(
                role,
                "agent 3".into(),
                Some(LogFile {
                    path: path.clone(),
                    file,
                }),
            )
            .unwrap();
        let long = "y".repeat(1100);
        let mut expected = String::from("start\n\n");
        rustix::io::write(&write, expected.as_bytes()).unwrap();
        // More than the tail keeps, and more than one read takes at the end.
        let writer = std::thread::spawn(move || {
            let mut sent = String::new();
            for i in 0..70 {
                let line = format!("{long} {i}\n");
                rustix::io::write(&write, line.as_bytes()).unwrap();
                sent.push_str(&line);
            }
            rustix::io::write(&write, b"unterminated").unwrap();
            sent
        });
        expected.push_str(&writer.join().unwrap());
        expected.push_str("unterminated\n");
        drop(logs);
        assert_eq!(std::fs::read_to_string(&path).unwrap(), expected);
    }

    #[test]
    fn only_the_last_kilobytes_are_kept() {
        let logs = Logs::new().unwrap();
        let write = logs
            .watch(Role::Radar, "radar-emulator".into(), None)
            .unwrap();
        let long = "x".repeat(100);
        for i in 0..60 {
            rustix::io::write(&write, format!("{long} {i}\n").as_bytes()).unwrap();
        }
        drop(write);
        let tail = logs.tail(Role::Radar, Duration::from_secs(10));
        assert!(tail.len() <= TAIL_BYTES, "{}", tail.len());
        assert!(tail.ends_with(" 59\n"), "{tail}");
    }
}

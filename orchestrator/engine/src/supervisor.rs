//! Spawns a run's processes and makes sure none outlives it.
//!
//! The nextest way: every child in its own process group (a Ctrl-C at the
//! terminal reaches only the orchestrator, which then stops the run in
//! order), a parent-death signal (if the orchestrator itself is SIGKILLed,
//! the kernel kills its children), and on the way out SIGTERM, a grace
//! period, SIGKILL, and always a reap.

use std::fmt;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rustix::process::{Pid, Signal};

/// Which process of the run a child is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    World,
    Radar,
    Robot(u32),
}

impl Role {
    /// The name the process shows in `ps` (argv[0] of the multi-call binary).
    pub fn program_name(self) -> &'static str {
        match self {
            Role::World => "world-server",
            Role::Radar => "radar-emulator",
            Role::Robot(_) => "robot-agent",
        }
    }
}

impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Role::World => f.write_str("world-server"),
            Role::Radar => f.write_str("radar-emulator"),
            Role::Robot(id) => write!(f, "robot-agent {id}"),
        }
    }
}

/// How a child ended, in words a user can act on.
pub fn describe(status: ExitStatus) -> String {
    if let Some(code) = status.code() {
        format!("exited with status {code}")
    } else if let Some(signal) = status.signal() {
        let name = match signal {
            6 => "SIGABRT",
            9 => "SIGKILL",
            11 => "SIGSEGV",
            15 => "SIGTERM",
            2 => "SIGINT",
            _ => "",
        };
        if name.is_empty() {
            format!("was killed by signal {signal}")
        } else {
            format!("was killed by signal {signal} ({name})")
        }
    } else {
        format!("ended ({status})")
    }
}

/// A child that ended while the run still needed it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Death {
    pub role: Role,
    pub pid: u32,
    pub status: ExitStatus,
}

impl fmt::Display for Death {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} (pid {}) {}",
            self.role,
            self.pid,
            describe(self.status)
        )
    }
}

struct Supervised {
    role: Role,
    child: Child,
    status: Option<ExitStatus>,
}

/// The children of one run.
#[derive(Default)]
pub struct Supervisor {
    children: Vec<Supervised>,
}

impl Supervisor {
    pub fn new() -> Self {
        Self::default()
    }

    /// Starts `executable` as `role`: argv[0] is the role's program name, so
    /// `ps` shows `robot-agent --id 3 ...`. stdout is discarded (children
    /// log to stderr, which is inherited).
    pub fn spawn(
        &mut self,
        role: Role,
        executable: &Path,
        args: &[String],
    ) -> std::io::Result<u32> {
        self.spawn_named(role, executable, role.program_name(), args)
    }

    /// [`spawn`](Self::spawn) with another argv[0].
    pub fn spawn_named(
        &mut self,
        role: Role,
        executable: &Path,
        arg0: &str,
        args: &[String],
    ) -> std::io::Result<u32> {
        mark_descriptors_close_on_exec();
        let mut command = Command::new(executable);
        command
            .arg0(arg0)
            .args(args)
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .process_group(0);
        // SAFETY: the closure only makes one async-signal-safe system call.
        unsafe {
            command.pre_exec(|| {
                rustix::process::set_parent_process_death_signal(Some(Signal::KILL))
                    .map_err(std::io::Error::from)
            });
        }
        let child = command.spawn()?;
        let pid = child.id();
        self.children.push(Supervised {
            role,
            child,
            status: None,
        });
        Ok(pid)
    }

    pub fn len(&self) -> usize {
        self.children.len()
    }

    pub fn is_empty(&self) -> bool {
        self.children.is_empty()
    }

    /// The pids of the children still running, with their roles.
    pub fn running(&self) -> Vec<(Role, u32)> {
        self.children
            .iter()
            .filter(|c| c.status.is_none())
            .map(|c| (c.role, c.child.id()))
            .collect()
    }

    /// Reaps whatever has ended since the last call; returns those deaths.
    pub fn poll(&mut self) -> Vec<Death> {
        let mut deaths = Vec::new();
        for c in &mut self.children {
            if c.status.is_some() {
                continue;
            }
            if let Ok(Some(status)) = c.child.try_wait() {
                c.status = Some(status);
                deaths.push(Death {
                    role: c.role,
                    pid: c.child.id(),
                    status,
                });
            }
        }
        deaths
    }

    /// Sends SIGKILL to the child `role` if it is still running.
    pub fn kill(&mut self, role: Role) {
        for c in &self.children {
            if c.role == role
                && c.status.is_none()
                && let Some(pid) = Pid::from_raw(c.child.id() as i32)
            {
                let _ = rustix::process::kill_process(pid, Signal::KILL);
            }
        }
    }

    /// Waits until every child has ended by itself, or `timeout` passes.
    /// Returns whether all ended.
    pub fn wait_all(&mut self, timeout: Duration) -> bool {
        let deadline = Instant::now() + timeout;
        loop {
            self.poll();
            if self.children.iter().all(|c| c.status.is_some()) {
                return true;
            }
            if Instant::now() >= deadline {
                return false;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// Ends every child still running: SIGTERM, up to `grace` for them to
    /// go, then SIGKILL, and reaps all. Never leaves an orphan or a zombie.
    pub fn terminate_all(&mut self, grace: Duration) {
        self.signal_running(Signal::TERM);
        if !self.wait_all(grace) {
            self.signal_running(Signal::KILL);
        }
        for c in &mut self.children {
            if c.status.is_none() {
                c.status = c.child.wait().ok();
            }
        }
    }

    fn signal_running(&mut self, signal: Signal) {
        for c in &self.children {
            if c.status.is_none()
                && let Some(pid) = Pid::from_raw(c.child.id() as i32)
            {
                let _ = rustix::process::kill_process(pid, signal);
            }
        }
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        self.terminate_all(Duration::from_millis(200));
    }
}

/// iceoryx2 opens its files without close-on-exec, so a child would inherit
/// every descriptor of the orchestrator's node (thousands at large N). Mark
/// them all before spawning.
fn mark_descriptors_close_on_exec() {
    let Ok(dir) = std::fs::read_dir("/proc/self/fd") else {
        return;
    };
    let fds: Vec<i32> = dir
        .filter_map(Result::ok)
        .filter_map(|e| e.file_name().to_str()?.parse().ok())
        .filter(|fd| *fd > 2)
        .collect();
    for fd in fds {
        // SAFETY: the descriptor is only borrowed for one fcntl; one that
        // closed since the listing makes the call fail harmlessly.
        let borrowed = unsafe { rustix::fd::BorrowedFd::borrow_raw(fd) };
        if let Ok(flags) = rustix::io::fcntl_getfd(borrowed) {
            let _ = rustix::io::fcntl_setfd(borrowed, flags | rustix::io::FdFlags::CLOEXEC);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_dead_child_is_reported_with_its_signal() {
        let mut s = Supervisor::new();
        let pid = s
            .spawn(Role::Robot(3), Path::new("/bin/sleep"), &["30".into()])
            .unwrap();
        rustix::process::kill_process(Pid::from_raw(pid as i32).unwrap(), Signal::KILL).unwrap();
        let deadline = Instant::now() + Duration::from_secs(10);
        let deaths = loop {
            let d = s.poll();
            if !d.is_empty() || Instant::now() > deadline {
                break d;
            }
            std::thread::sleep(Duration::from_millis(5));
        };
        assert_eq!(deaths.len(), 1);
        assert_eq!(deaths[0].role, Role::Robot(3));
        assert!(deaths[0].to_string().contains("SIGKILL"), "{}", deaths[0]);
    }

    #[test]
    fn terminate_all_reaps_children_that_ignore_sigterm() {
        let mut s = Supervisor::new();
        let pid = s
            .spawn(
                Role::World,
                Path::new("/bin/sh"),
                &["-c".into(), "trap '' TERM; exec sleep 30".into()],
            )
            .unwrap();
        s.terminate_all(Duration::from_millis(100));
        assert!(s.running().is_empty());
        // The pid is reaped: no such process any more.
        assert!(rustix::process::test_kill_process(Pid::from_raw(pid as i32).unwrap()).is_err());
    }
}

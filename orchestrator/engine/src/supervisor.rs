//! Spawns a run's processes and makes sure none outlives it, nor anything
//! they started.
//!
//! The nextest way: every child leads a process group of its own (a Ctrl-C
//! at the terminal reaches only the orchestrator, which then stops the run
//! in order), dies with the orchestrator (a parent-death signal, checked
//! against a parent that died before it was set), and on the way out gets
//! SIGTERM, a grace period, SIGKILL, and always a reap. Signals go to the
//! whole group, so a program that forks (a launch script, a helper) takes
//! its children with it; a child that ended is left a zombie until its
//! group has been killed, so that its pid, and with it its group's id,
//! cannot be reused by another process meanwhile.

use std::fmt;
use std::os::fd::OwnedFd;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use rustix::process::{Pid, Signal, WaitId, WaitIdOptions};

pub use crate::logs::LogFile;
use crate::logs::Logs;
pub use crate::role::Role;

/// How a child ended, in words a user can act on.
pub fn describe(status: ExitStatus) -> String {
    if let Some(code) = status.code() {
        format!("exited with status {code}")
    } else if let Some(signal) = status.signal() {
        let name = match signal {
            6 => "SIGABRT",
            7 => "SIGBUS: a write to shared memory found no space; is /dev/shm full?",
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
    /// What its output and errors are labelled with: the role's name, or an
    /// `[[agent]]`'s program ([`crate::agent_program::label`]).
    pub label: String,
    pub pid: u32,
    pub status: ExitStatus,
}

impl Death {
    /// Whether it was SIGKILLed: by someone else, since a process cannot
    /// fail that way by itself.
    pub fn was_killed(&self) -> bool {
        self.status.signal() == Some(9)
    }
}

impl fmt::Display for Death {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{} (pid {}) {}",
            self.label,
            self.pid,
            describe(self.status)
        )
    }
}

/// A program of the user's, as [`Supervisor::spawn_program`] starts it.
#[derive(Debug)]
pub struct Program {
    /// What its output and errors are labelled with.
    pub label: String,
    /// A path (absolute, or relative to the orchestrator's working
    /// directory: resolve it first), or a bare name looked up in PATH.
    pub executable: PathBuf,
    pub arg0: String,
    pub args: Vec<String>,
    /// Set in its environment, over the orchestrator's.
    pub env: Vec<(String, String)>,
    /// Its working directory.
    pub dir: PathBuf,
    /// A file its output is appended to as well.
    pub log: Option<LogFile>,
}

struct Supervised {
    role: Role,
    label: String,
    child: Child,
    status: Option<ExitStatus>,
}

/// The children of one run.
pub struct Supervisor {
    children: Vec<Supervised>,
    logs: Logs,
    /// A pipe whose read end is the stdin of the children started behind
    /// the gate; closing the write end lets them go.
    gate: Option<(OwnedFd, OwnedFd)>,
    /// The CPUs every child started from now on may run on (all if none).
    cpus: Option<rustix::thread::CpuSet>,
    /// Set in every child's environment (the run's `SWARM_TASK`).
    env: Vec<(String, String)>,
}

impl Supervisor {
    pub fn new() -> std::io::Result<Self> {
        Ok(Self {
            children: Vec::new(),
            logs: Logs::new()?,
            gate: None,
            cpus: None,
            env: Vec::new(),
        })
    }

    /// Every child started from now on gets `name` = `value` in its
    /// environment (a program's own [`Program::env`] goes over it).
    pub fn set_env(&mut self, name: &str, value: String) {
        self.env.retain(|(n, _)| n != name);
        self.env.push((name.to_owned(), value));
    }

    /// Starts `executable` as `role`: argv[0] is the role's program name, so
    /// `ps` shows `robot-agent --id 3 ...`.
    pub fn spawn(
        &mut self,
        role: Role,
        executable: &Path,
        args: &[String],
    ) -> std::io::Result<u32> {
        self.spawn_named(role, executable, role.program_name(), args)
    }

    /// [`spawn`](Self::spawn) behind the gate: the child's stdin is a pipe
    /// that [`open_gate`](Self::open_gate) closes (it must take `--gated`).
    pub fn spawn_gated(
        &mut self,
        role: Role,
        executable: &Path,
        args: &[String],
    ) -> std::io::Result<u32> {
        if self.gate.is_none() {
            self.gate = Some(rustix::pipe::pipe_with(rustix::pipe::PipeFlags::CLOEXEC)?);
        }
        let (read, _) = self.gate.as_ref().expect("made above");
        let stdin = Stdio::from(read.try_clone()?);
        let mut command = Command::new(executable);
        command.arg0(role.program_name()).args(args);
        self.start(role, role.to_string(), command, stdin, None)
    }

    /// Children started from now on run only on these CPUs (none: on
    /// every CPU this process may use).
    pub fn pin_to(&mut self, cpus: &[usize]) {
        self.cpus = cpu_set(cpus).or_else(process_cpus);
    }

    /// Moves every child still running, each of its threads, onto these
    /// CPUs (none: every CPU this process may use); the threads they start
    /// from now on follow. Their own child processes stay where they are.
    pub fn pin_running(&mut self, cpus: &[usize]) {
        let Some(set) = cpu_set(cpus).or_else(process_cpus) else {
            return;
        };
        for c in self.children.iter().filter(|c| c.status.is_none()) {
            pin_threads(c.child.id(), &set);
        }
    }

    /// Lets every child started behind the gate go on.
    pub fn open_gate(&mut self) {
        self.gate = None;
    }

    /// [`spawn`](Self::spawn) with another argv[0]. The child's stdout and
    /// stderr go to the run's [`Logs`].
    pub fn spawn_named(
        &mut self,
        role: Role,
        executable: &Path,
        arg0: &str,
        args: &[String],
    ) -> std::io::Result<u32> {
        let mut command = Command::new(executable);
        command.arg0(arg0).args(args);
        self.start(role, role.to_string(), command, Stdio::null(), None)
    }

    /// Starts a program of the user's as `role` (an `[[agent]]`): in its
    /// own working directory, with environment variables of its own, and
    /// its output also appended to a file.
    pub fn spawn_program(&mut self, role: Role, program: Program) -> std::io::Result<u32> {
        let mut command = Command::new(&program.executable);
        command
            .arg0(&program.arg0)
            .args(&program.args)
            .envs(program.env)
            .current_dir(&program.dir);
        self.start(role, program.label, command, Stdio::null(), program.log)
    }

    fn start(
        &mut self,
        role: Role,
        label: String,
        mut command: Command,
        stdin: Stdio,
        log: Option<LogFile>,
    ) -> std::io::Result<u32> {
        let output = self.logs.watch(role, label.clone(), log)?;
        let parent = rustix::process::getpid();
        let cpus = self.cpus;
        // Under a program's own variables, which `spawn_program` set already.
        for (name, value) in &self.env {
            if command.get_envs().all(|(n, _)| n != name.as_str()) {
                command.env(name, value);
            }
        }
        command
            // The hosts' token is this process's secret: no child needs it.
            .env_remove(crate::remote::HOST_TOKEN_ENV)
            // Every child logs iceoryx2's text at this process's level.
            .env(
                swarm_protocol::iceoryx_log::ENV,
                swarm_protocol::iceoryx_log::current_name(),
            )
            .stdin(stdin)
            .stdout(Stdio::from(output.try_clone()?))
            .stderr(Stdio::from(output))
            .process_group(0);
        // SAFETY: the closure makes only async-signal-safe system calls and
        // allocates nothing.
        unsafe {
            command.pre_exec(move || {
                die_with_parent(parent)?;
                mark_descriptors_close_on_exec();
                if let Some(cpus) = &cpus {
                    rustix::thread::sched_setaffinity(None, cpus)?;
                }
                Ok(())
            });
        }
        let child = command.spawn()?;
        let pid = child.id();
        // A role started again (a replaced robot) forgets its reaped past.
        self.children
            .retain(|c| !(c.role == role && c.status.is_some()));
        self.children.push(Supervised {
            role,
            label,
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

    /// The pids of the children still running, with their labels.
    pub fn running(&self) -> Vec<(&str, u32)> {
        self.children
            .iter()
            .filter(|c| c.status.is_none())
            .map(|c| (c.label.as_str(), c.child.id()))
            .collect()
    }

    /// The last output of `role`, waiting up to `wait` for the rest of it.
    pub fn output_tail(&self, role: Role, wait: Duration) -> String {
        self.logs.tail(role, wait)
    }

    /// Reaps whatever has ended since the last call; returns those deaths.
    /// What each ended child started (its process group) is killed first.
    pub fn poll(&mut self) -> Vec<Death> {
        let mut deaths = Vec::new();
        // One look at all children first: asking each of a thousand in
        // turn, every 2 ms, cost the orchestrator a good share of a core.
        if !any_child_ended() {
            return deaths;
        }
        for c in &mut self.children {
            if c.status.is_some() || !has_ended(&c.child) {
                continue;
            }
            signal_group(&c.child, Signal::KILL);
            if let Ok(status) = c.child.wait() {
                c.status = Some(status);
                deaths.push(Death {
                    role: c.role,
                    label: c.label.clone(),
                    pid: c.child.id(),
                    status,
                });
            }
        }
        deaths
    }

    /// Whether a child `role` is running (or ended and not reaped yet).
    pub fn is_running(&self, role: Role) -> bool {
        self.children
            .iter()
            .any(|c| c.role == role && c.status.is_none())
    }

    /// Sends SIGKILL to the child `role` and its group if it is still
    /// running.
    pub fn kill(&mut self, role: Role) {
        for c in &self.children {
            if c.role == role && c.status.is_none() {
                signal_group(&c.child, Signal::KILL);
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

    /// Waits until every child has ended by itself, for as long as one of
    /// them ends at least every `patience`: on a busy machine processes
    /// that are leaving take their turns for a CPU, one after another.
    /// Returns how those that ended meanwhile ended.
    pub fn wait_while_ending(&mut self, patience: Duration) -> Vec<Death> {
        let mut deadline = Instant::now() + patience;
        let mut deaths = Vec::new();
        loop {
            let ended = self.poll();
            if !ended.is_empty() {
                deadline = Instant::now() + patience;
            }
            deaths.extend(ended);
            if self.children.iter().all(|c| c.status.is_some()) || Instant::now() >= deadline {
                return deaths;
            }
            std::thread::sleep(Duration::from_millis(2));
        }
    }

    /// Ends every child still running, and what they started: SIGTERM to
    /// their groups, up to `grace` for them to go, then SIGKILL, and reaps
    /// all. Never leaves an orphan or a zombie.
    pub fn terminate_all(&mut self, grace: Duration) {
        self.signal_running(Signal::TERM);
        if !self.wait_all(grace) {
            self.signal_running(Signal::KILL);
        }
        for c in &mut self.children {
            if c.status.is_none() {
                signal_group(&c.child, Signal::KILL);
                c.status = c.child.wait().ok();
            }
        }
    }

    fn signal_running(&mut self, signal: Signal) {
        for c in &self.children {
            if c.status.is_none() {
                signal_group(&c.child, signal);
            }
        }
    }
}

impl Drop for Supervisor {
    fn drop(&mut self) {
        self.terminate_all(Duration::from_millis(200));
    }
}

/// Whether `child` has ended, leaving it unreaped (a zombie keeps its pid,
/// and so its group's id, from being reused until it is reaped).
fn has_ended(child: &Child) -> bool {
    let Some(pid) = Pid::from_raw(child.id() as i32) else {
        return true;
    };
    let options = WaitIdOptions::EXITED | WaitIdOptions::NOHANG | WaitIdOptions::NOWAIT;
    matches!(
        rustix::process::waitid(WaitId::Pid(pid), options),
        Ok(Some(_))
    )
}

/// The set of `cpus`; none when the list is empty (not pinned).
pub fn cpu_set(cpus: &[usize]) -> Option<rustix::thread::CpuSet> {
    (!cpus.is_empty()).then(|| {
        let mut set = rustix::thread::CpuSet::new();
        for &cpu in cpus {
            set.set(cpu);
        }
        set
    })
}

/// The CPUs this process may use, in order (its main thread's affinity:
/// a Slurm task's, a container's cpuset); every CPU the machine counts
/// when the mask cannot be read.
pub fn allowed_cpus() -> Vec<usize> {
    match process_cpus() {
        Some(set) => (0..rustix::thread::CpuSet::MAX_CPU)
            .filter(|&cpu| set.is_set(cpu))
            .collect(),
        None => (0..std::thread::available_parallelism().map_or(1, usize::from)).collect(),
    }
}

/// Every CPU this process may use: its main thread's, not the calling
/// thread's (a campaign's job thread is pinned to the job's core).
fn process_cpus() -> Option<rustix::thread::CpuSet> {
    rustix::thread::sched_getaffinity(Some(rustix::process::getpid())).ok()
}

/// Runs every thread of process `pid` on `set`. A thread that ended
/// meanwhile is no error.
fn pin_threads(pid: u32, set: &rustix::thread::CpuSet) {
    let Ok(threads) = std::fs::read_dir(format!("/proc/{pid}/task")) else {
        return;
    };
    for tid in threads.filter_map(|t| t.ok()?.file_name().to_str()?.parse().ok()) {
        if let Some(tid) = Pid::from_raw(tid) {
            let _ = rustix::thread::sched_setaffinity(Some(tid), set);
        }
    }
}

/// Whether any child of this process (of any supervisor in it) has ended
/// and is not reaped yet; leaves it unreaped. An error (no children left)
/// answers yes, so that the caller looks at each.
fn any_child_ended() -> bool {
    let options = WaitIdOptions::EXITED | WaitIdOptions::NOHANG | WaitIdOptions::NOWAIT;
    !matches!(rustix::process::waitid(WaitId::All, options), Ok(None))
}

/// Sends `signal` to the process group `child` leads (every child leads
/// its own); one whose group is already empty is not an error.
fn signal_group(child: &Child, signal: Signal) {
    if let Some(pid) = Pid::from_raw(child.id() as i32) {
        let _ = rustix::process::kill_process_group(pid, signal);
    }
}

/// Between fork and exec: the child is SIGKILLed when `parent` (the
/// thread that spawned it) dies. A parent that died before the signal was
/// set would leave the child an orphan: it had better not start at all.
/// Only async-signal-safe system calls.
pub(crate) fn die_with_parent(parent: Pid) -> std::io::Result<()> {
    rustix::process::set_parent_process_death_signal(Some(Signal::KILL))?;
    if rustix::process::getppid() != Some(parent) {
        return Err(std::io::Error::from_raw_os_error(libc::ESRCH));
    }
    Ok(())
}

/// iceoryx2 opens its files without close-on-exec, so a child would inherit
/// every descriptor of the orchestrator's node (thousands at large N). In
/// the child, between fork and exec, every descriptor above stderr is
/// marked close-on-exec with one `close_range` call (Linux 5.11); on an
/// older kernel, one by one up to the descriptor limit. Async-signal-safe:
/// system calls only.
fn mark_descriptors_close_on_exec() {
    const CLOSE_RANGE_CLOEXEC: libc::c_uint = 1 << 2;
    // SAFETY: a plain system call on this process's descriptor table.
    let marked = unsafe {
        libc::syscall(
            libc::SYS_close_range,
            3 as libc::c_uint,
            libc::c_uint::MAX,
            CLOSE_RANGE_CLOEXEC,
        )
    };
    if marked == 0 {
        return;
    }
    let limit = rustix::process::getrlimit(rustix::process::Resource::Nofile)
        .current
        .unwrap_or(65_536)
        .min(65_536) as i32;
    for fd in 3..limit {
        // SAFETY: the descriptor is only borrowed for two fcntl calls; one
        // that is not open makes them fail harmlessly.
        let borrowed = unsafe { rustix::fd::BorrowedFd::borrow_raw(fd) };
        if let Ok(flags) = rustix::io::fcntl_getfd(borrowed) {
            let _ = rustix::io::fcntl_setfd(borrowed, flags | rustix::io::FdFlags::CLOEXEC);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn running(pid: u32) -> bool {
        rustix::process::test_kill_process(Pid::from_raw(pid as i32).unwrap()).is_ok()
    }

    /// Pids of live processes whose command line contains `needle`.
    fn processes_with(needle: &str) -> Vec<u32> {
        crate::procs::processes()
            .into_iter()
            .filter(|p| p.cmdline.contains(needle))
            .map(|p| p.pid)
            .collect()
    }

    /// The CPUs thread `pid` may run on.
    fn cpus_of(pid: u32) -> Vec<usize> {
        let set = rustix::thread::sched_getaffinity(Pid::from_raw(pid as i32)).unwrap();
        (0..rustix::thread::CpuSet::MAX_CPU)
            .filter(|&c| set.is_set(c))
            .collect()
    }

    #[test]
    fn children_start_on_every_cpu_and_running_ones_are_moved() {
        let every = cpus_of(std::process::id());
        let first = every[0];
        let mut s = Supervisor::new().unwrap();
        // From a thread pinned to one CPU, as a campaign's job thread is:
        // "every CPU" is the process's, not the thread's.
        let pid = std::thread::scope(|scope| {
            scope
                .spawn(|| {
                    let one = cpu_set(&[first]).unwrap();
                    rustix::thread::sched_setaffinity(None, &one).unwrap();
                    s.pin_to(&[]);
                    s.spawn(Role::Robot(1), Path::new("/bin/sleep"), &["30".into()])
                        .unwrap()
                })
                .join()
                .unwrap()
        });
        assert_eq!(cpus_of(pid), every);
        s.pin_running(&[first]);
        assert_eq!(cpus_of(pid), vec![first]);
        s.pin_running(&[]);
        assert_eq!(cpus_of(pid), every);
    }

    #[test]
    fn children_leaving_one_after_another_are_waited_for_and_a_stuck_one_is_not() {
        let mut s = Supervisor::new().unwrap();
        // Together longer than the patience, each within it of the last.
        for (id, seconds) in [(1, "0.5"), (2, "1"), (3, "1.5"), (4, "2.5")] {
            s.spawn(Role::Robot(id), Path::new("/bin/sleep"), &[seconds.into()])
                .unwrap();
        }
        s.spawn(Role::World, Path::new("/bin/sleep"), &["60".into()])
            .unwrap();
        let deaths = s.wait_while_ending(Duration::from_secs(2));
        let mut ended: Vec<Role> = deaths.iter().map(|d| d.role).collect();
        ended.sort();
        let robots = (1..=4).map(Role::Robot).collect::<Vec<_>>();
        assert_eq!(ended, robots);
        assert!(deaths.iter().all(|d| d.status.success()), "{deaths:?}");
        assert!(s.is_running(Role::World));
    }

    #[test]
    fn a_dead_child_is_reported_with_its_signal() {
        let mut s = Supervisor::new().unwrap();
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
        assert!(deaths[0].was_killed());
        assert!(deaths[0].to_string().contains("SIGKILL"), "{}", deaths[0]);
    }

    #[test]
    fn terminate_all_reaps_children_that_ignore_sigterm() {
        let mut s = Supervisor::new().unwrap();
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
        assert!(!running(pid));
    }

    #[test]
    fn what_a_child_started_dies_with_it() {
        // A launch script that leaves a helper behind and exits.
        let marker = format!("1000.{}", std::process::id());
        let mut s = Supervisor::new().unwrap();
        s.spawn(
            Role::Robot(1),
            Path::new("/bin/sh"),
            &[
                "-c".into(),
                format!("sleep {marker} & sleep {marker}2 & exit 3"),
            ],
        )
        .unwrap();
        let left = |m: &str| processes_with(&format!("sleep {m}"));
        let deadline = Instant::now() + Duration::from_secs(10);
        let mut deaths = Vec::new();
        while deaths.is_empty() && Instant::now() < deadline {
            deaths = s.poll();
            std::thread::sleep(Duration::from_millis(5));
        }
        assert_eq!(deaths.len(), 1, "the script ended");
        assert!(deaths[0].to_string().contains("status 3"), "{}", deaths[0]);
        let gone = (0..500).any(|_| {
            std::thread::sleep(Duration::from_millis(10));
            left(&marker).is_empty()
        });
        assert!(
            gone,
            "the script's helpers outlived it: {:?}",
            left(&marker)
        );
    }

    #[test]
    fn terminate_all_ends_the_groups_of_running_children() {
        let marker = format!("1001.{}", std::process::id());
        let mut s = Supervisor::new().unwrap();
        s.spawn(
            Role::Radar,
            Path::new("/bin/sh"),
            &["-c".into(), format!("sleep {marker} & wait")],
        )
        .unwrap();
        let started = (0..500).any(|_| {
            std::thread::sleep(Duration::from_millis(10));
            !processes_with(&format!("sleep {marker}")).is_empty()
        });
        assert!(started);
        s.terminate_all(Duration::from_millis(200));
        let gone = (0..500).any(|_| {
            std::thread::sleep(Duration::from_millis(10));
            processes_with(&format!("sleep {marker}")).is_empty()
        });
        assert!(gone, "a grandchild survived");
    }

    #[test]
    fn a_program_runs_in_its_folder_with_its_environment_and_a_copy_of_its_output() {
        let dir = tempfile::tempdir().unwrap();
        let folder = dir.path().canonicalize().unwrap();
        let path = folder.join("5.log");
        let file = std::fs::File::create(&path).unwrap();
        let mut s = Supervisor::new().unwrap();
        let program = Program {
            label: "my-agent 5".into(),
            executable: PathBuf::from("sh"),
            arg0: "my-agent".into(),
            args: vec![
                "-c".into(),
                "echo \"$0 $* in $(pwd) as $SWARM_ID\"; echo oops >&2".into(),
                "x".into(),
                "--id".into(),
                "5".into(),
            ],
            env: vec![("SWARM_ID".into(), "5".into())],
            dir: folder.clone(),
            log: Some(LogFile {
                path: path.clone(),
                file,
            }),
        };
        s.spawn_program(Role::Robot(5), program).unwrap();
        assert!(s.wait_all(Duration::from_secs(10)));
        let tail = s.output_tail(Role::Robot(5), Duration::from_secs(10));
        let said = format!("x --id 5 in {} as 5\n", folder.display());
        assert_eq!(tail, format!("{said}oops\n"));
        drop(s);
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{said}oops\n")
        );
    }

    #[test]
    fn a_childs_output_is_kept_and_its_descriptors_are_not_inherited() {
        let mut s = Supervisor::new().unwrap();
        // An open descriptor of the parent without close-on-exec.
        let (_r, w) = rustix::pipe::pipe().unwrap();
        let inherited = std::os::fd::AsRawFd::as_raw_fd(&w);
        s.spawn(
            Role::Robot(2),
            Path::new("/bin/sh"),
            &[
                "-c".into(),
                format!(
                    "echo out; echo err >&2; ls /proc/self/fd | grep -qx {inherited} && echo leaked"
                ),
            ],
        )
        .unwrap();
        assert!(s.wait_all(Duration::from_secs(10)));
        let tail = s.output_tail(Role::Robot(2), Duration::from_secs(10));
        assert!(tail.contains("out\n") && tail.contains("err\n"), "{tail:?}");
        assert!(!tail.contains("leaked"), "{tail:?}");
    }
}

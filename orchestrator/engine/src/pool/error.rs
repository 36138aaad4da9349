//! Why a run could not complete: [`RunError`], and the messages that name
//! a full shared-memory file system and a process's last output.

use std::os::unix::process::ExitStatusExt;
use std::path::{Path, PathBuf};
use std::time::Duration;

use swarm_protocol::{DomainError, ServiceError};
use swarm_results::{ResultsError, Summary};

use crate::role::Role;
use crate::supervisor::Death;

/// Why a run could not complete.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("could not start the run: {0}")]
    Domain(#[from] DomainError),
    #[error("could not start the run: {0}")]
    Services(#[from] ServiceError),
    #[error("could not start the run: {0}")]
    Limit(#[from] crate::limits::LimitError),
    #[error("could not start the run: {0}")]
    SharedMemory(#[from] crate::limits::SharedMemoryError),
    /// A write to shared memory found no page (the file system is full):
    /// the orchestrator's own SIGBUS, caught.
    #[error(
        "the shared-memory file system {} ran out of space at tick {tick} (SIGBUS in the orchestrator); \
         the run was stopped. Give it more, e.g. `docker run --shm-size=...` or `mount -o remount,size=... {}` as root",
        swarm_protocol::domain::SHM_DIR,
        swarm_protocol::domain::SHM_DIR
    )]
    SharedMemoryFull { tick: u64 },
    /// A run that failed while its shared-memory file system was full (a
    /// process killed by SIGBUS, a node that could not be made): what
    /// happened, and why.
    #[error("{cause}\n  {full}")]
    OutOfSharedMemory {
        cause: Box<RunError>,
        full: crate::limits::SharedMemoryFull,
    },
    #[error("could not start the run: cannot start {role} from {}: {source}", program.display())]
    Spawn {
        role: Role,
        program: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// An `[[agent]]`'s program could not be started (no such program,
    /// not executable).
    #[error(
        "could not start the run: cannot start robot {id}'s program {program}{looked}: {source}"
    )]
    AgentSpawn {
        id: u32,
        /// As the scenario names it.
        program: String,
        /// Where it was looked for, in words.
        looked: String,
        #[source]
        source: std::io::Error,
    },
    #[error("could not start the run: cannot write robot {id}'s output to {}: {source}", path.display())]
    AgentLog {
        id: u32,
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("cannot {what}: {source}")]
    Publish {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("could not start the run: not ready after {after:?}: {}", missing.join(", "))]
    NotReady {
        after: Duration,
        missing: Vec<String>,
    },
    #[error("could not start the run: cannot collect its processes' output: {0}")]
    Logs(std::io::Error),
    #[error("could not start the run: cannot open its control socket: {0}")]
    ControlSocket(std::io::Error),
    #[error("{death} at tick {tick}; the run was stopped{}", last_output(.output))]
    ProcessDied {
        death: Death,
        tick: u64,
        output: String,
    },
    /// The world or the radar ended before the run was ready.
    #[error("{death} before the run was ready; the run was stopped{}", last_output(.output))]
    DiedAtStart { death: Death, output: String },
    /// A robot's program ended by itself before it was ready (a wrong
    /// program, a crash at connect, a refused protocol): a start failure,
    /// not a robot lost in the run.
    #[error(
        "could not start the run: {death} before it was ready{}{}{}",
        command.as_ref().map(|c| format!(" (its command: {c})")).unwrap_or_default(),
        last_output(.output),
        if hint.is_empty() { String::new() } else { format!("\n  {hint}") }
    )]
    FailedAtStart {
        death: Death,
        /// An `[[agent]]`'s program and arguments, and where it ran.
        command: Option<String>,
        output: String,
        /// What else would help (which interpreter ran a Python agent, and
        /// how to run one with the package); empty if nothing.
        hint: String,
    },
    #[error("no progress for {seconds:.1} s at tick {tick}: {who}; the run was stopped")]
    Stalled {
        tick: u64,
        seconds: f64,
        /// Who did not answer, in words.
        who: String,
    },
    #[error("interrupted at tick {tick}; the run was stopped and cleaned up")]
    Interrupted {
        tick: u64,
        /// The scores of ticks 0 to `tick`, marked interrupted, once the
        /// run had a tick (none when it was stopped before its first).
        summary: Option<Box<Summary>>,
    },
    #[error(transparent)]
    Output(#[from] ResultsError),
    /// A host could not serve the run (unreachable, a refused token, a
    /// program it may not run), or was lost before the run was ready.
    #[error("could not start the run: {0}")]
    Host(#[from] crate::remote::HostError),
    #[error("could not start the run: host {host:?} was lost before the run was ready: {why}")]
    HostLostAtStart { host: String, why: String },
    #[error("could not start the run: it has [[host]]s but this build reaches no other host")]
    NoTransport,
    /// A remote robot's program ended by itself before it was ready.
    #[error(
        "could not start the run: robot {id} on host {host} ended ({status}) before it was ready{}",
        last_output(.output)
    )]
    RemoteFailedAtStart {
        id: u32,
        host: String,
        status: String,
        output: String,
    },
}

/// A run's failure, said to be the shared-memory file system's fault when
/// that is full or a process died of SIGBUS (whatever else the processes
/// reported on the way down).
pub(super) fn name_a_full_shm(error: RunError) -> RunError {
    let sigbus = match &error {
        RunError::ProcessDied { death, .. }
        | RunError::DiedAtStart { death, .. }
        | RunError::FailedAtStart { death, .. } => death.status.signal() == Some(libc::SIGBUS),
        _ => false,
    };
    let dies_of_it = matches!(
        error,
        RunError::ProcessDied { .. }
            | RunError::DiedAtStart { .. }
            | RunError::FailedAtStart { .. }
            | RunError::Services(_)
            | RunError::NotReady { .. }
            | RunError::Stalled { .. }
    );
    if !dies_of_it {
        return error;
    }
    match crate::limits::shared_memory_full(Path::new(swarm_protocol::domain::SHM_DIR), sigbus) {
        Some(full) => RunError::OutOfSharedMemory {
            cause: Box::new(error),
            full,
        },
        None => error,
    }
}

/// A process's last output, for an error message; nothing if it said
/// nothing.
fn last_output(output: &str) -> String {
    let lines: Vec<&str> = output.lines().filter(|l| !l.trim().is_empty()).collect();
    if lines.is_empty() {
        return String::new();
    }
    let shown = &lines[lines.len().saturating_sub(12)..];
    format!("; its last output:\n    {}", shown.join("\n    "))
}

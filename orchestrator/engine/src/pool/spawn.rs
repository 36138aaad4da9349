//! Starting a pool's processes: the world, the radar and robot-agent
//! robots behind the gate, each `[[agent]]`'s program with its environment
//! and log, and the wait until every process is ready.

use std::collections::BTreeMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use swarm_protocol::Domain;
use swarm_protocol::services::Ipc;

use super::{OUTPUT_GRACE, RunError, RunOptions};
use crate::progress::Startup;
use crate::readiness::Readiness;
use crate::remote::{HostEvent, Place, RemoteHosts, place_of};
use crate::scenario::{Agent, Host, agent_of};
use crate::supervisor::{LogFile, Program, Role, Supervisor, describe};

fn domain_args(domain: &Domain, robots: u32) -> Vec<String> {
    vec![
        "--domain".into(),
        domain.prefix().into(),
        "--root".into(),
        domain.root().display().to_string(),
        "--robots".into(),
        robots.to_string(),
    ]
}

fn spawn_err(role: Role, program: &std::path::Path) -> impl FnOnce(std::io::Error) -> RunError {
    let program = program.to_path_buf();
    move |source| RunError::Spawn {
        role,
        program,
        source,
    }
}

/// Starts the world, the radar and every robot of this machine that runs
/// `robot-agent`, all behind the supervisor's gate.
pub(super) fn spawn_own(
    supervisor: &mut Supervisor,
    robots: u32,
    agents: &[Agent],
    hosts: &[Host],
    options: &RunOptions,
    domain: &Domain,
) -> Result<(), RunError> {
    let exe = &options.executable;
    let mut common = domain_args(domain, robots);
    common.push("--gated".into());
    supervisor
        .spawn_gated(Role::World, exe, &common)
        .map_err(spawn_err(Role::World, exe))?;
    report_startup(options, robots, 1);
    let mut radar_args = common.clone();
    radar_args.extend(["--threads".into(), options.radar_threads.to_string()]);
    supervisor
        .spawn_gated(Role::Radar, exe, &radar_args)
        .map_err(spawn_err(Role::Radar, exe))?;
    report_startup(options, robots, 2);
    let own_robots = (1..=robots)
        .filter(|id| agent_of(agents, *id).is_none() && place_of(hosts, *id) == Place::Here);
    for (started, id) in (3..).zip(own_robots) {
        let mut args = common.clone();
        args.extend(["--id".into(), id.to_string()]);
        let role = Role::Robot(id);
        supervisor
            .spawn_gated(role, exe, &args)
            .map_err(spawn_err(role, exe))?;
        report_startup(options, robots, started);
    }
    Ok(())
}

/// Tells the caller, if it asked, that `started` processes have been
/// spawned (none is ready before all are).
pub(super) fn report_startup(options: &RunOptions, robots: u32, started: u32) {
    if let Some(progress) = &options.startup_progress {
        progress.starting(Startup {
            processes: robots + 2,
            started,
            ready: 0,
        });
    }
}

/// The file robot `id`'s output is written to, if the run keeps agents'
/// output: created (emptied) when `fresh`, else appended to.
pub(super) fn agent_log(
    options: &RunOptions,
    id: u32,
    fresh: bool,
) -> Result<Option<LogFile>, RunError> {
    let Some(dir) = &options.agent_logs else {
        return Ok(None);
    };
    let path = dir.join(format!("{id}.log"));
    let err = |source| RunError::AgentLog {
        id,
        path: path.clone(),
        source,
    };
    std::fs::create_dir_all(dir).map_err(err)?;
    // Never a device or a fifo under the log's name.
    let path = swarm_results::output_target(&path)
        .map_err(|e| err(std::io::Error::other(e.to_string())))?;
    let file = std::fs::OpenOptions::new()
        .create(true)
        .append(!fresh)
        .write(true)
        .truncate(fresh)
        .open(&path)
        .map_err(err)?;
    Ok(Some(LogFile { path, file }))
}

/// Starts robot `id` now (its services exist): `robot-agent`, or the
/// program an `[[agent]]` names, taking its own arguments then the
/// protocol's (which its environment holds too), run in the agent's folder,
/// its output also copied to `log`.
pub fn spawn_robot(
    supervisor: &mut Supervisor,
    id: u32,
    robots: u32,
    agents: &[Agent],
    options: &RunOptions,
    domain: &Domain,
    log: Option<LogFile>,
) -> Result<(), RunError> {
    let mut args = domain_args(domain, robots);
    args.extend(["--id".into(), id.to_string()]);
    let role = Role::Robot(id);
    let exe = &options.executable;
    let Some(agent) = agent_of(agents, id) else {
        supervisor
            .spawn(role, exe, &args)
            .map_err(spawn_err(role, exe))?;
        return Ok(());
    };
    let dir = agent.working_dir();
    let executable = agent.resolved_program(&dir);
    // argv[0] as a shell gives it: the path when the program is a path, the
    // bare name otherwise. An interpreter finds its installation from it (a
    // virtual environment's python3 started as plain "python3" would take
    // the system's packages).
    let name = agent.program_name();
    let arg0 = executable.display().to_string();
    let program = Program {
        label: crate::agent_program::label(agent, id),
        env: crate::agent_program::environment(domain, robots, id, exe, agent),
        arg0,
        args: agent.own_args().iter().cloned().chain(args).collect(),
        dir: dir.clone(),
        log,
        executable: executable.clone(),
    };
    supervisor
        .spawn_program(role, program)
        .map_err(|source| RunError::AgentSpawn {
            id,
            program: format!("{:?}", name.display().to_string()),
            looked: looked_for(name, &executable, &dir),
            source,
        })?;
    Ok(())
}

/// Where an `[[agent]]`'s program `name` was looked for, as the clause of a
/// start failure.
fn looked_for(name: &Path, executable: &Path, dir: &Path) -> String {
    if !dir.is_dir() {
        format!(" (its folder {} cannot be entered)", dir.display())
    } else if name.is_absolute() {
        String::new()
    } else if executable == name {
        format!(" (looked for in PATH; it runs in {})", dir.display())
    } else {
        format!(
            " (looked for in {}, as {})",
            dir.display(),
            executable.display()
        )
    }
}

/// Waits until every process has said it is ready. A robot killed
/// before (SIGKILL: someone else did it) is destroyed at the first tick; a
/// robot whose program ended by itself before it was ready, or the world or
/// the radar ending, is a start failure. Returns how the dead robots died.
pub(super) fn wait_until_ready(
    supervisor: &mut Supervisor,
    mut remote: Option<&mut Box<dyn RemoteHosts>>,
    ready: &Listener<Ipc>,
    mut readiness: Readiness,
    agents: &[Agent],
    options: &RunOptions,
    interrupted: &AtomicBool,
) -> Result<BTreeMap<u32, String>, RunError> {
    let mut died = BTreeMap::new();
    let deadline = Instant::now() + options.startup_timeout;
    let mut told = None;
    while !readiness.complete() {
        let _ = swarm_protocol::wait::wait(ready, Duration::from_millis(5), |a| {
            readiness.ready(a.id.as_value())
        });
        if let Some(progress) = &options.startup_progress {
            let now = readiness.startup();
            if told.replace(now) != Some(now) {
                progress.starting(now);
            }
        }
        for death in supervisor.poll() {
            let output = || supervisor.output_tail(death.role, OUTPUT_GRACE);
            match death.role {
                Role::Robot(id) if readiness.is_ready(id) || death.was_killed() => {
                    died.insert(id, describe(death.status));
                    readiness.died(id);
                }
                Role::Robot(id) => {
                    let agent = agent_of(agents, id);
                    let command = agent.map(|a| {
                        format!(
                            "{}, run in {}",
                            a.shown_command(),
                            a.working_dir().display()
                        )
                    });
                    let output = output();
                    let hint = agent.map_or_else(String::new, |a| {
                        crate::agent_program::start_failure_hint(a, &output)
                    });
                    return Err(RunError::FailedAtStart {
                        death,
                        command,
                        output,
                        hint,
                    });
                }
                _ => {
                    let output = output();
                    return Err(RunError::DiedAtStart { death, output });
                }
            }
        }
        for event in remote.as_mut().map(|r| r.poll()).unwrap_or_default() {
            match event {
                HostEvent::RobotEnded {
                    id, status, killed, ..
                } if killed || readiness.is_ready(id) => {
                    died.insert(id, status);
                    readiness.died(id);
                }
                HostEvent::RobotEnded {
                    id,
                    host,
                    status,
                    output,
                    ..
                } => {
                    return Err(RunError::RemoteFailedAtStart {
                        id,
                        host,
                        status,
                        output,
                    });
                }
                HostEvent::HostLost { host, why, .. } => {
                    return Err(RunError::HostLostAtStart { host, why });
                }
            }
        }
        if interrupted.load(Ordering::Relaxed) {
            return Err(RunError::Interrupted {
                tick: 0,
                summary: None,
            });
        }
        if crate::shm_fault::faulted() {
            return Err(RunError::SharedMemoryFull { tick: 0 });
        }
        if Instant::now() > deadline {
            return Err(RunError::NotReady {
                after: options.startup_timeout,
                missing: readiness.missing(),
            });
        }
    }
    Ok(died)
}

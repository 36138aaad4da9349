//! One run: a fresh domain, the processes, the start signal, the frames,
//! the score, and a cleanup that happens however the run ends.

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::prelude::EventId;
use swarm_protocol::services::{FRAME_BUFFER, control, radar_ready_id, world_ready_id};
use swarm_protocol::{Domain, RunStatus, Services};
use world_server::world::WorldParams;

use crate::scenario::{ControllerKind, Scenario};
use crate::score::{Frame, Summary, summarize};
use crate::supervisor::{Death, Role, Supervisor};

/// How often the orchestrator drains frames and checks its children.
const FRAME_POLL: Duration = Duration::from_millis(2);

/// How the orchestrator runs processes; not part of the scenario.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// The multi-call binary to start every process from (normally `swarm`).
    pub executable: PathBuf,
    /// Where domain root folders go (the system temp dir when `None`).
    pub domain_base: Option<PathBuf>,
    /// Put into the domain's name, so a run's resources can be found.
    pub domain_tag: Option<String>,
    /// Longest wait for all processes to be ready.
    pub startup_timeout: Duration,
    /// Longest time without a new frame before the run is declared stuck.
    pub stall_timeout: Duration,
}

impl RunOptions {
    pub fn new(executable: PathBuf) -> Self {
        Self {
            executable,
            domain_base: None,
            domain_tag: None,
            startup_timeout: Duration::from_secs(30),
            stall_timeout: Duration::from_secs(10),
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RunError {
    #[error("could not start the run: {0}")]
    Start(String),
    #[error("{death} at tick {tick}; the run was stopped")]
    ProcessDied { death: Death, tick: u64 },
    #[error("{death} before the run was ready; the run was stopped")]
    DiedAtStart { death: Death },
    #[error("no progress for {seconds:.1} s at tick {tick}; the run was stopped")]
    Stalled { tick: u64, seconds: f64 },
    #[error("interrupted at tick {tick}; the run was stopped and cleaned up")]
    Interrupted { tick: u64 },
}

impl RunError {
    pub fn exit_code(&self) -> u8 {
        match self {
            RunError::Interrupted { .. } => crate::exit_codes::INTERRUPTED,
            _ => crate::exit_codes::RUN_FAILED,
        }
    }
}

/// A completed run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub summary: Summary,
    pub frames: Vec<Frame>,
}

/// The world's parameters, from the scenario.
pub fn world_params(s: &Scenario) -> WorldParams {
    WorldParams {
        robots: s.robots,
        seed: s.seed,
        dt_s: s.dt_s,
        max_time_s: s.max_time_s,
        rendezvous_km: s.rendezvous_km,
        max_speed_km_s: s.dynamics.max_speed_km_s,
        noise_km: s.dynamics.noise_km,
        anchor: s.dynamics.anchor,
        initial_range_km: s.radar.initial_range_km,
        max_range_km: s.radar.max_range_km,
        workspace_km: s.workspace.size_km,
        placements: s.robot.iter().map(|p| (p.id, p.position_km)).collect(),
    }
}

fn domain_args(domain: &Domain) -> Vec<String> {
    vec![
        "--domain".into(),
        domain.prefix().into(),
        "--root".into(),
        domain.root().display().to_string(),
    ]
}

fn robot_args(s: &Scenario, domain: &Domain, id: u32) -> Vec<String> {
    let kind = if id == s.dynamics.anchor {
        "static"
    } else {
        match s.controller.kind {
            ControllerKind::P => "P",
            ControllerKind::R => "R",
        }
    };
    let mut args = domain_args(domain);
    args.extend([
        "--id".into(),
        id.to_string(),
        "--robots".into(),
        s.robots.to_string(),
        "--controller".into(),
        kind.into(),
        "--max-speed-km-s".into(),
        s.dynamics.max_speed_km_s.to_string(),
        "--dt-s".into(),
        s.dt_s.to_string(),
        "--lambda-steps".into(),
        s.controller.lambda_steps.to_string(),
        "--n-min".into(),
        s.controller.n_min.to_string(),
        "--range-step-km".into(),
        s.controller.range_step_km.to_string(),
        "--max-range-km".into(),
        s.radar.max_range_km.to_string(),
    ]);
    if s.controller.clamp_to_target {
        args.push("--clamp-to-target".into());
    }
    args
}

/// Cleans up a run however it ends: every child terminated and reaped,
/// then the domain's files removed. Dropped last, after the orchestrator's
/// own ports.
struct RunResources {
    supervisor: Supervisor,
    domain: Domain,
}

impl Drop for RunResources {
    fn drop(&mut self) {
        self.supervisor.terminate_all(Duration::from_millis(500));
        if let Err(e) = self.domain.remove() {
            eprintln!("swarm: warning: {e}");
        }
    }
}

/// Runs one scenario to completion. `interrupted` is checked throughout;
/// when it becomes true the run is stopped and cleaned up.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    interrupted: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    let robots = scenario.robots;
    let domain = Domain::unique(
        options.domain_base.as_deref(),
        options.domain_tag.as_deref(),
    )
    .map_err(|e| RunError::Start(e.to_string()))?;
    let mut resources = RunResources {
        supervisor: Supervisor::new(),
        domain,
    };
    let domain = resources.domain.clone();
    domain
        .create_root()
        .map_err(|e| RunError::Start(e.to_string()))?;
    let world_config = domain.root().join("world.json");
    std::fs::write(
        &world_config,
        serde_json::to_string(&world_params(scenario)).expect("params serialise"),
    )
    .map_err(|e| RunError::Start(format!("cannot write {}: {e}", world_config.display())))?;

    // The orchestrator's ports exist before any child, so the world's first
    // frame always has a reader.
    let start_err = |e: swarm_protocol::ServiceError| RunError::Start(e.to_string());
    let services =
        Services::new("orchestrator", &domain.iceoryx_config(), robots).map_err(start_err)?;
    let frames_in = services.frame_subscriber(FRAME_BUFFER).map_err(start_err)?;
    let ready = services.ready_listener().map_err(start_err)?;
    let control = services.control_notifier().map_err(start_err)?;

    let started = Instant::now();
    spawn_all(
        &mut resources.supervisor,
        scenario,
        options,
        &domain,
        &world_config,
    )?;
    wait_until_ready(
        &mut resources.supervisor,
        &ready,
        robots,
        options,
        interrupted,
    )?;
    let startup_s = started.elapsed().as_secs_f64();

    control
        .notify_with_custom_event_id(EventId::new(control::START))
        .map_err(|e| RunError::Start(format!("cannot signal the start: {e:?}")))?;
    let ticking = Instant::now();
    let mut frames: Vec<Frame> = Vec::with_capacity(scenario.horizon_ticks() as usize + 1);
    let mut last_progress = Instant::now();
    loop {
        let mut progressed = false;
        while let Ok(Some(sample)) = frames_in.receive() {
            let header = *sample.user_header();
            frames.push(Frame {
                tick: header.tick,
                published_ns: header.published_ns,
                status: header.status().unwrap_or(RunStatus::Running),
                bodies: sample.payload().to_vec(),
            });
            progressed = true;
        }
        let tick = frames.last().map_or(0, |f| f.tick);
        if frames.last().is_some_and(|f| f.status.is_final()) {
            break;
        }
        if let Some(death) = resources.supervisor.poll().into_iter().next() {
            return Err(RunError::ProcessDied { death, tick });
        }
        if interrupted.load(Ordering::Relaxed) {
            return Err(RunError::Interrupted { tick });
        }
        if progressed {
            last_progress = Instant::now();
        } else if last_progress.elapsed() > options.stall_timeout {
            return Err(RunError::Stalled {
                tick,
                seconds: last_progress.elapsed().as_secs_f64(),
            });
        }
        // Frames wait in the subscriber's buffer: draining them in batches
        // keeps the orchestrator from competing with the tick for a core.
        std::thread::sleep(FRAME_POLL);
    }
    let wall_s = ticking.elapsed().as_secs_f64();

    // Every frame is in: let the world go; the radar and the robots leave
    // by themselves on the final frame.
    let _ = control.notify_with_custom_event_id(EventId::new(control::SHUTDOWN));
    if !resources.supervisor.wait_all(Duration::from_secs(2)) {
        for (role, pid) in resources.supervisor.running() {
            eprintln!("swarm: warning: {role} (pid {pid}) did not leave in time");
        }
    }
    drop((frames_in, ready, control, services));
    let summary = summarize(scenario, &frames, wall_s, startup_s);
    drop(resources);
    Ok(RunOutcome { summary, frames })
}

fn spawn_all(
    supervisor: &mut Supervisor,
    scenario: &Scenario,
    options: &RunOptions,
    domain: &Domain,
    world_config: &Path,
) -> Result<(), RunError> {
    let exe = &options.executable;
    let spawn_err = |role: Role, e: std::io::Error| {
        RunError::Start(format!("cannot start {role} from {}: {e}", exe.display()))
    };
    let mut world = domain_args(domain);
    world.extend(["--config".into(), world_config.display().to_string()]);
    supervisor
        .spawn(Role::World, exe, &world)
        .map_err(|e| spawn_err(Role::World, e))?;
    let mut radar = domain_args(domain);
    radar.extend([
        "--robots".into(),
        scenario.robots.to_string(),
        "--seed".into(),
        scenario.seed.to_string(),
        "--noise-km".into(),
        scenario.radar.noise_km.to_string(),
    ]);
    supervisor
        .spawn(Role::Radar, exe, &radar)
        .map_err(|e| spawn_err(Role::Radar, e))?;
    for id in 1..=scenario.robots {
        supervisor
            .spawn(Role::Robot(id), exe, &robot_args(scenario, domain, id))
            .map_err(|e| spawn_err(Role::Robot(id), e))?;
    }
    Ok(())
}

fn wait_until_ready(
    supervisor: &mut Supervisor,
    ready: &iceoryx2::port::listener::Listener<swarm_protocol::services::Ipc>,
    robots: u32,
    options: &RunOptions,
    interrupted: &AtomicBool,
) -> Result<(), RunError> {
    let expected = robots as usize + 2;
    let mut seen = vec![false; radar_ready_id(robots) + 1];
    let mut count = 0;
    let deadline = Instant::now() + options.startup_timeout;
    while count < expected {
        let _ = ready.timed_wait(
            |a| {
                let id = a.id.as_value();
                if (1..=radar_ready_id(robots)).contains(&id) && !seen[id] {
                    seen[id] = true;
                    count += 1;
                }
            },
            Duration::from_millis(5),
        );
        if let Some(death) = supervisor.poll().into_iter().next() {
            return Err(RunError::DiedAtStart { death });
        }
        if interrupted.load(Ordering::Relaxed) {
            return Err(RunError::Interrupted { tick: 0 });
        }
        if Instant::now() > deadline {
            let mut missing: Vec<String> = (1..=robots)
                .filter(|id| !seen[*id as usize])
                .map(|id| format!("robot-agent {id}"))
                .collect();
            if !seen[world_ready_id(robots)] {
                missing.push("world-server".into());
            }
            if !seen[radar_ready_id(robots)] {
                missing.push("radar-emulator".into());
            }
            return Err(RunError::Start(format!(
                "not ready after {:?}: {}",
                options.startup_timeout,
                missing.join(", ")
            )));
        }
    }
    Ok(())
}

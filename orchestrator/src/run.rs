//! One run: a fresh domain, the processes, the start signal, the frames,
//! the score, and a cleanup that happens however the run ends.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_protocol::services::{
    ConfigPublisher, FRAME_BUFFER, FrameSubscriber, Ipc, control, radar_ready_id, world_ready_id,
};
use swarm_protocol::{ControllerCode, Domain, Placement, RunConfig, RunStatus, Services};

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

/// The run config sample of a scenario: everything any process needs to
/// know about the run.
pub fn run_config(s: &Scenario, run: u64) -> RunConfig {
    RunConfig {
        run,
        seed: s.seed,
        robots: s.robots,
        anchor: s.dynamics.anchor,
        dt_s: s.dt_s,
        max_time_s: s.max_time_s,
        rendezvous_km: s.rendezvous_km,
        workspace_km: s.workspace.size_km,
        max_speed_km_s: s.dynamics.max_speed_km_s,
        process_noise_km: s.dynamics.noise_km,
        initial_range_km: s.radar.initial_range_km,
        max_range_km: s.radar.max_range_km,
        radar_noise_km: s.radar.noise_km,
        range_step_km: s.controller.range_step_km,
        controller: match s.controller.kind {
            ControllerKind::P => ControllerCode::P as u32,
            ControllerKind::R => ControllerCode::R as u32,
        },
        n_min: s.controller.n_min,
        lambda_steps: s.controller.lambda_steps,
        clamp_to_target: u32::from(s.controller.clamp_to_target),
    }
}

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

/// Cleans up however the processes end: every child terminated and reaped,
/// then the domain's files removed.
struct Resources {
    supervisor: Supervisor,
    domain: Domain,
}

impl Drop for Resources {
    fn drop(&mut self) {
        self.supervisor.terminate_all(Duration::from_millis(500));
        if let Err(e) = self.domain.remove() {
            eprintln!("swarm: warning: {e}");
        }
    }
}

/// The processes of N robots in one domain, ready to serve runs one after
/// another. A run that fails leaves the pool unusable: drop it and start a
/// new one.
pub struct Pool {
    // Fields drop in this order: the orchestrator's ports, then its node,
    // then the children and the domain's files.
    frames_in: FrameSubscriber,
    control: Notifier<Ipc>,
    configs: ConfigPublisher,
    /// Owns the orchestrator's node: kept for as long as its ports.
    _services: Services,
    resources: Resources,
    robots: u32,
    runs: u64,
    startup_s: f64,
    usable: bool,
}

impl Pool {
    /// Creates a fresh domain, spawns the world, the radar and `robots`
    /// robots, and waits until all are ready.
    pub fn start(
        robots: u32,
        options: &RunOptions,
        interrupted: &AtomicBool,
    ) -> Result<Self, RunError> {
        let domain = Domain::unique(
            options.domain_base.as_deref(),
            options.domain_tag.as_deref(),
        )
        .map_err(|e| RunError::Start(e.to_string()))?;
        let mut resources = Resources {
            supervisor: Supervisor::new(),
            domain,
        };
        let domain = resources.domain.clone();
        domain
            .create_root()
            .map_err(|e| RunError::Start(e.to_string()))?;
        // The orchestrator's ports exist before any child, so the world's
        // first frame always has a reader.
        let start_err = |e: swarm_protocol::ServiceError| RunError::Start(e.to_string());
        let services =
            Services::new("orchestrator", &domain.iceoryx_config(), robots).map_err(start_err)?;
        let frames_in = services.frame_subscriber(FRAME_BUFFER).map_err(start_err)?;
        let ready = services.ready_listener().map_err(start_err)?;
        let control = services.control_notifier().map_err(start_err)?;
        let configs = services.config_publisher().map_err(start_err)?;

        let started = Instant::now();
        spawn_all(&mut resources.supervisor, robots, options, &domain)?;
        wait_until_ready(
            &mut resources.supervisor,
            &ready,
            robots,
            options,
            interrupted,
        )?;
        Ok(Self {
            frames_in,
            control,
            configs,
            _services: services,
            resources,
            robots,
            runs: 0,
            startup_s: started.elapsed().as_secs_f64(),
            usable: true,
        })
    }

    pub fn robots(&self) -> u32 {
        self.robots
    }

    /// Whether the pool can serve another run (its last one completed).
    pub fn is_usable(&self) -> bool {
        self.usable
    }

    /// Runs one scenario (of this pool's N) to completion.
    pub fn run(
        &mut self,
        scenario: &Scenario,
        options: &RunOptions,
        interrupted: &AtomicBool,
    ) -> Result<RunOutcome, RunError> {
        assert_eq!(
            scenario.robots, self.robots,
            "a pool serves runs of its own N"
        );
        assert!(self.usable, "a failed pool serves no more runs");
        self.usable = false;
        self.runs += 1;
        let run = self.runs;
        let placements: Vec<Placement> = scenario
            .robot
            .iter()
            .map(|p| Placement {
                position_km: p.position_km,
                id: p.id,
                _reserved: 0,
            })
            .collect();
        let sample = self
            .configs
            .loan_slice_uninit(placements.len())
            .map_err(|e| RunError::Start(format!("cannot loan the run config: {e:?}")))?;
        let mut sample = sample.write_from_slice(&placements);
        *sample.user_header_mut() = run_config(scenario, run);
        sample
            .send()
            .map_err(|e| RunError::Start(format!("cannot publish the run config: {e:?}")))?;
        self.control
            .notify_with_custom_event_id(EventId::new(control::START))
            .map_err(|e| RunError::Start(format!("cannot signal the start: {e:?}")))?;

        let ticking = Instant::now();
        let mut frames: Vec<Frame> = Vec::with_capacity(scenario.horizon_ticks() as usize + 1);
        let mut last_progress = Instant::now();
        loop {
            let mut progressed = false;
            while let Ok(Some(sample)) = self.frames_in.receive() {
                let header = *sample.user_header();
                if header.run != run {
                    continue;
                }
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
            if let Some(death) = self.resources.supervisor.poll().into_iter().next() {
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
        // Start-up is this run's only if it started the pool.
        let startup_s = if run == 1 { self.startup_s } else { 0.0 };
        self.usable = true;
        Ok(RunOutcome {
            summary: summarize(scenario, &frames, wall_s, startup_s),
            frames,
        })
    }

    /// Lets every process leave by itself (the world on SHUTDOWN, the radar
    /// and the robots after it), then terminates what is left and removes
    /// the domain.
    pub fn close(mut self) {
        if self.usable {
            let _ = self
                .control
                .notify_with_custom_event_id(EventId::new(control::SHUTDOWN));
            if !self.resources.supervisor.wait_all(Duration::from_secs(2)) {
                for (role, pid) in self.resources.supervisor.running() {
                    eprintln!("swarm: warning: {role} (pid {pid}) did not leave in time");
                }
            }
        }
        // Dropping terminates whatever is left and removes the domain.
    }
}

/// Runs one scenario in processes of its own.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    interrupted: &AtomicBool,
) -> Result<RunOutcome, RunError> {
    let mut pool = Pool::start(scenario.robots, options, interrupted)?;
    let outcome = pool.run(scenario, options, interrupted);
    pool.close();
    outcome
}

fn spawn_all(
    supervisor: &mut Supervisor,
    robots: u32,
    options: &RunOptions,
    domain: &Domain,
) -> Result<(), RunError> {
    let exe = &options.executable;
    let spawn_err = |role: Role, e: std::io::Error| {
        RunError::Start(format!("cannot start {role} from {}: {e}", exe.display()))
    };
    let common = domain_args(domain, robots);
    supervisor
        .spawn(Role::World, exe, &common)
        .map_err(|e| spawn_err(Role::World, e))?;
    supervisor
        .spawn(Role::Radar, exe, &common)
        .map_err(|e| spawn_err(Role::Radar, e))?;
    for id in 1..=robots {
        let mut args = common.clone();
        args.extend(["--id".into(), id.to_string()]);
        supervisor
            .spawn(Role::Robot(id), exe, &args)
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

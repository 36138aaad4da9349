//! One run: a fresh domain, the processes, the start signal, the frames,
//! the score, and a cleanup that happens however the run ends.

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use std::collections::BTreeMap;

use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_protocol::services::{
    AllServices, ConfigPublisher, DeathsPublisher, FRAME_BUFFER, FailuresPublisher,
    FrameSubscriber, Ipc, control, deaths_event_id, radar_ready_id, world_ready_id,
};
use swarm_protocol::{DeathNotice, Domain, Placement, RunConfig, RunStatus, RunTag, Services};

use crate::failures::Agent;

use crate::scenario::Scenario;
use crate::score::{Frame, Summary, summarize};
use crate::supervisor::{Death, Role, Supervisor, describe};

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
        controller: s.controller.kind.code(),
        n_min: s.controller.n_min,
        lambda_steps: s.controller.lambda_steps,
        clamp_to_target: u32::from(s.controller.clamp_to_target),
        robot_timeout_ms: s.clock.robot_timeout_ms,
        _reserved: 0,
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
    failures_out: FailuresPublisher,
    deaths_out: DeathsPublisher,
    radar_news: Notifier<Ipc>,
    /// Every service of the run, created before any child started.
    _all_services: AllServices,
    /// Owns the orchestrator's node: kept for as long as its ports.
    _services: Services,
    resources: Resources,
    robots: u32,
    agents: Vec<Agent>,
    runs: u64,
    startup_s: f64,
    /// The last run completed: the processes can be shut down in order.
    usable: bool,
    /// A robot died in the last run: the pool needs new robots.
    lost_robots: bool,
    /// Robots whose processes died before the first run started, and how.
    died_at_start: BTreeMap<u32, String>,
}

impl Pool {
    /// Creates a fresh domain, spawns the world, the radar and `robots`
    /// robots (`robot-agent`, or the program an `[[agent]]` names), and
    /// waits until all are ready.
    pub fn start(
        robots: u32,
        agents: &[Agent],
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
        let all_services = services.create_all().map_err(start_err)?;
        let frames_in = services.frame_subscriber(FRAME_BUFFER).map_err(start_err)?;
        let ready = services.ready_listener().map_err(start_err)?;
        let control = services.control_notifier().map_err(start_err)?;
        let configs = services.config_publisher().map_err(start_err)?;
        let failures_out = services.failures_publisher().map_err(start_err)?;
        let deaths_out = services.deaths_publisher().map_err(start_err)?;
        let radar_news = services.command_ready_notifier().map_err(start_err)?;

        let started = Instant::now();
        spawn_all(&mut resources.supervisor, robots, agents, options, &domain)?;
        let died_at_start = wait_until_ready(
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
            failures_out,
            deaths_out,
            radar_news,
            _all_services: all_services,
            _services: services,
            resources,
            robots,
            agents: agents.to_vec(),
            runs: 0,
            startup_s: started.elapsed().as_secs_f64(),
            usable: true,
            lost_robots: false,
            died_at_start,
        })
    }

    /// Whether the pool can serve `scenario` next: its last run completed
    /// with every robot alive, and it has the scenario's N and agents.
    pub fn serves(&self, scenario: &Scenario) -> bool {
        self.usable
            && !self.lost_robots
            && self.robots == scenario.robots
            && self.agents == scenario.agent
    }

    /// Runs one scenario (of this pool's N) to completion.
    pub fn run(
        &mut self,
        scenario: &Scenario,
        options: &RunOptions,
        interrupted: &AtomicBool,
    ) -> Result<RunOutcome, RunError> {
        assert!(
            self.serves(scenario),
            "a pool serves only runs it was made for"
        );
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
        let specs = crate::failures::specs(scenario);
        let sample = self
            .failures_out
            .loan_slice_uninit(specs.len())
            .map_err(|e| RunError::Start(format!("cannot loan the failure schedule: {e:?}")))?;
        let mut sample = sample.write_from_slice(&specs);
        *sample.user_header_mut() = RunTag { run };
        sample
            .send()
            .map_err(|e| RunError::Start(format!("cannot publish the failure schedule: {e:?}")))?;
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
        // What the world has destroyed so far, and how robots died that the
        // world had not destroyed (reported to the radar).
        let mut destroyed = vec![false; self.robots as usize];
        let mut how_died = std::mem::take(&mut self.died_at_start);
        for &id in how_died.keys() {
            self.report_death(run, id)?;
        }
        let mut last_progress = Instant::now();
        loop {
            let mut progressed = false;
            while let Ok(Some(sample)) = self.frames_in.receive() {
                let header = *sample.user_header();
                if header.run != run {
                    continue;
                }
                let frame = Frame {
                    tick: header.tick,
                    published_ns: header.published_ns,
                    status: header.status().unwrap_or(RunStatus::Running),
                    no_cut_vertex: header.no_cut_vertex,
                    bodies: sample.payload().to_vec(),
                };
                drop(sample);
                // The world decided these deaths (a schedule, a deadline):
                // the processes die for real now.
                for (index, body) in frame.bodies.iter().enumerate() {
                    if !body.is_alive() && !destroyed[index] {
                        destroyed[index] = true;
                        let cause = body.body().death;
                        if cause.is_some_and(swarm_model::DeathCause::needs_kill) {
                            self.resources
                                .supervisor
                                .kill(Role::Robot(index as u32 + 1));
                        }
                    }
                }
                frames.push(frame);
                progressed = true;
            }
            let tick = frames.last().map_or(0, |f| f.tick);
            if frames.last().is_some_and(|f| f.status.is_final()) {
                break;
            }
            for death in self.resources.supervisor.poll() {
                let Role::Robot(id) = death.role else {
                    // The world or the radar: the run cannot go on.
                    return Err(RunError::ProcessDied { death, tick });
                };
                if destroyed[id as usize - 1] {
                    continue;
                }
                // A death nobody scheduled: the radar stops waiting for the
                // robot and the world destroys it at once.
                how_died.insert(id, describe(death.status));
                self.report_death(run, id)?;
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
        // A pool that lost robots needs new ones: it serves no more runs.
        self.lost_robots = destroyed.iter().any(|d| *d);
        self.usable = true;
        let summary = summarize(scenario, &frames, wall_s, startup_s, &how_died);
        Ok(RunOutcome { summary, frames })
    }

    /// Tells the radar that robot `id`'s process died.
    fn report_death(&self, run: u64, id: u32) -> Result<(), RunError> {
        let notice = DeathNotice {
            run,
            robot: id,
            _reserved: 0,
        };
        self.deaths_out
            .send_copy(notice)
            .map_err(|e| RunError::Start(format!("cannot report robot {id}'s death: {e:?}")))?;
        self.radar_news
            .notify_with_custom_event_id(EventId::new(deaths_event_id(self.robots)))
            .map_err(|e| RunError::Start(format!("cannot report robot {id}'s death: {e:?}")))?;
        Ok(())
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
    let mut pool = Pool::start(scenario.robots, &scenario.agent, options, interrupted)?;
    let outcome = pool.run(scenario, options, interrupted);
    pool.close();
    outcome
}

fn spawn_all(
    supervisor: &mut Supervisor,
    robots: u32,
    agents: &[Agent],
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
        let role = Role::Robot(id);
        match agents.iter().find(|a| a.id == id) {
            None => supervisor.spawn(role, exe, &args),
            Some(agent) => {
                args.extend(agent.args.iter().cloned());
                let arg0 = agent.program.file_name().map_or_else(
                    || agent.program.display().to_string(),
                    |n| n.to_string_lossy().into_owned(),
                );
                supervisor.spawn_named(role, &agent.program, &arg0, &args)
            }
        }
        .map_err(|e| match agents.iter().find(|a| a.id == id) {
            Some(agent) => RunError::Start(format!(
                "cannot start robot {id}'s agent {}: {e}",
                agent.program.display()
            )),
            None => spawn_err(role, e),
        })?;
    }
    Ok(())
}
fn wait_until_ready(
    supervisor: &mut Supervisor,
    ready: &iceoryx2::port::listener::Listener<swarm_protocol::services::Ipc>,
    robots: u32,
    options: &RunOptions,
    interrupted: &AtomicBool,
) -> Result<BTreeMap<u32, String>, RunError> {
    let mut expected = robots as usize + 2;
    // Robots that die before the start are destroyed at the first tick;
    // the world or the radar dying ends the start.
    let mut died = BTreeMap::new();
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
        for death in supervisor.poll() {
            match death.role {
                Role::Robot(id) => {
                    died.insert(id, describe(death.status));
                    if !seen[id as usize] {
                        expected -= 1;
                    } else {
                        count -= 1;
                        expected -= 1;
                    }
                }
                _ => return Err(RunError::DiedAtStart { death }),
            }
        }
        if interrupted.load(Ordering::Relaxed) {
            return Err(RunError::Interrupted { tick: 0 });
        }
        if Instant::now() > deadline {
            let mut missing: Vec<String> = (1..=robots)
                .filter(|id| !seen[*id as usize] && !died.contains_key(id))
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
    Ok(died)
}

//! Runs of real processes: a [`Pool`] is a fresh domain with the world, the
//! radar and N robots in it, serving runs one after another; [`run`] is one
//! pool serving one run. However a run ends, every process is reaped and
//! the domain's files removed.

mod error;
mod spawn;

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_protocol::domain::DomainLock;
use swarm_protocol::services::{
    AgentValuesSubscriber, AllServices, ConfigPublisher, DeathsPublisher, FRAME_BUFFER,
    FailuresPublisher, FrameSubscriber, Ipc, TalliesSubscriber, control, deaths_event_id,
    radar_ready_id, world_ready_id,
};
use swarm_protocol::{DeathNotice, Domain, RunTag, Services};
use swarm_results::{Summary, TickSink};

pub use error::RunError;
pub use spawn::spawn_robot;

use crate::agent_values::ValueBook;
use crate::progress::StartupProgress;
use crate::readiness::Readiness;
use crate::remote::{HostEvent, Place, RemoteHosts, RemotePlan, SharedTransport, place_of};
use crate::scenario::{Agent, Host, Scenario, Task, agent_of};
use crate::score::Scorer;
use crate::steering::{Control, ControlSocket, Request, RunView, SteerPorts, Steerer};
use crate::supervisor::{Role, Supervisor, describe};
use crate::velocities::Velocities;
use crate::{Frame, wire};
use error::name_a_full_shm;
use spawn::{agent_log, report_startup, spawn_own, wait_until_ready};

/// Lockstep runs of at most this many robots are pinned to one core where
/// the machine measured that faster (the binary's `placement.rs`): on one
/// VM a tick of 20 took 154–174 µs on one core against 299–345 µs spread,
/// on the next 379–386 µs against 233–275 µs. From a few hundred robots
/// the compute needs every core.
pub const PIN_UP_TO: u32 = 100;

/// How often the orchestrator drains frames and checks its children.
const FRAME_POLL: Duration = Duration::from_millis(2);
/// The longest a replacement waits for one dead node another cleaner holds.
const DEAD_NODE_WAIT: Duration = Duration::from_millis(500);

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
    /// Threads for the radar's detections of a large tick (0: one per
    /// core). Results do not depend on it.
    pub radar_threads: usize,
    /// The CPUs the run's processes are pinned to (empty: not pinned).
    /// Results do not depend on it.
    pub cpus: Vec<usize>,
    /// A folder where each `[[agent]]` robot's whole output (stdout and
    /// stderr) is written, as `ID.log`, as it comes (none: only forwarded).
    pub agent_logs: Option<PathBuf>,
    /// Told each step of the start-up (none: nobody is told).
    pub startup_progress: Option<Arc<dyn StartupProgress>>,
    /// How robots on other hosts (`[[host]]`) are reached (none: a run
    /// with hosts is refused).
    pub transport: Option<SharedTransport>,
    /// Steering of the running run: its requests, its control socket in
    /// the run's folder, its pace (none: it is not steered).
    pub steering: Option<Control>,
}

impl RunOptions {
    pub fn new(executable: PathBuf) -> Self {
        Self {
            executable,
            domain_base: None,
            domain_tag: None,
            startup_timeout: Duration::from_secs(30),
            stall_timeout: Duration::from_secs(10),
            radar_threads: 0,
            cpus: Vec::new(),
            agent_logs: None,
            startup_progress: None,
            transport: None,
            steering: None,
        }
    }
}

/// How long the processes, told to shut down, may go without one of them
/// ending before those still running are ended (PROTOCOL.md "Stopping").
const LEAVING_PATIENCE: Duration = Duration::from_secs(2);

/// How long a process that just ended may take to deliver its last output.
const OUTPUT_GRACE: Duration = Duration::from_millis(300);

fn publish_err(
    what: &'static str,
) -> impl FnOnce(Box<dyn std::error::Error + Send + Sync>) -> RunError {
    move |source| RunError::Publish { what, source }
}

/// A completed run.
#[derive(Debug, Clone)]
pub struct RunOutcome {
    pub summary: Summary,
}

/// Cleans up however the processes end: every child terminated and reaped,
/// then the domain's files removed.
struct Resources {
    /// `swarm control`'s way in, gone before the folder it is in.
    control_socket: Option<ControlSocket>,
    supervisor: Supervisor,
    /// The run's other hosts, closed before the domain goes (their bridges
    /// hold ports in it).
    remote: Option<Box<dyn RemoteHosts>>,
    domain: Domain,
    /// Held while the domain's files exist: no other run sweeps them.
    _lock: Option<DomainLock>,
}

impl Drop for Resources {
    fn drop(&mut self) {
        self.control_socket.take();
        if let Some(remote) = &mut self.remote {
            remote.close();
        }
        self.supervisor.terminate_all(Duration::from_millis(500));
        if let Err(e) = self.domain.remove() {
            crate::console::warn(&e.to_string());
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
    /// The agents' own values, drained with every frame.
    values_in: AgentValuesSubscriber,
    /// The radar's radio tallies, drained with every frame (`[radio]`).
    tallies_in: Option<TalliesSubscriber>,
    control: Notifier<Ipc>,
    configs: ConfigPublisher,
    failures_out: FailuresPublisher,
    deaths_out: DeathsPublisher,
    radar_news: Notifier<Ipc>,
    /// Lent to a steered run's [`Steerer`].
    steer_ports: Option<SteerPorts>,
    /// The orchestrator's ready listener: replaced robots say so too.
    ready: Listener<Ipc>,
    /// Every service of the run, created before any child started.
    _all_services: AllServices,
    _radio_services: Option<AllServices>,
    /// Owns the orchestrator's node: kept for as long as its ports.
    _services: Services,
    resources: Resources,
    robots: u32,
    agents: Vec<Agent>,
    hosts: Vec<Host>,
    /// Every process's task, `SWARM_TASK` at spawn.
    task: Task,
    /// Every process's radio, `SWARM_RADIO` at spawn.
    radio: Option<swarm_model::radio::RadioKeys>,
    runs: u64,
    startup_s: f64,
    /// The last run completed: the processes can be shut down in order.
    usable: bool,
    /// Robots whose processes ended in the last run: replaced by new ones
    /// before the next (the rest of the pool serves on).
    lost_robots: BTreeSet<u32>,
    /// Robots whose processes died before the first run started, and how.
    died_at_start: BTreeMap<u32, String>,
}

impl Pool {
    /// Creates a fresh domain, spawns the world, the radar and the
    /// scenario's N robots (`robot-agent`, or the program an `[[agent]]`
    /// names; those of a `[[host]]` on that host), and waits until all are
    /// ready.
    pub fn start(
        scenario: &Scenario,
        options: &RunOptions,
        interrupted: &AtomicBool,
    ) -> Result<Self, RunError> {
        let (robots, agents, hosts) = (scenario.robots, &scenario.agent[..], &scenario.host[..]);
        // Every host is asked first: one that cannot serve is refused
        // before anything starts anywhere.
        let remote = connect_hosts(scenario, options)?;
        let domain = Domain::unique(
            options.domain_base.as_deref(),
            options.domain_tag.as_deref(),
        )?;
        crate::limits::prepare(robots, scenario.radio.is_some())?;
        crate::limits::check_shared_memory(robots, Path::new(swarm_protocol::domain::SHM_DIR))?;
        crate::shm_fault::install();
        let mut resources = Resources {
            control_socket: None,
            supervisor: Supervisor::new().map_err(RunError::Logs)?,
            remote,
            domain,
            _lock: None,
        };
        let domain = resources.domain.clone();
        resources._lock = Some(domain.create_root()?);
        if let Some(control) = &options.steering {
            let socket = ControlSocket::bind(domain.root(), control.ask.clone())
                .map_err(RunError::ControlSocket)?;
            resources.control_socket = Some(socket);
        }
        let started = Instant::now();
        resources.supervisor.pin_to(&options.cpus);
        resources
            .supervisor
            .set_env(swarm_protocol::TASK_VARIABLE, scenario.task_json());
        if let Some(radio) = scenario.radio_json() {
            resources
                .supervisor
                .set_env(swarm_protocol::RADIO_VARIABLE, radio);
        }
        // Our own processes start first, waiting behind the gate: forking
        // the orchestrator once it holds the run's services (8 descriptors
        // and 4 maps a robot) made start-up quadratic in N.
        spawn_own(
            &mut resources.supervisor,
            robots,
            agents,
            hosts,
            options,
            &domain,
        )?;
        // The orchestrator's ports exist before any child connects, so the
        // world's first frame always has a reader.
        // A full /dev/shm is named while the run's files still fill it.
        let services = Services::new("orchestrator", &domain.iceoryx_config(), robots)
            .map_err(|e| name_a_full_shm(e.into()))?;
        // The first node made the domain's management segment, open to all:
        // close it before any other process can open the domain.
        domain.restrict_shm()?;
        let all_services = services
            .create_all()
            .map_err(|e| name_a_full_shm(e.into()))?;
        let radio_services = match scenario.radio {
            Some(_) => Some(
                services
                    .create_radio()
                    .map_err(|e| name_a_full_shm(e.into()))?,
            ),
            None => None,
        };
        if crate::shm_fault::faulted() {
            return Err(RunError::SharedMemoryFull { tick: 0 });
        }
        let frames_in = services.frame_subscriber(FRAME_BUFFER)?;
        let tallies_in = match scenario.radio {
            Some(_) => Some(services.tallies_subscriber()?),
            None => None,
        };
        let values_in = services.agent_values_subscriber()?;
        let ready = services.ready_listener()?;
        let control = services.control_notifier()?;
        let configs = services.config_publisher()?;
        let failures_out = services.failures_publisher()?;
        let deaths_out = services.deaths_publisher()?;
        let radar_news = services.command_ready_notifier()?;
        let steer_ports = SteerPorts {
            out: services.steer_publisher()?,
            answers: services.steered_subscriber()?,
        };

        resources.supervisor.open_gate();
        if let Some(remote) = &mut resources.remote {
            remote.start(&domain)?;
        }
        let local_agents: Vec<u32> = (1..=robots)
            .filter(|&id| agent_of(agents, id).is_some() && place_of(hosts, id) == Place::Here)
            .collect();
        let own = robots + 2 - local_agents.len() as u32;
        // The agents' programs start on every CPU, and are pinned with the
        // rest once all are ready: an interpreter's start-up is a burst of
        // CPU (90 ms a Python agent), which the run's one core served at
        // half the pace of two (BENCHMARKS.md "Python agents").
        resources.supervisor.pin_to(&[]);
        for (n, id) in (1..).zip(local_agents) {
            let supervisor = &mut resources.supervisor;
            let log = agent_log(options, id, true)?;
            spawn_robot(supervisor, id, robots, agents, options, &domain, log)?;
            report_startup(options, robots, own + n);
        }
        let died_at_start = wait_until_ready(
            &mut resources.supervisor,
            resources.remote.as_mut(),
            &ready,
            Readiness::new(robots),
            agents,
            options,
            interrupted,
        )
        .map_err(name_a_full_shm)?;
        pin_all(&mut resources.supervisor, options);
        Ok(Self {
            frames_in,
            values_in,
            tallies_in,
            control,
            configs,
            failures_out,
            deaths_out,
            radar_news,
            steer_ports: Some(steer_ports),
            _all_services: all_services,
            _radio_services: radio_services,
            _services: services,
            resources,
            robots,
            agents: agents.to_vec(),
            hosts: hosts.to_vec(),
            task: scenario.task().clone(),
            radio: scenario.radio.clone(),
            runs: 0,
            startup_s: started.elapsed().as_secs_f64(),
            usable: true,
            lost_robots: BTreeSet::new(),
            ready,
            died_at_start,
        })
    }

    /// Whether the pool can serve `scenario` next: its last run completed,
    /// and it has the scenario's N, agents and task (every process got it
    /// at spawn).
    pub fn serves(&self, scenario: &Scenario) -> bool {
        self.usable
            && self.robots == scenario.robots
            && self.agents == scenario.agent
            && self.hosts == scenario.host
            && self.task == *scenario.task()
            && self.radio == scenario.radio
    }

    /// Runs one scenario (of this pool's N) to completion, handing every
    /// tick to `sinks` as it arrives. The sinks are the caller's to finish
    /// with the summary.
    pub fn run(
        &mut self,
        scenario: &Scenario,
        options: &RunOptions,
        interrupted: &AtomicBool,
        sinks: &mut [Box<dyn TickSink>],
    ) -> Result<RunOutcome, RunError> {
        self.run_to_end(scenario, options, interrupted, sinks)
            .map_err(name_a_full_shm)
    }

    fn run_to_end(
        &mut self,
        scenario: &Scenario,
        options: &RunOptions,
        interrupted: &AtomicBool,
        sinks: &mut [Box<dyn TickSink>],
    ) -> Result<RunOutcome, RunError> {
        assert!(
            self.serves(scenario),
            "a pool serves only runs it was made for"
        );
        self.usable = false;
        let replacing = Instant::now();
        let replaced = !self.lost_robots.is_empty();
        self.replace_lost_robots(options, interrupted)?;
        let replace_s = replacing.elapsed().as_secs_f64();
        self.runs += 1;
        let run = self.runs;
        self.publish_run(scenario, run)?;

        let ticking = Instant::now();
        let mut scorer = Scorer::new(scenario);
        let mut frame = Frame::new(self.robots as usize);
        let mut velocities = Velocities::new();
        let mut values = ValueBook::new(self.robots, run);
        let mut last_tick = None;
        // What the world has destroyed so far, and how robots died that the
        // world had not destroyed (reported to the radar).
        let mut destroyed = vec![false; self.robots as usize];
        let mut how_died = std::mem::take(&mut self.died_at_start);
        for &id in how_died.keys() {
            self.report_death(run, id, DeathNotice::PROCESS_DIED)?;
        }
        // No progress is a stall only beyond the longest a tick may wait
        // for a silent robot.
        let stall_timeout = options.stall_timeout
            + Duration::from_millis(u64::from(scenario.clock.robot_timeout_ms));
        let mut last_progress = Instant::now();
        let mut stopped = false;
        let mut steerer = match (&options.steering, self.steer_ports.take()) {
            (Some(c), Some(ports)) => Some(Steerer::new(
                c.asks.clone(),
                ports,
                run,
                c.pace_hz,
                &self.control,
            )),
            (_, ports) => {
                self.steer_ports = ports;
                None
            }
        };
        loop {
            let mut progressed = false;
            if let Some(steerer) = &mut steerer {
                let view = RunView {
                    robots: self.robots,
                    workspace_km: scenario.workspace.size_km,
                    lockstep: scenario.clock.mode == crate::scenario::ClockMode::Lockstep,
                    destroyed: &destroyed,
                    scenario,
                    tick: last_tick.unwrap_or(0),
                };
                steerer.poll(&view, &self.control);
            }
            while let Ok(Some(sample)) = self.frames_in.receive() {
                let header = *sample.user_header();
                if header.run != run {
                    continue;
                }
                frame.fill(&header, sample.payload());
                drop(sample);
                // A robot sends a tick's values before its command: with
                // frame k in, every value of tick k − 1 is waiting.
                while let Ok(Some(sample)) = self.values_in.receive() {
                    values.take(sample.user_header(), sample.payload(), frame.tick);
                }
                // The radar counts a tick's messages before the world steps:
                // with frame k in, tick k − 1's tally is waiting.
                while let Some(Ok(Some(sample))) = self.tallies_in.as_ref().map(|t| t.receive()) {
                    if sample.user_header().run == run {
                        scorer.take_radio_tally(sample.user_header().tick, sample.payload());
                    }
                }
                // The world decided these deaths (a schedule, a deadline):
                // the processes die for real now.
                for (index, body) in frame.bodies.iter().enumerate() {
                    if let Some(cause) = body.death
                        && !std::mem::replace(&mut destroyed[index], true)
                        && cause.needs_kill()
                    {
                        self.kill_robot(index as u32 + 1);
                    }
                }
                let steered = match &mut steerer {
                    Some(s) => s.take_until(frame.tick),
                    None => &[],
                };
                steered_jams(&mut scorer, scenario, steered);
                let completed = values.complete(frame.tick);
                scorer.take_reported(completed);
                let mut tick = scorer.observe(&frame, &how_died);
                tick.interventions = steered;
                tick.velocities = velocities.observe(&frame);
                tick.agent_values = completed;
                for sink in sinks.iter_mut() {
                    sink.tick(&tick)?;
                }
                last_tick = Some(frame.tick);
                progressed = true;
                // A paced sink (a live view) keeps this loop busy while the
                // world runs ahead: an interrupt must not wait for the end.
                if frame.status.is_final() || interrupted.load(Ordering::Relaxed) {
                    break;
                }
            }
            let tick = last_tick.unwrap_or(0);
            if last_tick.is_some() && frame.status.is_final() {
                break;
            }
            for death in self.resources.supervisor.poll() {
                let Role::Robot(id) = death.role else {
                    // The world or the radar: the run cannot go on.
                    let output = self
                        .resources
                        .supervisor
                        .output_tail(death.role, OUTPUT_GRACE);
                    return Err(RunError::ProcessDied {
                        death,
                        tick,
                        output,
                    });
                };
                if destroyed[id as usize - 1] {
                    continue;
                }
                // A death nobody scheduled: the radar stops waiting for the
                // robot and the world destroys it at once.
                how_died.insert(id, describe(death.status));
                self.report_death(run, id, DeathNotice::PROCESS_DIED)?;
            }
            self.hear_from_hosts(run, &destroyed, &mut how_died)?;
            if interrupted.load(Ordering::Relaxed) {
                if last_tick.is_none() {
                    return Err(RunError::Interrupted {
                        tick,
                        summary: None,
                    });
                }
                stopped = true;
                break;
            }
            if crate::shm_fault::faulted() {
                return Err(RunError::SharedMemoryFull { tick });
            }
            // A pause holds the world: no frame is no stall then.
            if progressed || steerer.as_ref().is_some_and(Steerer::paused) {
                last_progress = Instant::now();
            } else if last_progress.elapsed() > stall_timeout {
                return Err(RunError::Stalled {
                    tick,
                    seconds: last_progress.elapsed().as_secs_f64(),
                    who: self.who_is_silent(last_tick),
                });
            }
            // Frames wait in the subscriber's buffer: draining them in batches
            // keeps the orchestrator from competing with the tick for a core.
            // A steering request cuts the wait short.
            match &mut steerer {
                Some(steerer) => steerer.wait(FRAME_POLL),
                None => std::thread::sleep(FRAME_POLL),
            }
        }
        let wall_s = ticking.elapsed().as_secs_f64();
        let mut steering = crate::steering::Steering::default();
        if let Some(s) = steerer {
            let (done, ports) = s.finish(frame.tick, swarm_protocol::world_to_all::monotonic_ns());
            (steering, self.steer_ports) = (done, Some(ports));
        }
        scorer.set_paused(&steering.pauses);
        // A stopped run is scored as the scenario that ends there.
        let mut scored_as = std::borrow::Cow::Borrowed(scenario);
        if let Some(stop) = steering
            .interventions
            .iter()
            .find(|i| Request::parse(&i.what) == Ok(Request::Stop))
        {
            scored_as.to_mut().max_time_s = stop.tick as f64 * scenario.dt_s;
        }
        let scenario = scored_as.as_ref();
        let dropped_values = values.finish(!stopped);
        let steered = |mut summary: Summary| {
            if let Some(timing) = &mut summary.timing {
                timing.paused_s = steering.paused_s();
                timing.pauses = steering.pauses.len() as u32;
            }
            summary.interventions = steering.interventions.clone();
            summary.dropped_agent_values = dropped_values.clone();
            summary
        };
        // Start-up is this run's if it started the pool or replaced robots.
        let startup_s = match run {
            1 => self.startup_s,
            _ if replaced => replace_s,
            _ => 0.0,
        };
        if stopped {
            // The pool stays unusable: its processes are mid-run.
            let summary = steered(scorer.finish_interrupted(scenario, &frame, wall_s, startup_s));
            return Err(RunError::Interrupted {
                tick: frame.tick,
                summary: Some(Box::new(summary)),
            });
        }
        // Dead robots are replaced before the next run; a pool that lost a
        // robot of another host is not reused (its host starts a run's
        // robots once).
        self.lost_robots = (1..=self.robots)
            .filter(|id| destroyed[*id as usize - 1] || how_died.contains_key(id))
            .collect();
        self.usable = self
            .lost_robots
            .iter()
            .all(|&id| place_of(&self.hosts, id) == Place::Here);
        let summary = steered(scorer.finish(scenario, &frame, wall_s, startup_s));
        Ok(RunOutcome { summary })
    }

    /// Starts a new process for every robot whose process ended in the last
    /// run, once the old one is reaped and its iceoryx2 node cleaned up (its
    /// ports would otherwise still count against the services' limits), and
    /// waits until they are ready. Starting N + 2 processes for the few a
    /// kill took cost kill campaigns most of their time.
    fn replace_lost_robots(
        &mut self,
        options: &RunOptions,
        interrupted: &AtomicBool,
    ) -> Result<(), RunError> {
        let lost = std::mem::take(&mut self.lost_robots);
        if lost.is_empty() {
            return Ok(());
        }
        let supervisor = &mut self.resources.supervisor;
        for &id in &lost {
            supervisor.kill(Role::Robot(id));
        }
        let deadline = Instant::now() + Duration::from_secs(5);
        while lost
            .iter()
            .any(|&id| supervisor.is_running(Role::Robot(id)))
        {
            for death in supervisor.poll() {
                if !matches!(death.role, Role::Robot(_)) {
                    let output = supervisor.output_tail(death.role, OUTPUT_GRACE);
                    return Err(RunError::ProcessDied {
                        death,
                        tick: 0,
                        output,
                    });
                }
            }
            if Instant::now() > deadline {
                return Err(RunError::NotReady {
                    after: Duration::from_secs(5),
                    missing: vec![format!("the end of the robots killed in run {}", self.runs)],
                });
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        // Blocking, not try: a try skips a dead node another cleaner holds
        // at that moment, and then the new robot finds the service's node
        // limit full (robots killed on consecutive ticks did, one replacement
        // in ten). The wait is per dead node and bounded.
        let node = self._services.node();
        for _ in 0..3 {
            if node
                .blocking_cleanup_dead_nodes(DEAD_NODE_WAIT)
                .failed_cleanups
                == 0
            {
                break;
            }
        }
        let domain = self.resources.domain.clone();
        // Started on every CPU, pinned once ready, as at the start.
        supervisor.pin_to(&[]);
        for &id in &lost {
            // A replaced agent's output goes on in the same file.
            let log = match agent_of(&self.agents, id).is_some() {
                true => agent_log(options, id, false)?,
                false => None,
            };
            let agents = &self.agents;
            spawn_robot(supervisor, id, self.robots, agents, options, &domain, log)?;
        }
        let mut readiness = Readiness::new(self.robots);
        readiness.ready(world_ready_id(self.robots));
        readiness.ready(radar_ready_id(self.robots));
        for id in (1..=self.robots).filter(|id| !lost.contains(id)) {
            readiness.ready(id as usize);
        }
        let died = wait_until_ready(
            supervisor,
            None,
            &self.ready,
            readiness,
            &self.agents,
            options,
            interrupted,
        )?;
        pin_all(supervisor, options);
        self.died_at_start = died;
        Ok(())
    }

    /// Publishes run `run`'s failure schedule and config, then signals the
    /// start.
    fn publish_run(&self, scenario: &Scenario, run: u64) -> Result<(), RunError> {
        let specs = wire::failure_specs(scenario);
        let sample = self
            .failures_out
            .loan_slice_uninit(specs.len())
            .map_err(|e| publish_err("loan the failure schedule")(Box::new(e)))?;
        let mut sample = sample.write_from_slice(&specs);
        *sample.user_header_mut() = RunTag { run };
        sample
            .send()
            .map_err(|e| publish_err("publish the failure schedule")(Box::new(e)))?;
        let setups = wire::robot_setups(scenario);
        let sample = self
            .configs
            .loan_slice_uninit(setups.len())
            .map_err(|e| publish_err("loan the run config")(Box::new(e)))?;
        let mut sample = sample.write_from_slice(&setups);
        *sample.user_header_mut() = wire::run_config(scenario, run);
        sample
            .send()
            .map_err(|e| publish_err("publish the run config")(Box::new(e)))?;
        self.control
            .notify_with_custom_event_id(EventId::new(control::START))
            .map_err(|e| publish_err("signal the start")(Box::new(e)))?;
        Ok(())
    }

    /// Who a stalled run waits for, in words: the processes that are
    /// stopped (SIGSTOP), else the world (which publishes every tick) and
    /// the radar (which it waits for), since a silent robot is destroyed at
    /// its deadline and cannot stall a run.
    fn who_is_silent(&self, last_tick: Option<u64>) -> String {
        let stopped: Vec<String> = self
            .resources
            .supervisor
            .running()
            .into_iter()
            .filter(|&(_, pid)| crate::procs::is_stopped(pid))
            .map(|(label, pid)| format!("{label} (pid {pid})"))
            .collect();
        let next = last_tick.map_or(0, |t| t + 1);
        match stopped.len() {
            0 => format!(
                "the world server has not published tick {next}, and neither it nor the radar \
                 emulator is stopped (the world waits for the radar's commands)"
            ),
            1 => format!("{} is stopped (SIGSTOP?) and has not answered", stopped[0]),
            _ => format!(
                "these are stopped (SIGSTOP?) and have not answered: {}",
                stopped.join(", ")
            ),
        }
    }

    /// Kills robot `id`'s process, here or on its host.
    fn kill_robot(&mut self, id: u32) {
        match (place_of(&self.hosts, id), &mut self.resources.remote) {
            (Place::On(_), Some(remote)) => remote.kill(id),
            _ => self.resources.supervisor.kill(Role::Robot(id)),
        }
    }

    /// Turns what the hosts report into deaths the radar is told of: a
    /// robot's process that ended on its host, or every live robot of a
    /// host that was lost.
    fn hear_from_hosts(
        &mut self,
        run: u64,
        destroyed: &[bool],
        how_died: &mut BTreeMap<u32, String>,
    ) -> Result<(), RunError> {
        let Some(remote) = &mut self.resources.remote else {
            return Ok(());
        };
        for event in remote.poll() {
            let (ids, how, cause) = match event {
                HostEvent::RobotEnded {
                    id, host, status, ..
                } => (
                    vec![id],
                    format!("{status} on host {host}"),
                    DeathNotice::PROCESS_DIED,
                ),
                HostEvent::HostLost { host, robots, why } => (
                    robots,
                    format!("host {host} lost: {why}"),
                    DeathNotice::HOST_LOST,
                ),
            };
            for id in ids {
                let index = id as usize - 1;
                if destroyed[index] || how_died.contains_key(&id) {
                    continue;
                }
                how_died.insert(id, how.clone());
                self.report_death(run, id, cause)?;
            }
        }
        Ok(())
    }

    /// Tells the radar that robot `id`'s process died, or its host was lost.
    fn report_death(&self, run: u64, id: u32, cause: u32) -> Result<(), RunError> {
        let notice = DeathNotice {
            run,
            robot: id,
            cause,
        };
        self.deaths_out
            .send_copy(notice)
            .map_err(|e| publish_err("report a robot's death")(Box::new(e)))?;
        self.radar_news
            .notify_with_custom_event_id(EventId::new(deaths_event_id(self.robots)))
            .map_err(|e| publish_err("report a robot's death")(Box::new(e)))?;
        Ok(())
    }

    /// Lets every process leave by itself (the world on SHUTDOWN, the radar
    /// and the robots after it) for as long as they keep ending, names
    /// those that ended with a failure or not at all, then terminates what
    /// is left and removes the domain.
    pub fn close(mut self) {
        if self.usable {
            // Leaving is a burst of CPU too (an interpreter's teardown):
            // on every CPU, not the run's one.
            self.resources.supervisor.pin_running(&[]);
            let _ = self
                .control
                .notify_with_custom_event_id(EventId::new(control::SHUTDOWN));
            let supervisor = &mut self.resources.supervisor;
            // A robot destroyed in the last run was killed: not leaving.
            let lost = |role| matches!(role, Role::Robot(id) if self.lost_robots.contains(&id));
            for death in supervisor.wait_while_ending(LEAVING_PATIENCE) {
                if !death.status.success() && !lost(death.role) {
                    crate::console::warn(&format!("{death} as it left"));
                }
            }
            for (label, pid) in supervisor.running() {
                crate::console::warn(&format!("{label} (pid {pid}) did not leave in time"));
            }
        }
        // Dropping terminates whatever is left and removes the domain.
    }
}

/// Pins every process of the pool to the run's CPUs, those that started
/// on every CPU included, and every process started from now on.
fn pin_all(supervisor: &mut Supervisor, options: &RunOptions) {
    supervisor.pin_to(&options.cpus);
    if !options.cpus.is_empty() {
        supervisor.pin_running(&options.cpus);
    }
}

/// Steering's jams, for the summary's record of jams: started, or ended
/// (the scenario's own come first).
fn steered_jams(scorer: &mut Scorer, scenario: &Scenario, steered: &[swarm_results::Intervention]) {
    let own = scenario.jam.len();
    let horizon = swarm_model::horizon_ticks(scenario.max_time_s, scenario.dt_s);
    for i in steered {
        match Request::parse(&i.what) {
            Ok(Request::Jam {
                center_km,
                radius_km,
            }) => scorer.add_jam(&swarm_model::area::Jam {
                from_tick: i.tick,
                until_tick: horizon,
                sphere: swarm_model::area::Sphere {
                    center: swarm_model::DVec3::from_array(center_km),
                    radius_km,
                },
            }),
            Ok(Request::Unjam(j)) => scorer.end_jam(own + j as usize - 1, i.tick),
            Ok(Request::Stop) => {
                for index in 0..scorer.jam_count() {
                    scorer.end_jam(index, i.tick);
                }
            }
            _ => {}
        }
    }
}

/// Runs one scenario in processes of its own, handing every tick to
/// `sinks`.
pub fn run(
    scenario: &Scenario,
    options: &RunOptions,
    interrupted: &AtomicBool,
    sinks: &mut [Box<dyn TickSink>],
) -> Result<RunOutcome, RunError> {
    let mut pool = Pool::start(scenario, options, interrupted)?;
    let outcome = pool.run(scenario, options, interrupted, sinks);
    pool.close();
    outcome
}

/// Reaches the scenario's hosts through the run's transport (none without
/// `[[host]]`).
fn connect_hosts(
    scenario: &Scenario,
    options: &RunOptions,
) -> Result<Option<Box<dyn RemoteHosts>>, RunError> {
    if scenario.host.is_empty() {
        return Ok(None);
    }
    let transport = options.transport.as_ref().ok_or(RunError::NoTransport)?;
    let plan = RemotePlan {
        robots: scenario.robots,
        hosts: scenario.host.clone(),
        agents: scenario.agent.clone(),
        iceoryx_log: swarm_protocol::iceoryx_log::current_name().to_string(),
        lockstep: scenario.clock.mode == crate::scenario::ClockMode::Lockstep,
        task: scenario.task_json(),
        radio: scenario.radio_json(),
    };
    Ok(Some(transport.connect(&plan)?))
}

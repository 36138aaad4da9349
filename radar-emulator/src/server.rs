//! The radar process: each tick it senses for every live robot and fans the
//! detections out, then gathers the robots' commands and wakes the world
//! once. It is the process that is busy while the robots answer, so it is
//! the one that gathers (TICK-FLOOR.md: an idle gatherer is woken by almost
//! every reply).

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use iceoryx2::service::port_factory::PortFactory as _;
use swarm_protocol::services::{
    CommandSubscriber, CommandsPublisher, ConfigSubscriber, DeathsSubscriber, DetectionPublisher,
    DetectionService, FrameSubscriber, InboxPublisher, Ipc, RadioSubscriber, TalliesPublisher,
    deaths_event_id,
};
use swarm_protocol::{
    BodyState, Command, CommandStatus, DeathNotice, Detection, DetectionHeader, Domain,
    ForwardedCommand, InboxHeader, RadioHeader, RadioTallyHeader, RobotId, RunStatus, SenseControl,
    ServiceError, Services, TickHeader,
};

use swarm_model::Body;

use swarm_model::ClockMode;
use swarm_protocol::wait::wait;
use swarm_protocol::world_to_all::monotonic_ns;

use crate::gather::{Gathering, Ledger};
use crate::medium::RadioMedium;
use crate::model::{RadarParams, detect};
use crate::sweep::{Sweep, worth_sweeping};

/// How long one wait for commands lasts before the radar looks again at
/// every robot still owed. N robots notify one listener at once, and
/// iceoryx2 0.10 can lose a wake-up when a notifier races the listener's
/// drain (the id stays pending; nothing wakes the wait): the wait's end
/// finds it, so this bounds what a lost wake-up costs.
const GATHER_POLL: Duration = Duration::from_millis(5);

/// How long one wait for the next frame lasts before the radar looks
/// anyway (between runs it may wait a long while; one notifier, the
/// world, never races its drain).
const FRAME_POLL: Duration = Duration::from_millis(50);

/// How long the radar polls for the next frame before it blocks.
const FRAME_SPIN: Duration = Duration::from_micros(40);

/// How long the radar waits at shutdown for its robots to take their stop
/// and leave (well within the orchestrator's 2 s grace).
const LEAVE_WAIT: Duration = Duration::from_secs(1);

#[derive(Debug, thiserror::Error)]
pub enum RadarError {
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("radar: {what} failed: {source}")]
    Io {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("radar: frame of run {run} came without that run's config")]
    NoConfig { run: u64 },
    #[error("radar: {0}")]
    RadioEnv(#[from] swarm_protocol::RadioEnvError),
    #[error("radar: frame of tick {tick} has {got} robots, expected {expected}")]
    FrameSize {
        tick: u64,
        got: usize,
        expected: usize,
    },
}

fn failed(what: &'static str, e: impl std::error::Error + Send + Sync + 'static) -> RadarError {
    RadarError::Io {
        what,
        source: Box::new(e),
    }
}

struct RobotLink {
    /// The service, to see at shutdown whether the robot has left.
    service: DetectionService,
    detections: DetectionPublisher,
    wake: Notifier<Ipc>,
    commands: CommandSubscriber,
}

/// The radio's ports (`[radio]` only): each robot's outgoing messages and
/// inbox, and the tallies to the orchestrator.
struct RadioPorts {
    medium: RadioMedium,
    outgoing: Vec<RadioSubscriber>,
    inboxes: Vec<InboxPublisher>,
    tallies: TalliesPublisher,
    /// One inbox's bytes, reused.
    scratch: Vec<u8>,
}

impl RadioPorts {
    fn open(services: &Services, medium: RadioMedium) -> Result<Self, ServiceError> {
        let ids = 1..=services.robots();
        let max_bytes = medium.max_bytes();
        Ok(Self {
            medium,
            outgoing: ids
                .clone()
                .map(|id| services.radio_subscriber(id))
                .collect::<Result<_, _>>()?,
            inboxes: ids
                .map(|id| services.inbox_publisher(id, max_bytes))
                .collect::<Result<_, _>>()?,
            tallies: services.tallies_publisher()?,
            scratch: Vec::new(),
        })
    }

    /// Robot `index`'s inbox of `tick`, published (before its detections)
    /// when it heard anything: no sample of the tick is an empty inbox.
    fn publish_inbox(
        &mut self,
        run: u64,
        tick: u64,
        bodies: &[Body],
        index: usize,
    ) -> Result<(), RadarError> {
        let messages = self.medium.inbox(tick, bodies, index, &mut self.scratch);
        if messages == 0 {
            return Ok(());
        }
        let header = InboxHeader {
            run,
            tick,
            messages,
            _reserved: 0,
        };
        swarm_protocol::services::send_bytes(&self.inboxes[index], header, &self.scratch).map_err(
            |source| RadarError::Io {
                what: "sending an inbox",
                source,
            },
        )
    }

    /// Robot `index`'s messages waiting, taken for `tick`.
    fn take_messages(&mut self, index: usize, tick: u64) -> Result<(), RadarError> {
        let mut samples = Vec::new();
        while let Some(sample) = self.outgoing[index]
            .receive()
            .map_err(|e| failed("receiving a radio message", e))?
        {
            samples.push(sample);
        }
        let messages = samples
            .iter()
            .map(|s| (*s.user_header(), s.payload()))
            .collect::<Vec<(RadioHeader, &[u8])>>();
        self.medium.take(index, tick, messages);
        Ok(())
    }

    fn publish_tallies(&self, run: u64, tick: u64) -> Result<(), RadarError> {
        let tallies = self.medium.tallies();
        let mut sample = self
            .tallies
            .loan_slice_uninit(tallies.len())
            .map_err(|e| failed("loaning a radio tally", e))?;
        *sample.user_header_mut() = RadioTallyHeader { run, tick };
        sample
            .write_from_slice(tallies)
            .send()
            .map_err(|e| failed("sending a radio tally", e))?;
        Ok(())
    }
}

struct Radar {
    /// The current run and its radar settings.
    run: u64,
    params: RadarParams,
    robot_timeout: Duration,
    /// How long a wait for commands lasts before the radar looks at every
    /// robot still owed (shorter in realtime: a tick is short).
    poll: Duration,
    /// What the radar remembers of each robot across the run's ticks.
    ledger: Ledger,
    /// Commands and frames of this run that came without waking the radar:
    /// found only when its wait ran out.
    lost_wakeups: u64,
    /// Robots whose processes died in this run (the orchestrator said so).
    /// Robots the orchestrator reported dead, and how the world is told.
    dead: Vec<Option<CommandStatus>>,
    /// Robots alive in the newest frame, final ones included.
    alive: Vec<bool>,
    configs: ConfigSubscriber,
    deaths: DeathsSubscriber,
    links: Vec<RobotLink>,
    frames: FrameSubscriber,
    frame_ready: Listener<Ipc>,
    command_ready: Listener<Ipc>,
    gathered: CommandsPublisher,
    gathered_ready: Notifier<Ipc>,
    scratch: Vec<[f64; 3]>,
    /// A large tick's detections, computed on several threads.
    sweep: Sweep,
    /// Which robots are sensed this tick (alive, their process too).
    observes: Vec<bool>,
    /// The frame's true states, as the model reads them.
    truth: Vec<Body>,
    /// The radio medium, in a run with `[radio]`.
    radio: Option<RadioPorts>,
}

/// Serves runs until the world shuts down, computing large ticks'
/// detections on `threads` threads; returns the ticks sensed.
pub fn run(domain: &Domain, robots: u32, threads: usize) -> Result<u64, RadarError> {
    let services = Services::new("radar", &domain.iceoryx_config(), robots)?;
    let links = (1..=robots)
        .map(|id| {
            Ok(RobotLink {
                service: services.detections_service(id)?,
                detections: services.detections_publisher(id)?,
                wake: services.detections_ready_notifier(id)?,
                commands: services.command_subscriber(id)?,
            })
        })
        .collect::<Result<Vec<_>, ServiceError>>()?;
    let radio = match swarm_protocol::radio_from_env()? {
        Some(keys) => Some(RadioPorts::open(
            &services,
            RadioMedium::new(keys, robots as usize),
        )?),
        None => None,
    };
    let mut radar = Radar {
        run: 0,
        params: RadarParams {
            seed: 0,
            noise_km: 0.0,
            planar: false,
        },
        robot_timeout: Duration::from_secs(1),
        poll: GATHER_POLL,
        ledger: Ledger::new(robots as usize),
        lost_wakeups: 0,
        dead: vec![None; robots as usize],
        alive: vec![true; robots as usize],
        configs: services.config_subscriber()?,
        deaths: services.deaths_subscriber()?,
        links,
        frames: services.frame_subscriber(2)?,
        frame_ready: services.frame_ready_listener()?,
        command_ready: services.command_ready_listener()?,
        gathered: services.commands_publisher()?,
        gathered_ready: services.commands_ready_notifier()?,
        scratch: Vec::with_capacity(robots as usize),
        sweep: Sweep::new(robots as usize, threads),
        observes: vec![false; robots as usize],
        truth: Vec::with_capacity(robots as usize),
        radio,
    };
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(swarm_protocol::services::radar_ready_id(
            robots,
        )))
        .map_err(|e| failed("ready notification", e))?;
    radar.serve()
}

impl Radar {
    fn serve(&mut self) -> Result<u64, RadarError> {
        let mut sensed = 0;
        loop {
            let Some(frame) = self.next_frame()? else {
                continue;
            };
            let header = *frame.user_header();
            if frame.payload().len() == self.alive.len() {
                for (alive, body) in self.alive.iter_mut().zip(frame.payload()) {
                    *alive = body.alive != 0;
                }
            }
            match header.status() {
                Some(RunStatus::Running) => {}
                Some(RunStatus::Shutdown) | None => {
                    drop(frame);
                    self.stop_robots()?;
                    self.await_robots_leaving();
                    return Ok(sensed);
                }
                // The run is over; the robots wait for the next one.
                Some(_) => continue,
            }
            if frame.payload().len() != self.links.len() {
                return Err(RadarError::FrameSize {
                    tick: header.tick,
                    got: frame.payload().len(),
                    expected: self.links.len(),
                });
            }
            if header.run != self.run {
                self.start_run(header.run)?;
            }
            let owed = self.sense(header.tick, frame.payload())?;
            drop(frame);
            let cutoff = (header.commands_due_ns > 0).then_some(header.commands_due_ns);
            let (commands, lost_wakeups) = self.gather(header.tick, owed, cutoff)?;
            if let Some(radio) = &self.radio {
                radio.publish_tallies(self.run, header.tick)?;
            }
            self.forward(header.tick, &commands, lost_wakeups)?;
            sensed += 1;
        }
    }

    /// Takes the radar settings of `run` from its config sample.
    fn start_run(&mut self, run: u64) -> Result<(), RadarError> {
        let mut found = None;
        while let Some(sample) = self
            .configs
            .receive()
            .map_err(|e| failed("receiving the run config", e))?
        {
            if sample.user_header().run == run {
                found = Some(*sample.user_header());
            }
        }
        let config = found.ok_or(RadarError::NoConfig { run })?;
        self.run = run;
        self.params = RadarParams {
            seed: config.seed,
            noise_km: config.radar_noise_km,
            planar: config.is_planar(),
        };
        self.robot_timeout = Duration::from_millis(u64::from(config.robot_timeout_ms.max(1)));
        self.poll = match config.clock_mode() {
            Some(ClockMode::Realtime) => Duration::from_nanos(config.tick_period_ns() / 8)
                .clamp(Duration::from_micros(200), GATHER_POLL),
            _ => GATHER_POLL,
        };
        self.ledger = Ledger::new(self.links.len());
        self.lost_wakeups = 0;
        self.dead.fill(None);
        if let Some(radio) = &mut self.radio {
            radio.medium.start_run(
                run,
                config.seed,
                (config.dt_s, config.dt_s / config.time_scale * 1000.0),
                config.radar_noise_km,
                config.is_planar(),
            );
        }
        Ok(())
    }

    /// The newest frame, if one came. The world answers the gathered
    /// commands within tens of microseconds, so the radar first polls for a
    /// short while: blocking would cost a wake-up on the tick's critical
    /// path, and no robot needs the core at that moment.
    fn next_frame(
        &mut self,
    ) -> Result<
        Option<iceoryx2::sample::Sample<Ipc, [BodyState], swarm_protocol::FrameHeader>>,
        RadarError,
    > {
        let spin_until = Instant::now() + FRAME_SPIN;
        let mut newest = None;
        loop {
            while let Some(sample) = self
                .frames
                .receive()
                .map_err(|e| failed("receiving a frame", e))?
            {
                newest = Some(sample);
            }
            if newest.is_some() {
                // Clear the notification that came with it.
                self.frame_ready
                    .try_wait(|_| {})
                    .map_err(|e| failed("clearing a frame notification", e))?;
                return Ok(newest);
            }
            if Instant::now() >= spin_until {
                break;
            }
            std::hint::spin_loop();
        }
        // Not relying on the wake-up: after a quiet while, look anyway.
        let waited = wait(&self.frame_ready, FRAME_POLL, |_| {})
            .map_err(|e| failed("waiting for a frame", e))?;
        while let Some(sample) = self
            .frames
            .receive()
            .map_err(|e| failed("receiving a frame", e))?
        {
            newest = Some(sample);
        }
        if newest.is_some() && !waited.woken {
            self.lost_wakeups += 1;
        }
        Ok(newest)
    }

    /// Publishes every live robot's detections and wakes it. Returns which
    /// robots now owe a command.
    fn sense(&mut self, tick: u64, frame: &[BodyState]) -> Result<Vec<bool>, RadarError> {
        self.truth.clear();
        self.truth.extend(frame.iter().map(BodyState::body));
        let bodies = &self.truth;
        for (index, observes) in self.observes.iter_mut().enumerate() {
            *observes = bodies[index].is_alive() && self.dead[index].is_none();
        }
        // A small tick is computed robot by robot, each woken as soon as its
        // list is ready; a large one is swept first, on several threads.
        let swept = worth_sweeping(&self.observes);
        if swept {
            self.sweep.run(&self.params, tick, bodies, &self.observes);
        }
        if let Some(radio) = &mut self.radio {
            radio.medium.begin_tick(tick, bodies);
        }
        let mut owed = vec![false; self.links.len()];
        for (index, link) in self.links.iter().enumerate() {
            if !self.observes[index] {
                continue;
            }
            let id = index as RobotId + 1;
            // The inbox goes first: the detections wake the robot.
            if let Some(radio) = &mut self.radio {
                radio.publish_inbox(self.run, tick, bodies, index)?;
            }
            let list = if swept {
                self.sweep.list(index)
            } else {
                detect(&self.params, id, tick, bodies, &mut self.scratch);
                &self.scratch
            };
            let mut sample = link
                .detections
                .loan_slice_uninit(list.len())
                .map_err(|e| failed("loaning a detection sample", e))?;
            *sample.user_header_mut() = DetectionHeader {
                run: self.run,
                tick,
                range_km: bodies[index].range_km,
                control: SenseControl::Sense as u32,
                _reserved: 0,
            };
            let sample = sample.write_from_fn(|i| Detection {
                relative_km: list[i],
            });
            sample.send().map_err(|e| failed("sending detections", e))?;
            self.ledger.sent(index, tick, monotonic_ns());
            link.wake
                .notify()
                .map_err(|e| failed("waking a robot", e))?;
            owed[index] = true;
        }
        Ok(owed)
    }

    /// Waits until every robot owed has answered for `tick`, has died, or
    /// has missed its deadline — in realtime, until the tick's `cutoff` at
    /// the latest ([`Gathering`] keeps the books). Returns the commands and
    /// the run's lost wake-ups so far.
    fn gather(
        &mut self,
        tick: u64,
        owed: Vec<bool>,
        cutoff: Option<u64>,
    ) -> Result<(Vec<ForwardedCommand>, u32), RadarError> {
        let n = self.links.len();
        let timeout_ns = self.robot_timeout.as_nanos() as u64;
        let deadline_ns = cutoff.unwrap_or_else(|| monotonic_ns() + timeout_ns);
        let mut gathering = Gathering::new(&mut self.ledger, self.run, tick, owed);
        let mut notified = Vec::with_capacity(n);
        let deaths_id = deaths_event_id(n as u32);
        let mut look_at_deaths = true;
        let mut first = true;
        loop {
            // A robot whose process died is owed nothing: the world destroys it.
            if look_at_deaths {
                read_deaths(&self.deaths, self.run, &mut self.dead)?;
                look_at_deaths = false;
            }
            for index in 0..n {
                match self.dead[index] {
                    Some(CommandStatus::HostLost) => gathering.host_lost(index),
                    Some(_) => gathering.died(index),
                    None => {}
                }
            }
            if gathering.is_complete() {
                break;
            }
            let now = monotonic_ns();
            if now >= deadline_ns {
                match cutoff {
                    // Realtime: whoever has not answered missed the tick.
                    Some(_) => gathering.cutoff(now, timeout_ns),
                    // Lockstep: past the deadline, the world destroys the
                    // silent ones and the orchestrator kills their processes.
                    None => gathering.expire(),
                }
                break;
            }
            notified.clear();
            let wait_for = self.poll.min(Duration::from_nanos(deadline_ns - now));
            let waited = wait(&self.command_ready, wait_for, |activation| {
                let id = activation.id.as_value();
                if id == deaths_id {
                    look_at_deaths = true;
                } else if (1..=n).contains(&id) {
                    notified.push(id - 1);
                }
            })
            .map_err(|e| failed("waiting for commands", e))?;
            // On the first pass (answers may already be in) and after a
            // quiet wait, look at every robot still owed: a look is cheap.
            if waited.notifications == 0 || first {
                notified.extend(gathering.owed());
            }
            first = false;
            for &index in &notified {
                if gathering.is_owed(index) {
                    let sent = queued(&self.links[index].commands)?;
                    // A robot's message comes before its command.
                    if let Some(radio) = &mut self.radio
                        && !sent.is_empty()
                    {
                        radio.take_messages(index, tick)?;
                    }
                    let answered = gathering.answer(index, sent, monotonic_ns());
                    // Found only because the wait ran out: its wake-up was lost.
                    if answered && !waited.woken {
                        self.lost_wakeups += 1;
                    }
                }
            }
        }
        let lost = self.lost_wakeups.min(u64::from(u32::MAX)) as u32;
        Ok((gathering.finish(), lost))
    }

    fn forward(
        &self,
        tick: u64,
        commands: &[ForwardedCommand],
        lost_wakeups: u32,
    ) -> Result<(), RadarError> {
        let mut sample = self
            .gathered
            .loan_slice_uninit(commands.len())
            .map_err(|e| failed("loaning the gathered commands", e))?;
        *sample.user_header_mut() = TickHeader {
            run: self.run,
            tick,
            lost_wakeups,
            _reserved: 0,
        };
        let sample = sample.write_from_slice(commands);
        sample
            .send()
            .map_err(|e| failed("forwarding commands", e))?;
        self.gathered_ready
            .notify()
            .map_err(|e| failed("waking the world", e))?;
        Ok(())
    }

    /// Waits until every robot that may still run has left (its detections
    /// service has no subscriber), for [`LEAVE_WAIT`] at most. A robot's
    /// subscriber connects to this publisher only when it next looks, and
    /// a stop whose publisher is gone by then is lost: a run that ended at
    /// tick 0, before any detections, had the robot poll on until the
    /// orchestrator's grace ran out.
    fn await_robots_leaving(&mut self) {
        // A death the orchestrator reported since the last gathering.
        if read_deaths(&self.deaths, self.run, &mut self.dead).is_err() {
            return;
        }
        let end = Instant::now() + LEAVE_WAIT;
        let staying = |index: usize| {
            self.alive[index]
                && self.dead[index].is_none()
                && self.links[index]
                    .service
                    .dynamic_config()
                    .number_of_subscribers()
                    > 0
        };
        let mut waiting: Vec<usize> = (0..self.links.len()).collect();
        while !waiting.is_empty() && Instant::now() < end {
            waiting.retain(|&index| staying(index));
            std::thread::sleep(Duration::from_millis(1));
        }
    }

    /// Tells every robot to leave cleanly: the processes are shutting down.
    fn stop_robots(&self) -> Result<(), RadarError> {
        for link in &self.links {
            let mut sample = link
                .detections
                .loan_slice_uninit(0)
                .map_err(|e| failed("loaning a stop sample", e))?;
            *sample.user_header_mut() = DetectionHeader {
                run: self.run,
                tick: 0,
                range_km: 0.0,
                control: SenseControl::Stop as u32,
                _reserved: 0,
            };
            // A robot that already died simply never reads it.
            let _ = sample
                .write_from_fn(|_| Detection {
                    relative_km: [0.0; 3],
                })
                .send();
            let _ = link.wake.notify();
        }
        Ok(())
    }
}

/// Marks the robots the orchestrator reported dead in run `run`.
fn read_deaths(
    deaths: &DeathsSubscriber,
    run: u64,
    dead: &mut [Option<CommandStatus>],
) -> Result<(), RadarError> {
    while let Some(sample) = deaths
        .receive()
        .map_err(|e| failed("receiving a death notice", e))?
    {
        let notice = *sample.payload();
        if notice.run == run
            && let Some(dead) = (notice.robot as usize)
                .checked_sub(1)
                .and_then(|i| dead.get_mut(i))
        {
            *dead = Some(match notice.cause {
                DeathNotice::HOST_LOST => CommandStatus::HostLost,
                _ => CommandStatus::Died,
            });
        }
    }
    Ok(())
}

/// Every command waiting in a robot's queue, oldest first.
fn queued(commands: &CommandSubscriber) -> Result<Vec<Command>, RadarError> {
    let mut sent = Vec::new();
    while let Some(sample) = commands
        .receive()
        .map_err(|e| failed("receiving a command", e))?
    {
        sent.push(*sample.payload());
    }
    Ok(sent)
}

//! The robot process's loop: wake on its own detections, decide, answer.
//! robot-agent and every Rust agent run this one loop.
//!
//! One wake-up per tick: the detection sample is also the tick signal, and
//! the power setting for tick k+1 travels with the command for tick k.

use std::time::{Duration, Instant};

use glam::DVec3;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_model::{Delay, Spend};
use swarm_protocol::services::{
    CommandPublisher, ConfigSubscriber, DetectionSubscriber, InboxSubscriber, Ipc, RadioPublisher,
};
use swarm_protocol::wait::wait;
use swarm_protocol::{
    Command, Domain, RadioHeader, RobotId, SenseControl, ServiceError, Services, inbox,
};

use crate::context::Context;
use crate::controller::{Controller, Decision};
use crate::params::Params;
use crate::patience::Patience;
use crate::radio::Message;
use crate::wake_times::WakeTimes;

#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("robot {id}: {source}")]
    RadioEnv {
        id: RobotId,
        source: swarm_protocol::RadioEnvError,
    },
    #[error("robot {id}: detections of run {run} came without that run's config")]
    NoConfig { id: RobotId, run: u64 },
    #[error("robot {id}: {what} failed: {source}")]
    Io {
        id: RobotId,
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

fn failed(
    id: RobotId,
    what: &'static str,
    e: impl std::error::Error + Send + Sync + 'static,
) -> AgentError {
    AgentError::Io {
        id,
        what,
        source: Box::new(e),
    }
}

/// What one robot process needs to know; nothing about the others.
#[derive(Debug, Clone)]
pub struct AgentConfig {
    pub id: RobotId,
    /// N, only to size the services it opens like every other process.
    pub robots: u32,
    /// Its `[[agent]]`'s parameters (none for robot-agent).
    pub params: Params,
}

impl AgentConfig {
    /// Robot `id` of `robots`, without parameters.
    pub fn new(id: RobotId, robots: u32) -> Self {
        Self {
            id,
            robots,
            params: Params::default(),
        }
    }
}

/// What a robot does with the command its controller decided. A real
/// robot sends it; the test fixtures (tests/fixtures/agents/) misbehave.
pub enum Act {
    Send(Command),
    /// Send this command and then these too, all for the same tick or not.
    Flood(Command, Vec<Command>),
    /// Stay alive and never answer again.
    Hang,
    /// Send these commands (possibly none), then wake the radar with these
    /// event ids instead of the robot's own (possibly none, or another
    /// robot's): the fuzzing fixture's way to lie about who sent what.
    Raw {
        commands: Vec<Command>,
        wake_ids: Vec<usize>,
    },
}

/// Spends an injected controller delay of `ms`, as the delay says: asleep,
/// or spinning on the core so that the OS really schedules it.
fn spend(delay: &Delay, ms: f64) {
    if ms <= 0.0 {
        return;
    }
    let length = Duration::from_secs_f64(ms / 1e3);
    match delay.spend {
        Spend::Sleep => std::thread::sleep(length),
        Spend::Busy => {
            let began = Instant::now();
            while began.elapsed() < length {
                std::hint::spin_loop();
            }
        }
    }
}

/// A robot's ports in its run's domain, opened in the order the protocol
/// asks (PROTOCOL.md "Start"); the orchestrator has been told it is ready.
pub struct Connection {
    config: AgentConfig,
    detections: DetectionSubscriber,
    wake: Listener<Ipc>,
    command: CommandPublisher,
    command_ready: Notifier<Ipc>,
    configs: ConfigSubscriber,
    radio: Option<RadioPorts>,
    /// Owns the node: kept for as long as its ports.
    _services: Services,
}

/// Writes an inbox's records over `out`'s first messages (pushing more when
/// it has fewer); returns how many: `out`'s messages beyond are stale.
fn fill(out: &mut Vec<Message>, records: &[u8]) -> usize {
    let mut count = 0;
    for (header, payload) in inbox::records(records) {
        let position = DVec3::from_array(header.relative_km);
        match out.get_mut(count) {
            Some(message) => {
                message.sender = header.sender;
                message.payload.clear();
                message.payload.extend_from_slice(payload);
                message.tick = header.sent_tick;
                message.position = position;
            }
            None => out.push(Message {
                sender: header.sender,
                payload: payload.to_vec(),
                tick: header.sent_tick,
                position,
            }),
        }
        count += 1;
    }
    count
}

/// A robot's radio ports, in a run with `[radio]`.
struct RadioPorts {
    keys: swarm_model::radio::RadioKeys,
    outgoing: RadioPublisher,
    inbox: InboxSubscriber,
    /// An inbox that came before its tick (the radar ran ahead while the
    /// robot read its detections): (run, tick, its messages).
    ahead: std::cell::RefCell<Option<(u64, u64, Vec<Message>)>>,
}

impl RadioPorts {
    /// The messages of `run`'s `tick` (the newest inbox sample of it; the
    /// older ones missed their tick), into `out`.
    fn read(
        &self,
        id: RobotId,
        run: u64,
        tick: u64,
        out: &mut Vec<Message>,
    ) -> Result<(), AgentError> {
        // `out` is last tick's inbox: its messages' buffers are written over
        // (no allocation a message once a robot hears as many as before).
        let mut heard = 0;
        let mut ahead = self.ahead.borrow_mut();
        match ahead.take() {
            Some((r, t, messages)) if (r, t) == (run, tick) => {
                *out = messages;
                heard = out.len();
            }
            Some((r, t, messages)) if r == run && t > tick => *ahead = Some((r, t, messages)),
            _ => {}
        }
        while let Some(sample) = self
            .inbox
            .receive()
            .map_err(|e| failed(id, "receiving its inbox", e))?
        {
            let header = *sample.user_header();
            if header.run != run || header.tick < tick {
                continue;
            }
            match header.tick == tick {
                true => heard = fill(out, sample.payload()),
                false => {
                    let mut messages = Vec::new();
                    fill(&mut messages, sample.payload());
                    *ahead = Some((run, header.tick, messages));
                }
            }
        }
        out.truncate(heard);
        Ok(())
    }

    fn send(&self, id: RobotId, run: u64, tick: u64, payload: &[u8]) -> Result<(), AgentError> {
        let header = RadioHeader { run, tick };
        swarm_protocol::services::send_bytes(&self.outgoing, header, payload).map_err(|source| {
            AgentError::Io {
                id,
                what: "sending its radio message",
                source,
            }
        })
    }
}

impl Connection {
    /// Opens robot `config.id`'s ports and says it is ready. A run that
    /// refuses them (another protocol version, no such domain) is an error
    /// here, before any tick.
    pub fn open(domain: &Domain, config: AgentConfig) -> Result<Self, AgentError> {
        let id = config.id;
        let services = Services::new(
            &format!("robot-{id}"),
            &domain.iceoryx_config(),
            config.robots,
        )?;
        let detections = services.detections_subscriber(id)?;
        let wake = services.detections_ready_listener(id)?;
        let command = services.command_publisher(id)?;
        let command_ready = services.command_ready_notifier()?;
        let configs = services.config_subscriber()?;
        let radio = match swarm_protocol::radio_from_env()
            .map_err(|source| AgentError::RadioEnv { id, source })?
        {
            Some(keys) => Some(RadioPorts {
                keys,
                outgoing: services.radio_publisher(id)?,
                inbox: services.inbox_subscriber(id)?,
                ahead: Default::default(),
            }),
            None => None,
        };
        services
            .ready_notifier()?
            .notify_with_custom_event_id(EventId::new(id as usize))
            .map_err(|e| failed(id, "ready notification", e))?;
        Ok(Self {
            config,
            detections,
            wake,
            command,
            command_ready,
            configs,
            radio,
            _services: services,
        })
    }

    /// Serves runs with `controller` until the radar says the processes
    /// are shutting down, `act` deciding what becomes of each command;
    /// returns the ticks answered. At each new run, `controller.on_run`
    /// first; the anchor answers (no velocity, its range kept) without
    /// asking the controller; an injected delay is spent after deciding.
    pub fn serve(
        self,
        controller: &mut impl Controller,
        mut act: impl FnMut(Command) -> Act,
    ) -> Result<u64, AgentError> {
        // The node first, so that it is dropped after its ports.
        let Self {
            _services: services,
            config,
            detections,
            wake,
            command,
            command_ready,
            configs,
            radio,
        } = self;
        let id = config.id;
        let mut context = Context::new(id, config.robots, config.params);
        context.radio.keys = radio.as_ref().map(|r| r.keys.clone());
        let mut relative = Vec::with_capacity(config.robots as usize);
        let mut answered = 0;
        let mut run = 0;
        let mut delay = Delay::default();
        let mut patience = Patience::new();
        let mut times = WakeTimes::from_env();
        loop {
            // Not relying on the wake-up: after a quiet while, look anyway.
            wait(&wake, patience.timeout(), |_| {})
                .map_err(|e| failed(id, "waiting for detections", e))?;
            let woke = Instant::now();
            // Only the newest detections count: a robot that fell behind
            // answers the tick that is, never a backlog.
            let mut newest = None;
            while let Some(sample) = detections
                .receive()
                .map_err(|e| failed(id, "receiving detections", e))?
            {
                match sample.user_header().control() {
                    Some(SenseControl::Stop) => {
                        times.write(id);
                        return Ok(answered);
                    }
                    Some(SenseControl::Sense) => newest = Some(sample),
                    // A header we do not understand is not ours to act on.
                    None => {}
                }
            }
            let Some(sample) = newest else { continue };
            patience.detections_came();
            let header = *sample.user_header();
            if header.run != run {
                // A new run: everything this robot knows comes from its config.
                let mut found = None;
                while let Some(c) = configs
                    .receive()
                    .map_err(|e| failed(id, "receiving the run config", e))?
                {
                    if c.user_header().run == header.run {
                        let setup = c
                            .payload()
                            .get(id as usize - 1)
                            .copied()
                            .unwrap_or_default();
                        found = Some((*c.user_header(), setup));
                    }
                }
                let Some((new, setup)) = found else {
                    return Err(AgentError::NoConfig {
                        id,
                        run: header.run,
                    });
                };
                run = header.run;
                delay = setup.delay.delay();
                patience.for_run(&new);
                context.config = new;
                context.setup = setup;
                context.tick = header.tick;
                // Nothing of the last run is heard or sent in this one.
                context.inbox.clear();
                context.radio.outgoing = None;
                controller.on_run(&mut context);
            }
            context.tick = header.tick;
            relative.clear();
            relative.extend(
                sample
                    .payload()
                    .iter()
                    .map(|d| DVec3::from_array(d.relative_km)),
            );
            drop(sample);
            if let Some(radio) = &radio {
                radio.read(id, run, header.tick, &mut context.inbox)?;
            }
            context.radio.outgoing = None;
            let decision = match context.is_anchor() {
                true => Decision::new(DVec3::ZERO, header.range_km),
                false => controller.decide(&relative, header.range_km, &mut context),
            };
            spend(&delay, delay.at(context.config.seed, id, header.tick));
            let decided = Command {
                run,
                tick: header.tick,
                velocity_km_s: decision.velocity_km_s.to_array(),
                next_range_km: decision.next_range_km,
            };
            // Vec::new() does not allocate: a robot that behaves pays nothing.
            let (first, more, wake_ids) = match act(decided) {
                Act::Send(c) => (Some(c), Vec::new(), None),
                Act::Flood(c, more) => (Some(c), more, None),
                Act::Hang => loop {
                    std::thread::sleep(std::time::Duration::from_secs(3600));
                },
                Act::Raw { commands, wake_ids } => (None, commands, Some(wake_ids)),
            };
            // The values first: the orchestrator takes a tick's values as
            // complete when the next frame comes, which this command starts.
            context
                .values
                .publish(&services, id, run, header.tick)
                .map_err(|e| failed(id, "sending its values", e))?;
            // The message before the command: the radar takes it with it.
            if let (Some(radio), Some(payload)) = (&radio, context.radio.outgoing.take()) {
                radio.send(id, run, header.tick, &payload)?;
            }
            for c in first.into_iter().chain(more) {
                command
                    .send_copy(c)
                    .map_err(|e| failed(id, "sending the command", e))?;
            }
            let notify = |wake_id: usize| {
                command_ready
                    .notify_with_custom_event_id(EventId::new(wake_id))
                    .map(drop)
                    .map_err(|e| failed(id, "notifying the radar", e))
            };
            match wake_ids {
                None => notify(id as usize)?,
                Some(ids) => ids.into_iter().try_for_each(notify)?,
            }
            times.record(woke);
            answered += 1;
        }
    }
}

/// Connects robot `config.id` and serves runs with `controller` (see
/// [`Connection::serve`]) until the radar says stop.
pub fn serve(
    domain: &Domain,
    config: AgentConfig,
    controller: &mut impl Controller,
    act: impl FnMut(Command) -> Act,
) -> Result<u64, AgentError> {
    Connection::open(domain, config)?.serve(controller, act)
}

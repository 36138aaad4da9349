//! The world process: owns the ground truth, and each tick publishes the
//! frame, lets a driver supply the tick's commands, and steps.
//!
//! The tick loop is written against [`TickDriver`], so that lockstep (wait
//! for every live robot) and a wall-clock mode (wait until the tick's
//! deadline) are two drivers of one loop.

use std::time::{Duration, Instant};

use iceoryx2::port::listener::Listener;
use iceoryx2::prelude::EventId;
use swarm_protocol::services::{CommandsSubscriber, Ipc, control, world_ready_id};
use swarm_protocol::{BodyState, Domain, ForwardedCommand, FrameHeader, ServiceError, Services};

use crate::world::{World, WorldParams};

/// How long the world keeps its last frame available for the orchestrator
/// when no shutdown comes (the orchestrator died): then it leaves anyway.
const LINGER: Duration = Duration::from_secs(30);

#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("world: {what} failed: {detail}")]
    Io { what: &'static str, detail: String },
    #[error("world: gathered commands of tick {tick} have {got} entries, expected {expected}")]
    CommandsSize {
        tick: u64,
        got: usize,
        expected: usize,
    },
    #[error("world: shut down before the run started")]
    ShutdownBeforeStart,
}

fn failed(what: &'static str, e: impl std::fmt::Debug) -> WorldError {
    WorldError::Io {
        what,
        detail: format!("{e:?}"),
    }
}

/// Where the commands of a tick come from.
pub trait TickDriver {
    /// The commands for `tick`, one per robot (index = id − 1).
    fn commands(&mut self, tick: u64) -> Result<&[ForwardedCommand], WorldError>;
}

/// Lockstep: the radar gathers every live robot's command and wakes the
/// world once; the world steps only then.
pub struct Lockstep {
    ready: Listener<Ipc>,
    gathered: CommandsSubscriber,
    buffer: Vec<ForwardedCommand>,
}

impl Lockstep {
    pub fn new(services: &Services) -> Result<Self, WorldError> {
        Ok(Self {
            ready: services.commands_ready_listener()?,
            gathered: services.commands_subscriber()?,
            buffer: Vec::with_capacity(services.robots() as usize),
        })
    }
}

impl TickDriver for Lockstep {
    fn commands(&mut self, tick: u64) -> Result<&[ForwardedCommand], WorldError> {
        loop {
            self.ready
                .blocking_wait(|_| {})
                .map_err(|e| failed("waiting for commands", e))?;
            while let Some(sample) = self
                .gathered
                .receive()
                .map_err(|e| failed("receiving commands", e))?
            {
                if sample.user_header().tick == tick {
                    self.buffer.clear();
                    self.buffer.extend_from_slice(sample.payload());
                    return Ok(&self.buffer);
                }
            }
        }
    }
}

/// Runs one run: waits for the orchestrator's start, then ticks until the
/// rendezvous test passes or the horizon is reached, then waits for the
/// orchestrator's shutdown. Returns the final tick.
pub fn run(domain: &Domain, params: WorldParams) -> Result<u64, WorldError> {
    let robots = params.robots;
    let services = Services::new("world", &domain.iceoryx_config(), robots)?;
    let frames = services.frame_publisher()?;
    let frame_ready = services.frame_ready_notifier()?;
    let control = services.control_listener()?;
    let mut driver = Lockstep::new(&services)?;
    let mut world = World::new(params);
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(world_ready_id(robots)))
        .map_err(|e| failed("ready notification", e))?;

    if wait_for_control(&control, control::START, None)? != control::START {
        return Err(WorldError::ShutdownBeforeStart);
    }

    loop {
        let status = world.status();
        let mut sample = frames
            .loan_slice_uninit(robots as usize)
            .map_err(|e| failed("loaning a frame", e))?;
        *sample.user_header_mut() = FrameHeader {
            tick: world.tick(),
            published_ns: swarm_protocol::world_to_all::monotonic_ns(),
            status: status as u32,
            robots,
        };
        let bodies = world.bodies();
        let sample = sample.write_from_fn(|i| BodyState::from(&bodies[i]));
        sample.send().map_err(|e| failed("publishing a frame", e))?;
        frame_ready
            .notify()
            .map_err(|e| failed("notifying the radar", e))?;
        if status.is_final() {
            break;
        }
        let tick = world.tick();
        let commands = driver.commands(tick)?;
        if commands.len() != robots as usize {
            return Err(WorldError::CommandsSize {
                tick,
                got: commands.len(),
                expected: robots as usize,
            });
        }
        world.step(commands);
    }
    // The orchestrator reads the final frame from our publisher: keep it
    // until told to go.
    wait_for_control(&control, control::SHUTDOWN, Some(LINGER))?;
    Ok(world.tick())
}

/// Waits for `wanted` (or SHUTDOWN, which always ends a wait); returns the
/// id seen, or SHUTDOWN after `timeout`.
fn wait_for_control(
    control: &Listener<Ipc>,
    wanted: usize,
    timeout: Option<Duration>,
) -> Result<usize, WorldError> {
    let deadline = timeout.map(|t| Instant::now() + t);
    loop {
        let mut seen = None;
        let record = |a: iceoryx2::prelude::EventActivation| {
            let id = a.id.as_value();
            if id == wanted || id == control::SHUTDOWN {
                seen = Some(id);
            }
        };
        match deadline {
            None => control.blocking_wait(record),
            Some(d) => {
                let left = d.saturating_duration_since(Instant::now());
                if left.is_zero() {
                    return Ok(control::SHUTDOWN);
                }
                control.timed_wait(record, left)
            }
        }
        .map_err(|e| failed("waiting for the orchestrator", e))?;
        if let Some(id) = seen {
            return Ok(id);
        }
    }
}

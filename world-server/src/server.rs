//! The world process: owns the ground truth, and each tick publishes the
//! frame, lets a driver supply the tick's commands, and steps.
//!
//! The tick loop is written against [`TickDriver`], so that lockstep (wait
//! for every live robot) and a wall-clock mode (wait until the tick's
//! deadline) are two drivers of one loop.

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_protocol::services::{CommandsSubscriber, FramePublisher, Ipc, control, world_ready_id};
use swarm_protocol::{
    BodyState, Domain, FailureSpec, ForwardedCommand, FrameHeader, Placement, RunConfig, RunStatus,
    ServiceError, Services,
};

use crate::world::{World, WorldParams};

#[derive(Debug, thiserror::Error)]
pub enum WorldError {
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("world: {what} failed: {source}")]
    Io {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("world: gathered commands of tick {tick} have {got} entries, expected {expected}")]
    CommandsSize {
        tick: u64,
        got: usize,
        expected: usize,
    },
    #[error("world: told to start a run but no new run config arrived")]
    NoConfig,
    #[error("world: run config is for {got} robots, this world serves {expected}")]
    WrongSize { got: u32, expected: u32 },
}

fn failed(what: &'static str, e: impl std::error::Error + Send + Sync + 'static) -> WorldError {
    WorldError::Io {
        what,
        source: Box::new(e),
    }
}

/// Where the commands of a tick come from.
pub trait TickDriver {
    /// The commands for `tick` of `run`, one per robot (index = id − 1).
    fn commands(&mut self, run: u64, tick: u64) -> Result<&[ForwardedCommand], WorldError>;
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
    fn commands(&mut self, run: u64, tick: u64) -> Result<&[ForwardedCommand], WorldError> {
        loop {
            self.ready
                .blocking_wait(|_| {})
                .map_err(|e| failed("waiting for commands", e))?;
            while let Some(sample) = self
                .gathered
                .receive()
                .map_err(|e| failed("receiving commands", e))?
            {
                let header = sample.user_header();
                if header.run == run && header.tick == tick {
                    self.buffer.clear();
                    self.buffer.extend_from_slice(sample.payload());
                    return Ok(&self.buffer);
                }
            }
        }
    }
}

/// The world's parameters for one run, from its config sample alone.
pub fn params_of(config: &RunConfig, placements: &[Placement]) -> WorldParams {
    WorldParams {
        robots: config.robots,
        seed: config.seed,
        dt_s: config.dt_s,
        max_time_s: config.max_time_s,
        rendezvous_km: config.rendezvous_km,
        max_speed_km_s: config.max_speed_km_s,
        noise_km: config.process_noise_km,
        anchor: config.anchor,
        initial_range_km: config.initial_range_km,
        max_range_km: config.max_range_km,
        workspace_km: config.workspace_km,
        placements: placements.iter().map(|p| (p.id, p.position_km)).collect(),
    }
}

/// The world process: waits for the orchestrator's start, runs the run
/// its config sample describes, and again, until told to shut down.
/// Returns the number of runs.
pub fn run(domain: &Domain, robots: u32) -> Result<u64, WorldError> {
    let services = Services::new("world", &domain.iceoryx_config(), robots)?;
    let frames = services.frame_publisher()?;
    let frame_ready = services.frame_ready_notifier()?;
    let control = services.control_listener()?;
    let configs = services.config_subscriber()?;
    let failures_in = services.failures_subscriber()?;
    let mut driver = Lockstep::new(&services)?;
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(world_ready_id(robots)))
        .map_err(|e| failed("ready notification", e))?;

    let mut runs = 0;
    let mut last_run = 0;
    while wait_for_control(&control)? == control::START {
        let mut config = None;
        while let Some(sample) = configs
            .receive()
            .map_err(|e| failed("receiving the run config", e))?
        {
            config = Some((*sample.user_header(), sample.payload().to_vec()));
        }
        let Some((config, placements)) = config.filter(|(c, _)| c.run > last_run) else {
            return Err(WorldError::NoConfig);
        };
        if config.robots != robots {
            return Err(WorldError::WrongSize {
                got: config.robots,
                expected: robots,
            });
        }
        last_run = config.run;
        // The run's failure schedule, published with its config.
        let mut failures = Vec::new();
        while let Some(sample) = failures_in
            .receive()
            .map_err(|e| failed("receiving the failure schedule", e))?
        {
            if sample.user_header().run == config.run {
                failures = sample.payload().to_vec();
            }
        }
        let world = World::new(params_of(&config, &placements));
        run_one(
            config.run,
            world,
            &failures,
            &frames,
            &frame_ready,
            &mut driver,
        )?;
        runs += 1;
    }
    // Tell the radar (and through it the robots) to leave too.
    publish(
        &frames,
        last_run,
        0,
        RunStatus::Shutdown,
        0,
        |_| unreachable!(),
        0,
    )?;
    frame_ready
        .notify()
        .map_err(|e| failed("notifying the radar", e))?;
    Ok(runs)
}

fn publish(
    frames: &FramePublisher,
    run: u64,
    tick: u64,
    status: RunStatus,
    robots: usize,
    state: impl FnMut(usize) -> BodyState,
    no_cut_vertex: u32,
) -> Result<(), WorldError> {
    let sample = frames
        .loan_slice_uninit(robots)
        .map_err(|e| failed("loaning a frame", e))?;
    let mut sample = sample.write_from_fn(state);
    *sample.user_header_mut() = FrameHeader {
        run,
        tick,
        published_ns: swarm_protocol::world_to_all::monotonic_ns(),
        status: status as u32,
        robots: robots as u32,
        no_cut_vertex,
        _reserved: 0,
    };
    sample.send().map_err(|e| failed("publishing a frame", e))?;
    Ok(())
}

/// Ticks one run until the rendezvous test passes or the horizon is reached.
fn run_one(
    run: u64,
    mut world: World,
    failures: &[FailureSpec],
    frames: &FramePublisher,
    frame_ready: &Notifier<Ipc>,
    driver: &mut impl TickDriver,
) -> Result<(), WorldError> {
    let robots = world.params().robots as usize;
    loop {
        // Scheduled kills take effect at the start of their tick.
        let no_cut_vertex = world.apply_failures(failures);
        let status = world.status();
        publish(
            frames,
            run,
            world.tick(),
            status,
            robots,
            |i| world.state(i),
            no_cut_vertex,
        )?;
        frame_ready
            .notify()
            .map_err(|e| failed("notifying the radar", e))?;
        if status.is_final() {
            return Ok(());
        }
        let tick = world.tick();
        let commands = driver.commands(run, tick)?;
        if commands.len() != robots {
            return Err(WorldError::CommandsSize {
                tick,
                got: commands.len(),
                expected: robots,
            });
        }
        world.step(commands);
    }
}

/// Waits for START or SHUTDOWN from the orchestrator; returns which.
fn wait_for_control(control: &Listener<Ipc>) -> Result<usize, WorldError> {
    loop {
        let mut seen = None;
        control
            .blocking_wait(|a| {
                let id = a.id.as_value();
                if id == control::START || id == control::SHUTDOWN {
                    // SHUTDOWN wins if both are pending.
                    seen = Some(seen.map_or(id, |s: usize| s.max(id)));
                }
            })
            .map_err(|e| failed("waiting for the orchestrator", e))?;
        if let Some(id) = seen {
            return Ok(id);
        }
    }
}

//! The world process: owns the ground truth, and each tick publishes the
//! frame when it is due, takes the tick's commands from the radar, and
//! steps.
//!
//! When a tick is due is a [`TickDriver`]'s: in lockstep at once (time
//! waits for every live robot, through the radar), in realtime on absolute
//! deadlines of the monotonic clock, tick k at start + k·dt/time_scale: no
//! drift, and a tick the world itself could not start on time is published
//! at once and marked an overrun (never skipped: the model needs every
//! tick).
//!
//! No wait here relies on a wake-up arriving: every wait has a timeout
//! after which the world looks for itself.

use std::time::Duration;

use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_model::task::Task;
use swarm_model::{ClockMode, LatePolicy};
use swarm_protocol::services::{
    CommandsSubscriber, ConfigSubscriber, FramePublisher, Ipc, control, world_ready_id,
};
use swarm_protocol::wait::wait;
use swarm_protocol::world_to_all::monotonic_ns;
use swarm_protocol::{
    BodyState, Domain, FailureSpec, ForwardedCommand, FrameHeader, RobotSetup, RunConfig,
    RunStatus, ServiceError, Services, TickHeader,
};

use crate::steering::{SteerPorts, Steering};
use crate::world::{World, WorldParams};

/// How long a wait lasts before the world looks again by itself.
pub(crate) const POLL: Duration = Duration::from_millis(50);

/// Before a realtime deadline the world sleeps until this close, then
/// spins: a stock kernel's wake-ups are tens of µs late.
const SPIN_NS: u64 = 200_000;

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
    #[error("world: run config is for {got} robots, this world serves {expected}")]
    WrongSize { got: u32, expected: u32 },
    /// Refused rather than published: no output may carry NaN.
    #[error("world: {0}")]
    NonFinite(crate::world::NonFinite),
}

pub(crate) fn failed(
    what: &'static str,
    e: impl std::error::Error + Send + Sync + 'static,
) -> WorldError {
    WorldError::Io {
        what,
        source: Box::new(e),
    }
}

/// When a tick was due, and what the radar must know of it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Due {
    pub scheduled_ns: u64,
    /// When the radar must hand over the tick's commands (0: no cutoff).
    pub commands_due_ns: u64,
    /// The world was not ready before the tick was due.
    pub overrun: bool,
}

/// When ticks are due.
pub trait TickDriver {
    /// Waits until tick `tick` may be published.
    fn due(&mut self, tick: u64) -> Due;

    /// The run was held `ns` (a pause): later ticks are due that much later.
    fn shift(&mut self, _ns: u64) {}
}

/// Lockstep: a tick is due as soon as the last one's commands are in.
pub struct Lockstep;

impl TickDriver for Lockstep {
    fn due(&mut self, _tick: u64) -> Due {
        Due {
            scheduled_ns: monotonic_ns(),
            commands_due_ns: 0,
            overrun: false,
        }
    }
}

/// Realtime: tick 0 warms the processes up, and the clock starts after it.
///
/// A run's first exchange is slow (each process touches its shared memory
/// and makes its first connections and wake-ups: 3–8 ms for N = 20 on the
/// benchmark machine against 0.5 ms later), and on an absolute schedule
/// every tick it made late would go without commands. So tick 0 is served
/// as in lockstep: due when published, its commands waited for (up to the
/// robots' deadline). Tick k ≥ 1 is then due at `start + (k − 1)·period`,
/// `start` a millisecond after tick 0's commands were in.
pub struct Wallclock {
    /// When tick 1 is due; unknown until tick 0 is served.
    start_ns: Option<u64>,
    period_ns: u64,
}

/// The slack given to tick 1, so that it too is waited for rather than
/// already late.
const START_SLACK_NS: u64 = 1_000_000;

impl Wallclock {
    pub fn new(period_ns: u64) -> Self {
        Self {
            start_ns: None,
            period_ns: period_ns.max(1),
        }
    }

    /// The time the radar's gathering ends before the next tick is due,
    /// for the radar to hand over and the world to step: a tenth of the
    /// period, within [50 µs, 2 ms].
    fn handover_ns(&self) -> u64 {
        (self.period_ns / 10).clamp(50_000, 2_000_000)
    }
}

impl TickDriver for Wallclock {
    fn due(&mut self, tick: u64) -> Due {
        if tick == 0 {
            self.start_ns = None;
            return Lockstep.due(0);
        }
        let start_ns = *self
            .start_ns
            .get_or_insert_with(|| monotonic_ns() + START_SLACK_NS);
        let scheduled_ns = start_ns + (tick - 1) * self.period_ns;
        let overrun = monotonic_ns() > scheduled_ns;
        sleep_until(scheduled_ns);
        Due {
            scheduled_ns,
            commands_due_ns: scheduled_ns + self.period_ns.saturating_sub(self.handover_ns()),
            overrun,
        }
    }

    /// Shifted, not caught up: no tick is due during a pause, nor made
    /// late by it.
    fn shift(&mut self, ns: u64) {
        if let Some(start) = &mut self.start_ns {
            *start += ns;
        }
    }
}

/// Sleeps on the monotonic clock until shortly before `deadline_ns`, then
/// spins to it.
pub(crate) fn sleep_until(deadline_ns: u64) {
    use rustix::thread::{ClockId, clock_nanosleep_absolute};
    loop {
        let now = monotonic_ns();
        if now >= deadline_ns {
            return;
        }
        if deadline_ns - now > SPIN_NS {
            let wake = deadline_ns - SPIN_NS;
            let at = rustix::time::Timespec {
                tv_sec: (wake / 1_000_000_000) as i64,
                tv_nsec: (wake % 1_000_000_000) as i64,
            };
            let _ = clock_nanosleep_absolute(ClockId::Monotonic, &at);
        } else {
            std::hint::spin_loop();
        }
    }
}

/// The world under SCHED_FIFO in realtime mode where it is permitted, back
/// to the normal policy otherwise; says whether it runs under SCHED_FIFO.
fn choose_scheduling(mode: ClockMode) -> bool {
    let (policy, priority) = match mode {
        ClockMode::Realtime => (libc::SCHED_FIFO, 10),
        ClockMode::Lockstep => (libc::SCHED_OTHER, 0),
    };
    let param = libc::sched_param {
        sched_priority: priority,
    };
    // SAFETY: a plain system call on this process with a valid parameter.
    let set = unsafe { libc::sched_setscheduler(0, policy, &param) } == 0;
    set && mode == ClockMode::Realtime
}

/// The radar's gathered commands, tick by tick.
pub struct CommandsIn {
    ready: Listener<Ipc>,
    gathered: CommandsSubscriber,
    buffer: Vec<ForwardedCommand>,
}

impl CommandsIn {
    pub fn new(services: &Services) -> Result<Self, WorldError> {
        Ok(Self {
            ready: services.commands_ready_listener()?,
            gathered: services.commands_subscriber()?,
            buffer: Vec::with_capacity(services.robots() as usize),
        })
    }

    /// The commands for `tick` of `run`, one per robot (index = id − 1),
    /// and the header the radar sent them with.
    pub fn commands(
        &mut self,
        run: u64,
        tick: u64,
    ) -> Result<(&[ForwardedCommand], TickHeader), WorldError> {
        loop {
            while let Some(sample) = self
                .gathered
                .receive()
                .map_err(|e| failed("receiving commands", e))?
            {
                let header = *sample.user_header();
                if header.run == run && header.tick == tick {
                    self.buffer.clear();
                    self.buffer.extend_from_slice(sample.payload());
                    return Ok((&self.buffer, header));
                }
            }
            wait(&self.ready, POLL, |_| {}).map_err(|e| failed("waiting for commands", e))?;
        }
    }
}

/// The world's parameters for one run, from its config sample and the
/// processes' task (`SWARM_TASK`).
pub fn params_of(config: &RunConfig, setups: &[RobotSetup], task: &Task) -> WorldParams {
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
        placements: setups
            .iter()
            .filter(|s| s.placed != 0)
            .map(|s| (s.id, s.position_km))
            .collect(),
        late_policy: config.late_policy().unwrap_or(LatePolicy::Zero),
        planar: config.is_planar(),
        ends_on_rendezvous: task.ends_on_success(),
    }
}

/// What the orchestrator asks of the world next.
enum Control {
    /// Run this config (its failure schedule is read after it).
    Start(RunConfig, Vec<RobotSetup>),
    Shutdown,
}

/// The world process: waits for the orchestrator's start, runs the run
/// its config sample describes, and again, until told to shut down.
/// Every run is of `task`, the processes' own. Returns the number of runs.
pub fn run(domain: &Domain, robots: u32, task: &Task) -> Result<u64, WorldError> {
    let services = Services::new("world", &domain.iceoryx_config(), robots)?;
    let frames = services.frame_publisher()?;
    let frame_ready = services.frame_ready_notifier()?;
    let control = services.control_listener()?;
    let configs = services.config_subscriber()?;
    let failures_in = services.failures_subscriber()?;
    let mut commands = CommandsIn::new(&services)?;
    let steer = SteerPorts::new(&services)?;
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(world_ready_id(robots)))
        .map_err(|e| failed("ready notification", e))?;

    let mut runs = 0;
    let mut last_run = 0;
    while let Control::Start(config, setups) = next_control(&control, &configs, last_run)? {
        if config.robots != robots {
            return Err(WorldError::WrongSize {
                got: config.robots,
                expected: robots,
            });
        }
        last_run = config.run;
        // The run's failure schedule, published before its config.
        let mut failures = Vec::new();
        while let Some(sample) = failures_in
            .receive()
            .map_err(|e| failed("receiving the failure schedule", e))?
        {
            if sample.user_header().run == config.run {
                failures = sample.payload().to_vec();
            }
        }
        let mode = config.clock_mode().unwrap_or(ClockMode::Lockstep);
        let fifo = choose_scheduling(mode);
        let mut driver: Box<dyn TickDriver> = match mode {
            ClockMode::Lockstep => Box::new(Lockstep),
            ClockMode::Realtime => Box::new(Wallclock::new(config.tick_period_ns())),
        };
        let ports = Ports {
            frames: &frames,
            frame_ready: &frame_ready,
            realtime_priority: fifo,
            steer: &steer,
            control: &control,
        };
        let world = World::new(params_of(&config, &setups, task));
        let steering = Steering::new(config.run, mode == ClockMode::Lockstep);
        run_one(
            config.run,
            world,
            failures,
            steering,
            &ports,
            driver.as_mut(),
            &mut commands,
        )?;
        runs += 1;
    }
    // Tell the radar (and through it the robots) to leave too.
    let header = FrameHeader {
        run: last_run,
        status: RunStatus::Shutdown as u32,
        ..FrameHeader::default()
    };
    publish(&frames, header, 0, |_| unreachable!())?;
    frame_ready
        .notify()
        .map_err(|e| failed("notifying the radar", e))?;
    Ok(runs)
}

/// Where frames go.
struct Ports<'a> {
    frames: &'a FramePublisher,
    frame_ready: &'a Notifier<Ipc>,
    realtime_priority: bool,
    steer: &'a SteerPorts,
    /// Wakes a paused world for the next steering request.
    control: &'a Listener<Ipc>,
}

fn publish(
    frames: &FramePublisher,
    mut header: FrameHeader,
    robots: usize,
    state: impl FnMut(usize) -> BodyState,
) -> Result<(), WorldError> {
    let sample = frames
        .loan_slice_uninit(robots)
        .map_err(|e| failed("loaning a frame", e))?;
    let mut sample = sample.write_from_fn(state);
    header.robots = robots as u32;
    header.published_ns = monotonic_ns();
    *sample.user_header_mut() = header;
    sample.send().map_err(|e| failed("publishing a frame", e))?;
    Ok(())
}

/// Ticks one run until the rendezvous test passes or the horizon is reached.
fn run_one(
    run: u64,
    mut world: World,
    mut failures: Vec<FailureSpec>,
    mut steering: Steering,
    ports: &Ports,
    driver: &mut dyn TickDriver,
    commands_in: &mut CommandsIn,
) -> Result<(), WorldError> {
    let robots = world.params().robots as usize;
    // What the radar said with the last commands (nothing yet at tick 0).
    let mut radar = TickHeader::default();
    let mut alive_before = Vec::with_capacity(robots);
    loop {
        // Steering takes effect at the boundary, then scheduled kills (and
        // steered ones, after them) at the start of their tick.
        steering.at_boundary(
            ports.steer,
            ports.control,
            &mut world,
            &mut failures,
            driver,
        )?;
        if steering.has_kills() {
            alive_before.clear();
            alive_before.extend(world.bodies().iter().map(|b| b.is_alive()));
        }
        let no_cut_vertex = world.apply_failures(&failures);
        steering.after_failures(ports.steer, &world, &alive_before)?;
        let status = world.status();
        let tick = world.tick();
        if let Some(bad) = world.nonfinite() {
            return Err(WorldError::NonFinite(bad));
        }
        let due = driver.due(tick);
        let header = FrameHeader {
            run,
            tick,
            scheduled_ns: due.scheduled_ns,
            commands_due_ns: due.commands_due_ns,
            status: status as u32,
            no_cut_vertex,
            overrun: u32::from(due.overrun),
            lost_wakeups: radar.lost_wakeups,
            realtime_priority: u32::from(ports.realtime_priority),
            ..FrameHeader::default()
        };
        publish(ports.frames, header, robots, |i| world.state(i))?;
        ports
            .frame_ready
            .notify()
            .map_err(|e| failed("notifying the radar", e))?;
        if status.is_final() {
            return Ok(());
        }
        let (commands, header) = commands_in.commands(run, tick)?;
        if commands.len() != robots {
            return Err(WorldError::CommandsSize {
                tick,
                got: commands.len(),
                expected: robots,
            });
        }
        radar = header;
        world.step(commands);
    }
}

/// Waits for the next run (a config newer than `last_run`; its START is
/// only the wake-up) or SHUTDOWN from the orchestrator.
fn next_control(
    control: &Listener<Ipc>,
    configs: &ConfigSubscriber,
    last_run: u64,
) -> Result<Control, WorldError> {
    // A run starts on the start signal, never on its config alone: the
    // config sample reaches its N + 2 subscribers one after another, and a
    // world that started on its own copy had the radar (or a robot) see
    // frame 0 before its copy at N = 1,000. The start comes after the send.
    let mut started = false;
    loop {
        let mut shutdown = false;
        wait(control, POLL, |a| {
            shutdown |= a.id.as_value() == control::SHUTDOWN;
            started |= a.id.as_value() == control::START;
        })
        .map_err(|e| failed("waiting for the orchestrator", e))?;
        if shutdown {
            return Ok(Control::Shutdown);
        }
        if !started {
            continue;
        }
        let mut newest = None;
        while let Some(sample) = configs
            .receive()
            .map_err(|e| failed("receiving the run config", e))?
        {
            if sample.user_header().run > last_run {
                newest = Some((*sample.user_header(), sample.payload().to_vec()));
            }
        }
        if let Some((config, setups)) = newest {
            return Ok(Control::Start(config, setups));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tick_zero_warms_up_and_later_ticks_are_due_on_absolute_deadlines() {
        let period = 2_000_000;
        let mut clock = Wallclock::new(period);
        let warm_up = clock.due(0);
        assert_eq!((warm_up.commands_due_ns, warm_up.overrun), (0, false));
        // However long tick 0 took, tick 1 is due a little after it.
        std::thread::sleep(Duration::from_millis(3));
        let before = monotonic_ns();
        let first = clock.due(1);
        assert!(!first.overrun);
        assert!(first.scheduled_ns >= before + START_SLACK_NS);
        assert!(first.scheduled_ns <= monotonic_ns());
        let due = clock.due(4);
        assert_eq!(due.scheduled_ns, first.scheduled_ns + 3 * period);
        assert!(monotonic_ns() >= due.scheduled_ns, "not before its time");
        assert_eq!(due.commands_due_ns, due.scheduled_ns + period - 200_000);
        // Ready after its deadline: published at once, an overrun.
        std::thread::sleep(Duration::from_millis(5));
        let late = clock.due(5);
        assert!(late.overrun);
        assert_eq!(late.scheduled_ns, first.scheduled_ns + 4 * period);
    }

    #[test]
    fn the_handover_is_a_tenth_of_the_period_within_bounds() {
        let at = |period| Wallclock::new(period).handover_ns();
        assert_eq!(at(1_000_000), 100_000);
        assert_eq!(at(100_000), 50_000);
        assert_eq!(at(100_000_000), 2_000_000);
    }
}

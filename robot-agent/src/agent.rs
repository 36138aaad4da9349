//! The robot process's loop: wake on its own detections, decide, answer.
//!
//! One wake-up per tick: the detection sample is also the tick signal, and
//! the power setting for tick k+1 travels with the command for tick k.

use std::time::{Duration, Instant};

use glam::DVec3;
use iceoryx2::prelude::EventId;
use swarm_model::{ClockMode, Delay, Spend};
use swarm_protocol::wait::wait;
use swarm_protocol::{Command, Domain, RobotId, RunConfig, SenseControl, ServiceError, Services};

use crate::controllers::{ControllerKind, ControllerParams, decide};

/// The shortest a wait for detections lasts before the robot looks anyway.
const POLL: Duration = Duration::from_millis(50);

/// How long to wait for detections before looking anyway (a wake-up can
/// be lost). In lockstep, twice the last tick's interval, within [`POLL`]
/// and a quarter of the robot's deadline: a fixed 50 ms woke each robot of
/// a 100 ms tick (N = 1,000) two extra times per tick, a third of the
/// robots' CPU. In realtime the next detections are due one period after
/// the last: wait until a quarter period past that, then look every
/// quarter period (200 µs to 50 ms), so that a lost wake-up costs no tick
/// and a robot wakes once per tick when none is lost (polling every
/// quarter period all along made N = 100 at 100 Hz use 1.2 cores against
/// 0.8 and miss ten times as often).
#[derive(Debug, Clone, Copy)]
struct Patience {
    last_detections: Option<Instant>,
    longest: Duration,
    poll: Duration,
    /// Realtime: the tick period (the poll is fixed by it).
    period: Option<Duration>,
}

impl Patience {
    fn new() -> Self {
        Self {
            last_detections: None,
            longest: POLL,
            poll: POLL,
            period: None,
        }
    }

    fn for_run(&mut self, config: &RunConfig) {
        self.period = (config.clock_mode() == Some(ClockMode::Realtime))
            .then(|| Duration::from_nanos(config.tick_period_ns()));
        match self.period {
            Some(period) => self.poll = (period / 4).clamp(Duration::from_micros(200), POLL),
            None => {
                self.longest =
                    (Duration::from_millis(u64::from(config.robot_timeout_ms)) / 4).max(POLL)
            }
        }
    }

    fn detections_came(&mut self) {
        let now = Instant::now();
        if let Some(last) = self.last_detections.replace(now)
            && self.period.is_none()
        {
            self.poll = (2 * (now - last)).clamp(POLL, self.longest);
        }
    }

    /// The next wait's timeout.
    fn timeout(&self) -> Duration {
        match (self.period, self.last_detections) {
            (Some(period), Some(last)) => {
                let due = last + period + self.poll;
                due.saturating_duration_since(Instant::now()).max(self.poll)
            }
            _ => self.poll,
        }
    }
}

/// With `SWARM_AGENT_TIMES=DIR` in the environment, each tick's time from
/// the wake-up that brought its detections to its command sent, in ns, one
/// line per tick, written to `DIR/ID.txt` when the robot is told to stop
/// (the Python package does the same): what `scripts/python_agents_bench.py`
/// compares between agents. Off, and free, otherwise.
struct WakeTimes {
    dir: Option<std::path::PathBuf>,
    ns: Vec<u64>,
}

impl WakeTimes {
    fn from_env() -> Self {
        Self {
            dir: std::env::var_os("SWARM_AGENT_TIMES").map(Into::into),
            ns: Vec::new(),
        }
    }

    fn record(&mut self, woke: Instant) {
        if self.dir.is_some() {
            self.ns.push(woke.elapsed().as_nanos() as u64);
        }
    }

    fn write(&self, id: RobotId) {
        if let Some(dir) = &self.dir {
            let lines: String = self.ns.iter().map(|ns| format!("{ns}\n")).collect();
            if let Err(e) = std::fs::write(dir.join(format!("{id}.txt")), lines) {
                eprintln!(
                    "robot {id}: cannot write its wake times into {}: {e}",
                    dir.display()
                );
            }
        }
    }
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

#[derive(Debug, thiserror::Error)]
pub enum AgentError {
    #[error(transparent)]
    Service(#[from] ServiceError),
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
}

/// Robot `id`'s controller for a run, from the run's config alone (the
/// anchor runs none).
pub fn controller_of(id: RobotId, config: &RunConfig) -> ControllerParams {
    // An unknown code is not ours to guess: stay put.
    let kind = config
        .controller()
        .unwrap_or(ControllerKind::Static)
        .of_robot(id, config.anchor);
    ControllerParams {
        kind,
        max_speed_km_s: config.max_speed_km_s,
        dt_s: config.dt_s,
        lambda_steps: config.lambda_steps,
        clamp_to_target: config.clamp_to_target != 0,
        n_min: config.n_min,
        range_step_km: config.range_step_km,
        max_range_km: config.max_range_km,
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

/// Serves runs until the radar says the processes are shutting down;
/// returns the ticks answered.
pub fn run(domain: &Domain, config: &AgentConfig) -> Result<u64, AgentError> {
    run_with(domain, config, Act::Send)
}

/// [`run`], with `act` deciding what becomes of each command.
pub fn run_with(
    domain: &Domain,
    config: &AgentConfig,
    mut act: impl FnMut(Command) -> Act,
) -> Result<u64, AgentError> {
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
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(id as usize))
        .map_err(|e| failed(id, "ready notification", e))?;

    let mut relative = Vec::with_capacity(config.robots as usize);
    let mut answered = 0;
    let mut run = 0;
    let mut seed = 0;
    let mut controller = controller_of(id, &RunConfig::default());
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
            seed = new.seed;
            controller = controller_of(id, &new);
            delay = setup.delay.delay();
            patience.for_run(&new);
        }
        relative.clear();
        relative.extend(
            sample
                .payload()
                .iter()
                .map(|d| DVec3::from_array(d.relative_km)),
        );
        drop(sample);
        let decision = decide(&controller, &relative, header.range_km);
        spend(&delay, delay.at(seed, id, header.tick));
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

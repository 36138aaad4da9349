//! `swarm bench --floor`: the IPC floor of a tick, one hop between two
//! processes of ours. The orchestrator plays the radar and a child of the
//! same binary (argv[0] [`ECHO_PROGRAM`]) plays robot 1, over the very
//! services and ports a run uses: detections out and a wake-up, a command
//! back and a wake-up, each side waiting with the run's [`wait`] (poll,
//! then drain). Half a round trip is one hop. The same exchange waiting
//! with iceoryx2's own `timed_wait` instead shows what our poll adds, and
//! with both sides spinning on `receive` and no event, what the wake-up
//! itself costs. Where the two processes run matters as much as how they
//! wait: on one core a wake-up is a context switch, across two it is an
//! interrupt to the other core (in a VM, to a vCPU the host may have put
//! to sleep), so each is measured pinned as well as where the scheduler
//! puts them.

use std::ffi::OsString;
use std::path::Path;
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use clap::Parser;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::prelude::EventId;
use swarm_engine::supervisor::{Role, Supervisor, describe};
use swarm_protocol::services::{CommandSubscriber, DetectionPublisher, Ipc};
use swarm_protocol::wait::wait;
use swarm_protocol::{
    Command, Detection, DetectionHeader, Domain, DomainError, ProcessArgs, RobotId, SenseControl,
    ServiceError, Services,
};

use super::stats::{median, quantile};

/// argv[0] of the echo process (`swarm` dispatches on it).
pub const ECHO_PROGRAM: &str = "swarm-floor-echo";

/// The robot whose services the echo uses.
const ECHO: RobotId = 1;

/// How long a wait lasts before it looks anyway (a wake-up can be lost).
/// Far above a hop, so a lost one shows in the tail and is counted.
const LOOK_AFTER: Duration = Duration::from_millis(10);

/// A round trip, or the echo's start, taking longer than this is a
/// failure, not a figure.
const STALL: Duration = Duration::from_secs(10);

/// How the receiving side of a hop learns a sample is in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Receive {
    /// Blocked in [`wait`] (poll, then drain) until the sender's
    /// notification wakes it: a run's hop.
    Wake,
    /// Blocked in iceoryx2's `Listener::timed_wait` (a blocking receive on
    /// its socket, no poll).
    Timed,
    /// Spinning on `receive`, with no event at all.
    Spin,
}

impl Receive {
    pub fn notifies(self) -> bool {
        self != Receive::Spin
    }

    pub fn label(self) -> &'static str {
        match self {
            Receive::Wake => "event wake (poll + drain)",
            Receive::Timed => "event wake (iceoryx2 timed_wait)",
            Receive::Spin => "busy poll, no event",
        }
    }

    /// Waits for a notification on `listener` if this mode does; returns
    /// whether the wait was a lost wake-up (only [`wait`] can tell).
    fn wait(self, listener: &Listener<Ipc>) -> Result<bool, FloorError> {
        let waited = match self {
            Receive::Wake => wait(listener, LOOK_AFTER, |_| {}).map(|w| w.lost_wakeup()),
            Receive::Timed => listener.timed_wait(|_| {}, LOOK_AFTER).map(|_| false),
            Receive::Spin => Ok(false),
        };
        waited.map_err(|e| failed("waiting for a notification", e))
    }
}

/// Where the two processes of a hop run.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Placement {
    /// Wherever the scheduler puts them, as in a run.
    Scheduled,
    /// Both pinned to one core.
    OneCore,
    /// Each pinned to a core of its own.
    TwoCores,
}

impl Placement {
    /// The cores (of those this process may use) that the orchestrator's
    /// thread and the echo are pinned to; `None` when not pinned or when
    /// there are too few cores.
    fn cores(self) -> Option<(usize, usize)> {
        let allowed = rustix::thread::sched_getaffinity(None).ok()?;
        let mut cores = (0..rustix::thread::CpuSet::MAX_CPU).filter(|&c| allowed.is_set(c));
        let first = cores.next()?;
        match self {
            Placement::Scheduled => None,
            Placement::OneCore => Some((first, first)),
            Placement::TwoCores => Some((first, cores.next()?)),
        }
    }

    /// Whether this machine can place the processes so.
    pub fn possible(self) -> bool {
        self == Placement::Scheduled || self.cores().is_some()
    }

    pub fn label(self) -> &'static str {
        match self {
            Placement::Scheduled => "as scheduled",
            Placement::OneCore => "one core",
            Placement::TwoCores => "two cores",
        }
    }
}

/// What `swarm bench --floor` measures, in order: a run's hop where the
/// scheduler puts it and pinned both ways; iceoryx2's own wait beside
/// ours on the steadiest placement; and the hop without any event, which
/// needs a core per spinner.
pub const CASES: [(Receive, Placement); 5] = [
    (Receive::Wake, Placement::Scheduled),
    (Receive::Wake, Placement::OneCore),
    (Receive::Wake, Placement::TwoCores),
    (Receive::Timed, Placement::OneCore),
    (Receive::Spin, Placement::TwoCores),
];

/// Pins the calling thread to `core` until dropped (the echo, forked from
/// it, starts there too).
struct Pinned(rustix::thread::CpuSet);

impl Pinned {
    fn to(core: usize) -> Result<Self, FloorError> {
        let before =
            rustix::thread::sched_getaffinity(None).map_err(|e| failed("reading affinity", e))?;
        pin(core)?;
        Ok(Self(before))
    }
}

impl Drop for Pinned {
    fn drop(&mut self) {
        let _ = rustix::thread::sched_setaffinity(None, &self.0);
    }
}

fn pin(core: usize) -> Result<(), FloorError> {
    let set = swarm_engine::supervisor::cpu_set(&[core]).expect("one CPU");
    rustix::thread::sched_setaffinity(None, &set).map_err(|e| failed("pinning to a core", e))
}

#[derive(Debug, Clone)]
pub struct FloorOptions {
    pub round_trips: u32,
    pub warm_up: u32,
    /// Detections in each sample out.
    pub detections: usize,
    pub domain_tag: Option<String>,
}

/// One receive mode's hops.
#[derive(Debug, Clone, Copy)]
pub struct Hops {
    pub median_us: f64,
    pub p99_us: f64,
    /// Waits that ran to their timeout though a reply was in.
    pub lost_wakeups: u64,
}

#[derive(Debug, thiserror::Error)]
pub enum FloorError {
    #[error(transparent)]
    Domain(#[from] DomainError),
    #[error(transparent)]
    Service(#[from] ServiceError),
    #[error("the IPC floor: {what} failed: {source}")]
    Io {
        what: &'static str,
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
    #[error("the IPC floor: the echo process {0}")]
    EchoEnded(String),
    #[error("the IPC floor: no answer from the echo process in {STALL:?}")]
    Stalled,
    #[error("the IPC floor: its domain left files behind: {0:?}")]
    Leftovers(Vec<std::path::PathBuf>),
    #[error("interrupted")]
    Interrupted,
}

fn failed(what: &'static str, e: impl std::error::Error + Send + Sync + 'static) -> FloorError {
    FloorError::Io {
        what,
        source: Box::new(e),
    }
}

/// One mode's hops: a fresh domain, an echo started in it, `warm_up` round
/// trips then `round_trips` timed ones, the echo stopped and reaped and
/// the domain removed.
pub fn measure(
    executable: &Path,
    options: &FloorOptions,
    receive: Receive,
    placement: Placement,
    interrupted: &AtomicBool,
) -> Result<Hops, FloorError> {
    let cores = placement.cores();
    // N sizes every service: a detection sample holds up to N − 1.
    let robots = options.detections as u32 + 1;
    let mut resources = Resources {
        supervisor: Supervisor::new().map_err(|e| failed("starting the log thread", e))?,
        domain: Domain::unique(None, options.domain_tag.as_deref())?,
    };
    let _lock = resources.domain.create_root()?;
    let measured = (|| {
        let mut radar = Radar::open(&resources.domain, robots, options.detections)?;
        let mut args = vec![
            "--domain".to_string(),
            resources.domain.prefix().to_string(),
            "--root".into(),
            resources.domain.root().display().to_string(),
            "--robots".into(),
            robots.to_string(),
        ];
        args.extend(["--receive".into(), format!("{receive:?}").to_lowercase()]);
        if let Some((_, echo)) = cores {
            args.extend(["--core".into(), echo.to_string()]);
        }
        // Pinned only now, so that no helper thread (the log thread) is.
        let _pinned = cores.map(|(mine, _)| Pinned::to(mine)).transpose()?;
        // The supervisor's roles are a run's: the echo stands for robot 1.
        resources
            .supervisor
            .spawn_named(Role::Robot(ECHO), executable, ECHO_PROGRAM, &args)
            .map_err(|e| failed("starting the echo process", e))?;
        radar.wait_ready(&mut resources.supervisor, interrupted)?;
        let mut one_way_us = Vec::with_capacity(options.round_trips.min(1 << 20) as usize);
        for tick in 0..u64::from(options.warm_up + options.round_trips) {
            if interrupted.load(Ordering::Relaxed) {
                return Err(FloorError::Interrupted);
            }
            let round_trip = radar.round_trip(tick, receive, &mut resources.supervisor)?;
            if tick >= u64::from(options.warm_up) {
                one_way_us.push(round_trip.as_secs_f64() * 1e6 / 2.0);
            }
        }
        radar.stop(&mut resources.supervisor)?;
        Ok(Hops {
            median_us: median(&mut one_way_us),
            p99_us: quantile(&mut one_way_us, 0.99),
            lost_wakeups: radar.lost_wakeups,
        })
    })();
    // The orchestrator's ports and node are gone by now (the closure owned
    // them): the domain can go.
    let closed = resources.close();
    let hops = measured?;
    closed?;
    Ok(hops)
}

/// The echo and the domain: both gone however the measurement ends.
struct Resources {
    supervisor: Supervisor,
    domain: Domain,
}

impl Resources {
    /// Ends the echo if it still runs, removes the domain and checks that
    /// nothing of it is left.
    fn close(&mut self) -> Result<(), FloorError> {
        self.supervisor.terminate_all(Duration::from_millis(200));
        self.domain.remove()?;
        let mut left = self.domain.shm_entries();
        if self.domain.root().exists() {
            left.push(self.domain.root().to_path_buf());
        }
        if left.is_empty() {
            Ok(())
        } else {
            Err(FloorError::Leftovers(left))
        }
    }
}

impl Drop for Resources {
    fn drop(&mut self) {
        // A second close after a successful one finds nothing to do.
        let _ = self.close();
    }
}

/// The orchestrator's side, in the radar's place.
struct Radar {
    detections: DetectionPublisher,
    wake: Notifier<Ipc>,
    commands: CommandSubscriber,
    answered: Listener<Ipc>,
    ready: Listener<Ipc>,
    /// Owns the node: dropped after its ports.
    _services: Services,
    sample_len: usize,
    lost_wakeups: u64,
}

impl Radar {
    /// Its ports exist before the echo starts, so the echo's first answer
    /// always has a reader.
    fn open(domain: &Domain, robots: u32, sample_len: usize) -> Result<Self, FloorError> {
        let services = Services::new("floor", &domain.iceoryx_config(), robots)?;
        Ok(Self {
            detections: services.detections_publisher(ECHO)?,
            wake: services.detections_ready_notifier(ECHO)?,
            commands: services.command_subscriber(ECHO)?,
            answered: services.command_ready_listener()?,
            ready: services.ready_listener()?,
            _services: services,
            sample_len,
            lost_wakeups: 0,
        })
    }

    fn wait_ready(
        &mut self,
        supervisor: &mut Supervisor,
        interrupted: &AtomicBool,
    ) -> Result<(), FloorError> {
        let began = Instant::now();
        loop {
            let mut ready = false;
            wait(&self.ready, LOOK_AFTER, |a| {
                ready |= a.id.as_value() == ECHO as usize
            })
            .map_err(|e| failed("waiting for the echo to be ready", e))?;
            if ready {
                return Ok(());
            }
            check_echo(supervisor)?;
            if interrupted.load(Ordering::Relaxed) {
                return Err(FloorError::Interrupted);
            }
            if began.elapsed() > STALL {
                return Err(FloorError::Stalled);
            }
        }
    }

    fn send(&self, tick: u64, control: SenseControl) -> Result<(), FloorError> {
        let mut sample = self
            .detections
            .loan_slice_uninit(self.sample_len)
            .map_err(|e| failed("loaning a sample", e))?;
        *sample.user_header_mut() = DetectionHeader {
            run: 1,
            tick,
            range_km: 1.0,
            control: control as u32,
            _reserved: 0,
        };
        let sample = sample.write_from_fn(|i| Detection {
            relative_km: [i as f64, 1.0, 2.0],
        });
        sample.send().map_err(|e| failed("sending a sample", e))?;
        Ok(())
    }

    /// Sends tick `tick`'s sample and returns when the echo's answer for it
    /// is in.
    fn round_trip(
        &mut self,
        tick: u64,
        receive: Receive,
        supervisor: &mut Supervisor,
    ) -> Result<Duration, FloorError> {
        let began = Instant::now();
        self.send(tick, SenseControl::Sense)?;
        if receive.notifies() {
            self.wake
                .notify()
                .map_err(|e| failed("waking the echo", e))?;
        }
        let mut looks = 0u32;
        loop {
            self.lost_wakeups += u64::from(receive.wait(&self.answered)?);
            while let Some(answer) = self
                .commands
                .receive()
                .map_err(|e| failed("receiving the answer", e))?
            {
                if answer.payload().tick == tick {
                    return Ok(began.elapsed());
                }
            }
            looks = looks.wrapping_add(1);
            // Spinning, the clock is read only now and then.
            if receive.notifies() || looks.is_multiple_of(1024) {
                if began.elapsed() > STALL {
                    check_echo(supervisor)?;
                    return Err(FloorError::Stalled);
                }
            } else {
                std::hint::spin_loop();
            }
        }
    }

    /// Tells the echo to leave and waits until it has ended and is reaped.
    fn stop(&mut self, supervisor: &mut Supervisor) -> Result<(), FloorError> {
        self.send(0, SenseControl::Stop)?;
        self.wake
            .notify()
            .map_err(|e| failed("waking the echo", e))?;
        let began = Instant::now();
        while began.elapsed() < STALL {
            if let Some(death) = supervisor.poll().first() {
                return if death.status.success() {
                    Ok(())
                } else {
                    Err(FloorError::EchoEnded(describe(death.status)))
                };
            }
            std::thread::sleep(Duration::from_millis(1));
        }
        Err(FloorError::Stalled)
    }
}

/// An echo that ended before it was asked to is a failure.
fn check_echo(supervisor: &mut Supervisor) -> Result<(), FloorError> {
    match supervisor.poll().first() {
        Some(death) => Err(FloorError::EchoEnded(describe(death.status))),
        None => Ok(()),
    }
}

/// The echo process: robot 1's side of the hop.
#[derive(Debug, Parser)]
#[command(name = ECHO_PROGRAM)]
struct EchoArgs {
    #[command(flatten)]
    process: ProcessArgs,
    /// How to learn that a sample is in (spin: notify nothing either).
    #[arg(long, value_enum)]
    receive: Receive,
    /// Pin the echo to this core.
    #[arg(long)]
    core: Option<usize>,
}

/// `swarm-floor-echo`: answers every sample with a command until told to
/// stop; started only by `swarm bench --floor`.
pub fn echo_main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    swarm_protocol::iceoryx_log::init();
    let args = EchoArgs::parse_from(args);
    let receive = args.receive;
    args.process.serve(ECHO_PROGRAM, |domain, robots| {
        args.core.map(pin).transpose()?;
        echo(domain, robots, receive)
    })
}

/// Answers each sample as a robot would, reading its detections first.
/// Returns the samples answered.
fn echo(domain: &Domain, robots: u32, receive: Receive) -> Result<u64, FloorError> {
    let services = Services::new("floor-echo", &domain.iceoryx_config(), robots)?;
    let detections = services.detections_subscriber(ECHO)?;
    let wake = services.detections_ready_listener(ECHO)?;
    let command = services.command_publisher(ECHO)?;
    let answered = services.command_ready_notifier()?;
    services
        .ready_notifier()?
        .notify_with_custom_event_id(EventId::new(ECHO as usize))
        .map_err(|e| failed("saying ready", e))?;
    let mut echoed = 0;
    loop {
        receive.wait(&wake)?;
        let mut any = false;
        while let Some(sample) = detections
            .receive()
            .map_err(|e| failed("receiving a sample", e))?
        {
            any = true;
            let header = *sample.user_header();
            match header.control() {
                Some(SenseControl::Stop) => return Ok(echoed),
                Some(SenseControl::Sense) => {}
                None => continue,
            }
            let sum = sample.payload().iter().fold([0.0; 3], |s, d| {
                [
                    s[0] + d.relative_km[0],
                    s[1] + d.relative_km[1],
                    s[2] + d.relative_km[2],
                ]
            });
            drop(sample);
            command
                .send_copy(Command {
                    run: header.run,
                    tick: header.tick,
                    velocity_km_s: sum,
                    next_range_km: header.range_km,
                })
                .map_err(|e| failed("sending the answer", e))?;
            if receive.notifies() {
                answered
                    .notify_with_custom_event_id(EventId::new(ECHO as usize))
                    .map_err(|e| failed("notifying the answer", e))?;
            }
            echoed += 1;
        }
        if !any && receive == Receive::Spin {
            std::hint::spin_loop();
        }
    }
}

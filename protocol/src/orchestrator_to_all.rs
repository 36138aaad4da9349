//! orchestrator → world, radar and robots: the settings of the next run.
//!
//! Processes are started once per domain and can serve many runs one after
//! another (a campaign reuses them). Each run begins with one of these
//! samples: every process rebuilds its state from it alone, so a reused
//! process starts every run from the same clean state as a fresh one.

use iceoryx2::prelude::*;

use swarm_model::{ClockMode, ControllerKind, Delay, LatePolicy, RandomDelay, Spend};

use crate::Vec3;

/// Header of a run-config sample; the payload is one [`RobotSetup`] per
/// robot.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RunConfig")]
pub struct RunConfig {
    /// The run's number in this domain, from 1; frames, detections and
    /// commands carry it, so nothing of one run is taken for another's.
    pub run: u64,
    pub seed: u64,
    pub robots: u32,
    /// The static robot's id, 0 for none.
    pub anchor: u32,
    pub dt_s: f64,
    pub max_time_s: f64,
    pub rendezvous_km: f64,
    pub workspace_km: f64,
    pub max_speed_km_s: f64,
    pub process_noise_km: f64,
    pub initial_range_km: f64,
    pub max_range_km: f64,
    pub radar_noise_km: f64,
    pub range_step_km: f64,
    /// The robots' [`ControllerKind`] code (the anchor runs `Static`
    /// whatever this says).
    pub controller: u32,
    pub n_min: u32,
    pub lambda_steps: u32,
    /// 1: clamp the circumcenter step to the target (MODEL.md option).
    pub clamp_to_target: u32,
    /// A robot that has not answered this long after its detections were
    /// sent is destroyed.
    pub robot_timeout_ms: u32,
    /// A [`ClockMode`] code.
    pub clock_mode: u32,
    /// A [`LatePolicy`] code (realtime).
    pub late_policy: u32,
    /// 1: planar mode (MODEL.md): the world keeps every robot's z, the
    /// radar's noise has no z. Was padding (`_reserved`, always 0), so a
    /// 3D run's sample is byte for byte as before.
    pub planar: u32,
    /// Simulated seconds per wall-clock second (realtime).
    pub time_scale: f64,
}

impl RunConfig {
    pub fn controller(&self) -> Option<ControllerKind> {
        ControllerKind::from_code(self.controller)
    }

    pub fn clock_mode(&self) -> Option<ClockMode> {
        ClockMode::from_code(self.clock_mode)
    }

    pub fn late_policy(&self) -> Option<LatePolicy> {
        LatePolicy::from_code(self.late_policy)
    }

    /// Whether the run is planar (any value but 0).
    pub fn is_planar(&self) -> bool {
        self.planar != 0
    }

    /// The wall-clock period of a tick in realtime mode (ns).
    pub fn tick_period_ns(&self) -> u64 {
        (self.dt_s / self.time_scale * 1e9).round() as u64
    }
}

/// One robot's setup for a run: the payload of the run-config sample has
/// one per robot, index = id − 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RobotSetup")]
pub struct RobotSetup {
    /// Where the robot starts, when `placed` (else drawn from the seed).
    pub position_km: Vec3,
    pub id: u32,
    /// 1: placed by hand at `position_km`.
    pub placed: u32,
    /// Its injected controller delay.
    pub delay: DelaySpec,
    /// The value the run's task gives it at start (the consensus's initial
    /// value; 0 for a task that gives none).
    pub task_value: f64,
}

/// An injected controller delay as it travels (see `swarm_model::Delay`):
/// fixed + random + a rare spike, in ms, from tick `from_tick` on.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::DelaySpec")]
pub struct DelaySpec {
    pub fixed_ms: f64,
    /// Normal and exponential: the mean.
    pub mean_ms: f64,
    /// Normal: the standard deviation.
    pub std_ms: f64,
    /// Log-normal: the median.
    pub median_ms: f64,
    /// Log-normal: the shape.
    pub sigma: f64,
    pub spike_probability: f64,
    pub spike_ms: f64,
    pub from_tick: u64,
    /// 0 none, 1 normal, 2 log-normal, 3 exponential.
    pub distribution: u32,
    /// 0 sleep, 1 busy.
    pub spend: u32,
}

impl DelaySpec {
    pub fn from_delay(d: &Delay) -> Self {
        let (distribution, mean_ms, std_ms, median_ms, sigma) = match d.random {
            RandomDelay::None => (0, 0.0, 0.0, 0.0, 0.0),
            RandomDelay::Normal { mean_ms, std_ms } => (1, mean_ms, std_ms, 0.0, 0.0),
            RandomDelay::LogNormal { median_ms, sigma } => (2, 0.0, 0.0, median_ms, sigma),
            RandomDelay::Exponential { mean_ms } => (3, mean_ms, 0.0, 0.0, 0.0),
        };
        Self {
            fixed_ms: d.fixed_ms,
            mean_ms,
            std_ms,
            median_ms,
            sigma,
            spike_probability: d.spike_probability,
            spike_ms: d.spike_ms,
            from_tick: d.from_tick,
            distribution,
            spend: match d.spend {
                Spend::Sleep => 0,
                Spend::Busy => 1,
            },
        }
    }

    /// The delay this spec carries; an unknown distribution is no random
    /// part, an unknown way to spend it is sleeping.
    pub fn delay(&self) -> Delay {
        let random = match self.distribution {
            1 => RandomDelay::Normal {
                mean_ms: self.mean_ms,
                std_ms: self.std_ms,
            },
            2 => RandomDelay::LogNormal {
                median_ms: self.median_ms,
                sigma: self.sigma,
            },
            3 => RandomDelay::Exponential {
                mean_ms: self.mean_ms,
            },
            _ => RandomDelay::None,
        };
        Delay {
            fixed_ms: self.fixed_ms,
            random,
            spike_probability: self.spike_probability,
            spike_ms: self.spike_ms,
            from_tick: self.from_tick,
            spend: if self.spend == 1 {
                Spend::Busy
            } else {
                Spend::Sleep
            },
        }
    }
}

/// What a scheduled failure does.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum FailureKind {
    /// Kills the robot `target`.
    Robot = 0,
    /// Kills the live robot whose removal most increases the number of
    /// weak components of the true graph; with `repeat`, one at every tick
    /// from `tick` on where one exists, up to `count` robots.
    CutVertex = 1,
    /// Kills `count` random live robots.
    Random = 2,
    /// Kills the live robot with the most in- plus out-links of the true
    /// graph.
    MaxDegree = 3,
    /// Kills every live robot within `radius_km` of the centre.
    Area = 4,
    /// Jams the sphere of `radius_km` around `center_km` from `tick` up to
    /// `until_tick`: a live robot inside neither detects nor is detected.
    Jam = 5,
}

/// Where an area kill is centred.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum AreaCenter {
    /// At `center_km`.
    Fixed = 0,
    /// On a live robot drawn from the seed at that tick.
    RandomRobot = 1,
}

/// One scheduled failure or jam (the payload of `run/failures`, header
/// [`RunTag`]). The world applies it at the start of `tick`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::FailureSpec")]
pub struct FailureSpec {
    pub tick: u64,
    /// A [`FailureKind`] as u32.
    pub kind: u32,
    /// The robot id, for [`FailureKind::Robot`].
    pub target: u32,
    /// How many, for [`FailureKind::Random`] and a repeated
    /// [`FailureKind::CutVertex`].
    pub count: u32,
    /// 1: a cut-vertex kill that finds none kills a random robot instead.
    pub fallback_random: u32,
    /// 1: a cut-vertex adversary, acting at every tick from `tick` on.
    pub repeat: u32,
    /// An [`AreaCenter`] as u32, for [`FailureKind::Area`].
    pub center: u32,
    /// The first tick a [`FailureKind::Jam`] no longer covers.
    pub until_tick: u64,
    /// The sphere's centre (km), for [`FailureKind::Area`] at
    /// [`AreaCenter::Fixed`] and for [`FailureKind::Jam`].
    pub center_km: Vec3,
    /// The sphere's radius (km), for [`FailureKind::Area`] and
    /// [`FailureKind::Jam`].
    pub radius_km: f64,
}

impl FailureSpec {
    /// A spec of `kind` at `tick` with every other field zero.
    pub fn new(tick: u64, kind: FailureKind) -> Self {
        Self {
            tick,
            kind: kind as u32,
            target: 0,
            count: 0,
            fallback_random: 0,
            repeat: 0,
            center: AreaCenter::Fixed as u32,
            until_tick: 0,
            center_km: [0.0; 3],
            radius_km: 0.0,
        }
    }

    pub fn kind(&self) -> Option<FailureKind> {
        match self.kind {
            0 => Some(FailureKind::Robot),
            1 => Some(FailureKind::CutVertex),
            2 => Some(FailureKind::Random),
            3 => Some(FailureKind::MaxDegree),
            4 => Some(FailureKind::Area),
            5 => Some(FailureKind::Jam),
            _ => None,
        }
    }

    /// The sphere of an area kill or a jam.
    pub fn sphere(&self, center: swarm_model::DVec3) -> swarm_model::area::Sphere {
        swarm_model::area::Sphere {
            center,
            radius_km: self.radius_km,
        }
    }

    /// The jam this spec describes, if it is one.
    pub fn jam(&self) -> Option<swarm_model::area::Jam> {
        (self.kind() == Some(FailureKind::Jam)).then(|| swarm_model::area::Jam {
            from_tick: self.tick,
            until_tick: self.until_tick,
            sphere: self.sphere(swarm_model::DVec3::from_array(self.center_km)),
        })
    }
}

/// Which run a sample belongs to.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RunTag")]
pub struct RunTag {
    pub run: u64,
}

/// orchestrator → radar: robot `robot`'s process died during run `run`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::DeathNotice")]
pub struct DeathNotice {
    pub run: u64,
    pub robot: u32,
    /// 0: its process died; [`DeathNotice::HOST_LOST`]: its host was lost.
    pub cause: u32,
}

impl DeathNotice {
    pub const PROCESS_DIED: u32 = 0;
    pub const HOST_LOST: u32 = 1;
}

//! world-server → radar-emulator and orchestrator: the ground truth of one
//! tick. No robot process ever opens this service.

use iceoryx2::prelude::*;
use swarm_model::{Body, Corrections, DVec3, DeathCause, Lateness};

use crate::Vec3;

/// Where the run stands at this frame's tick (MODEL.md step 0).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum RunStatus {
    /// Sense, control and move follow.
    Running = 0,
    /// All live robots are pairwise closer than δ: success, Tr = tick·dt.
    Rendezvous = 1,
    /// The horizon T was reached without rendezvous: failure.
    Horizon = 2,
    /// Not a run: the processes are being shut down and leave.
    Shutdown = 3,
}

impl RunStatus {
    pub fn from_u32(value: u32) -> Option<Self> {
        match value {
            0 => Some(Self::Running),
            1 => Some(Self::Rendezvous),
            2 => Some(Self::Horizon),
            3 => Some(Self::Shutdown),
            _ => None,
        }
    }

    /// The run ends at this frame (or there is no run).
    pub fn is_final(self) -> bool {
        self != Self::Running
    }
}

/// Header of a frame sample; the payload is one [`BodyState`] per robot,
/// index = id − 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::FrameHeader")]
pub struct FrameHeader {
    /// The run this frame belongs to ([`RunConfig::run`](crate::RunConfig)).
    pub run: u64,
    pub tick: u64,
    /// CLOCK_MONOTONIC when the world published the frame (ns): for latency
    /// figures only, never for results.
    pub published_ns: u64,
    /// When the frame was due (CLOCK_MONOTONIC ns): in realtime, start +
    /// tick·dt/time_scale; in lockstep, the moment it was ready.
    pub scheduled_ns: u64,
    /// Realtime: when the radar must hand the world this tick's commands
    /// (CLOCK_MONOTONIC ns); 0 in lockstep (wait for every live robot).
    pub commands_due_ns: u64,
    /// A [`RunStatus`] as u32.
    pub status: u32,
    pub robots: u32,
    /// Scheduled cut-vertex kills at this tick that found no cut vertex
    /// (and killed nobody).
    pub no_cut_vertex: u32,
    /// 1: the world was not ready before the frame was due (realtime).
    pub overrun: u32,
    /// Commands and frames of the run so far that reached the radar without
    /// waking it (found when its wait ran out).
    pub lost_wakeups: u32,
    /// 1: the world ticks under SCHED_FIFO.
    pub realtime_priority: u32,
}

impl FrameHeader {
    pub fn status(&self) -> Option<RunStatus> {
        RunStatus::from_u32(self.status)
    }
}

/// One robot's true state at the frame's tick, and the world's running count
/// of the commands it had to correct.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::BodyState")]
pub struct BodyState {
    pub position_km: Vec3,
    /// S_i(k): the radar range in force at this tick.
    pub range_km: f64,
    /// 1 alive, 0 destroyed.
    pub alive: u32,
    /// Commands with a non-finite velocity, applied as zero velocity.
    pub nonfinite_commands: u32,
    /// Commands faster than Ms, scaled down to Ms.
    pub overspeed_commands: u32,
    /// Commands with an out-of-range power setting (clamped to [0, S_u]) or
    /// a non-finite one (ignored: the range stays).
    pub invalid_range_commands: u32,
    /// Commands for another tick or run, ignored.
    pub wrong_tick_commands: u32,
    /// Commands beyond one per tick (flooding), ignored.
    pub flood_commands: u32,
    /// Why the robot is dead: a [`DeathCause`] code (0 while alive).
    pub death_cause: u32,
    /// Ticks whose command missed its cutoff (realtime), the late policy
    /// applied instead.
    pub missed_ticks: u32,
    /// Commands that arrived after their tick was applied, ignored.
    pub late_commands: u32,
    /// From detections published to the command received by the radar, of
    /// the command applied at the last step (µs; 0: none).
    pub latency_us: u32,
    /// The same for the late commands the radar received during the last
    /// tick, the largest (µs; 0: none).
    pub late_latency_us: u32,
    /// 1: inside an active jam this tick (it neither detects nor is
    /// detected), 0 otherwise.
    pub jammed: u32,
    /// The velocity the world moved the robot with over the step that led
    /// to this tick (k − 1 → k), after its corrections (NaN → 0, over-speed
    /// scaled, the late policy, the anchor still): u(k) − u(k − 1) − noise
    /// = velocity·dt. Zero at tick 0 and for a robot that did not move.
    pub velocity_km_s: Vec3,
}

impl BodyState {
    /// The frame entry of a robot's true state, its corrected commands,
    /// how punctual they were, the latencies of the last tick and the
    /// velocity it was moved with at the last step.
    pub fn new(
        body: &Body,
        corrections: &Corrections,
        lateness: &Lateness,
        latency: Latency,
        velocity: DVec3,
    ) -> Self {
        Self {
            position_km: body.position.to_array(),
            range_km: body.range_km,
            alive: u32::from(body.is_alive()),
            nonfinite_commands: corrections.nonfinite,
            overspeed_commands: corrections.overspeed,
            invalid_range_commands: corrections.invalid_range,
            wrong_tick_commands: corrections.wrong_tick,
            flood_commands: corrections.flood,
            death_cause: body.death.map_or(0, DeathCause::code),
            missed_ticks: lateness.missed,
            late_commands: lateness.late,
            latency_us: latency.applied_us,
            late_latency_us: latency.late_us,
            jammed: u32::from(body.jammed),
            velocity_km_s: velocity.to_array(),
        }
    }

    pub fn is_alive(&self) -> bool {
        self.alive != 0
    }

    /// The true state this entry carries. A dead entry with an unknown
    /// cause reads as [`DeathCause::Died`].
    pub fn body(&self) -> Body {
        Body {
            position: DVec3::from_array(self.position_km),
            range_km: self.range_km,
            death: (!self.is_alive())
                .then(|| DeathCause::from_code(self.death_cause).unwrap_or(DeathCause::Died)),
            jammed: self.jammed != 0,
        }
    }

    /// The velocity of the step that led to this tick.
    pub fn velocity(&self) -> DVec3 {
        DVec3::from_array(self.velocity_km_s)
    }

    pub fn lateness(&self) -> Lateness {
        Lateness {
            missed: self.missed_ticks,
            late: self.late_commands,
        }
    }

    pub fn latency(&self) -> Latency {
        Latency {
            applied_us: self.latency_us,
            late_us: self.late_latency_us,
        }
    }

    pub fn corrections(&self) -> Corrections {
        Corrections {
            nonfinite: self.nonfinite_commands,
            overspeed: self.overspeed_commands,
            invalid_range: self.invalid_range_commands,
            wrong_tick: self.wrong_tick_commands,
            flood: self.flood_commands,
        }
    }
}

/// The latencies of one robot's commands at one tick (µs; 0: none).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Latency {
    /// Of the command applied.
    pub applied_us: u32,
    /// The largest of the late commands received.
    pub late_us: u32,
}

/// CLOCK_MONOTONIC now, in ns: one clock shared by every process of the
/// machine, so stamps from different processes compare.
pub fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

//! world → orchestrator: what became of a steering request (`run/steered`).

use iceoryx2::prelude::ZeroCopySend;

use crate::Vec3;

/// How the world took a [`crate::Steer`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SteerOutcome {
    Applied = 0,
    /// The robot named is already destroyed.
    RobotDead = 1,
    /// A step asked while the run is not paused.
    NotPaused = 2,
    /// The run has as many failures as it may ([`crate::services::MAX_FAILURES`]).
    TooManyFailures = 3,
    /// No jam of this run was started by that request, or it has ended.
    NoSuchJam = 4,
    /// Step and pace are for lockstep runs.
    NotLockstep = 5,
    /// The request does not parse (an unknown action or kind).
    Malformed = 6,
}

impl SteerOutcome {
    pub fn from_u32(value: u32) -> Option<Self> {
        Some(match value {
            0 => Self::Applied,
            1 => Self::RobotDead,
            2 => Self::NotPaused,
            3 => Self::TooManyFailures,
            4 => Self::NoSuchJam,
            5 => Self::NotLockstep,
            6 => Self::Malformed,
            _ => return None,
        })
    }
}

/// The answer to one steering request (`run/steered`, header `()`).
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Steered")]
pub struct Steered {
    pub run: u64,
    /// The request's `seq`.
    pub seq: u64,
    /// The tick it took effect at (a step: the tick the world holds at
    /// again).
    pub tick: u64,
    /// CLOCK_MONOTONIC when the world applied it (ns).
    pub at_ns: u64,
    /// A [`SteerOutcome`] as u32.
    pub outcome: u32,
    /// A kill: the robots destroyed at this tick, and the first of them
    /// ([`Steered::NOT_YET`] while the run is held).
    pub destroyed: u32,
    pub first_destroyed: u32,
    pub _reserved: u32,
    /// An area kill: the centre it was applied at (km).
    pub center_km: Vec3,
}

impl Steered {
    /// `destroyed` of a kill asked while the run is held: known only once
    /// it goes on.
    pub const NOT_YET: u32 = u32::MAX;

    pub fn outcome(&self) -> Option<SteerOutcome> {
        SteerOutcome::from_u32(self.outcome)
    }
}

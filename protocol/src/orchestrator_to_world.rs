//! orchestrator → world: steering a running run (`run/steer`). The world
//! applies each request at its next tick boundary and answers it on
//! `run/steered` ([`crate::Steered`]).

use iceoryx2::prelude::ZeroCopySend;

use crate::Vec3;

/// What a [`Steer`] asks.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SteerAction {
    /// Hold before the next tick.
    Pause = 1,
    /// Go on (realtime: the schedule shifted by the pause).
    Resume = 2,
    /// While paused: run `count` ticks and hold again (lockstep).
    Step = 3,
    /// A kill or the start of a jam: a [`crate::FailureKind`] in `kind`.
    Fail = 4,
    /// End the jam started by request `jam_seq`.
    EndJam = 5,
    /// Lockstep: at most `rate_hz` ticks a second (0: as fast as it goes).
    Pace = 6,
    /// End the run at this tick (as if its horizon were here).
    Stop = 7,
}

impl SteerAction {
    pub fn from_u32(value: u32) -> Option<Self> {
        Some(match value {
            1 => Self::Pause,
            2 => Self::Resume,
            3 => Self::Step,
            4 => Self::Fail,
            5 => Self::EndJam,
            6 => Self::Pace,
            7 => Self::Stop,
            _ => return None,
        })
    }
}

/// `Steer::center` for an area kill around the robot `target` (where it is
/// at the tick the kill takes effect); 0 and 1 are [`crate::AreaCenter`]'s.
pub const CENTER_ON_TARGET: u32 = 2;

/// One steering request (`run/steer`, header `()`), flat so that every
/// binding reads it alike.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Steer")]
pub struct Steer {
    pub run: u64,
    /// 1, 2, … within the run; the answer carries it back.
    pub seq: u64,
    /// A [`SteerAction`] as u32.
    pub action: u32,
    /// Step: ticks to run; a random kill: robots.
    pub count: u32,
    /// Pace: ticks per second (0: unpaced).
    pub rate_hz: f64,
    /// Fail: a [`crate::FailureKind`] as u32.
    pub kind: u32,
    /// Fail: the robot killed, or the robot an area is centred on.
    pub target: u32,
    /// Fail of an area: an [`crate::AreaCenter`] as u32, or
    /// [`CENTER_ON_TARGET`].
    pub center: u32,
    pub _reserved: u32,
    /// EndJam: the `seq` of the request that started the jam.
    pub jam_seq: u64,
    /// An area's or a jam's centre (km).
    pub center_km: Vec3,
    /// An area's or a jam's radius (km).
    pub radius_km: f64,
}

impl Steer {
    pub fn action(&self) -> Option<SteerAction> {
        SteerAction::from_u32(self.action)
    }
}

//! radar-emulator → robot-agent: a robot's own detections, which double as
//! its tick signal.

use iceoryx2::prelude::*;

use crate::Vec3;

/// What the robot is asked to do with this sample.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum SenseControl {
    /// Detections of tick `tick`: decide and answer with a [`Command`](crate::Command).
    Sense = 0,
    /// The processes are shutting down: leave cleanly.
    Stop = 1,
}

/// Header of a detection sample; the payload is a slice of [`Detection`].
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::DetectionHeader")]
pub struct DetectionHeader {
    pub run: u64,
    pub tick: u64,
    /// S_i(k), the range the radar sensed with (after clamping to [0, S_u]).
    pub range_km: f64,
    /// A [`SenseControl`] as u32 (plain data: an enum's invalid bit pattern
    /// must never be readable from shared memory).
    pub control: u32,
    pub _reserved: u32,
}

impl SenseControl {
    pub const ALL: [SenseControl; 2] = [Self::Sense, Self::Stop];

    /// Its name in `swarm protocol --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Sense => "sense",
            Self::Stop => "stop",
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }
}

impl DetectionHeader {
    pub fn control(&self) -> Option<SenseControl> {
        SenseControl::ALL
            .into_iter()
            .find(|c| c.code() == self.control)
    }
}

/// One detected robot: a noisy relative position R_ji = u_j − u_i + n_R.
/// Deliberately carries no id: the radar cannot identify robots.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Detection")]
pub struct Detection {
    pub relative_km: Vec3,
}

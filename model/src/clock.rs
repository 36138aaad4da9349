//! How a run's time advances, and what the world does for a robot whose
//! command missed its tick.

use serde::{Deserialize, Serialize};

/// Serialized "lockstep", "realtime".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ClockMode {
    /// Every process advances one tick together: time waits for every
    /// live robot (or its deadline).
    #[default]
    Lockstep,
    /// The world ticks on the wall clock, tick k at start + k·dt/time_scale;
    /// a command that misses its tick is late.
    Realtime,
}

/// What the world applies for a robot whose command missed its tick.
/// Serialized "zero", "hold".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LatePolicy {
    /// v = 0, the radar range kept.
    #[default]
    Zero,
    /// The robot's last applied command again.
    Hold,
}

impl ClockMode {
    pub const ALL: [ClockMode; 2] = [Self::Lockstep, Self::Realtime];

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Lockstep => "lockstep",
            Self::Realtime => "realtime",
        }
    }

    /// The code a run config carries.
    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|m| m.code() == code)
    }
}

impl LatePolicy {
    pub const ALL: [LatePolicy; 2] = [Self::Zero, Self::Hold];

    pub fn as_str(self) -> &'static str {
        match self {
            Self::Zero => "zero",
            Self::Hold => "hold",
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }

    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.code() == code)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn codes_round_trip() {
        for m in ClockMode::ALL {
            assert_eq!(ClockMode::from_code(m.code()), Some(m));
        }
        for p in LatePolicy::ALL {
            assert_eq!(LatePolicy::from_code(p.code()), Some(p));
        }
        assert_eq!(ClockMode::from_code(7), None);
    }
}

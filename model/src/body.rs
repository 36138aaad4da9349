//! A robot's true state, and the counts of its commands the world had to
//! correct.

use glam::DVec3;
use serde::{Deserialize, Serialize};

/// Why a robot was destroyed. Codes 1..=5 travel in shared memory (0 there
/// means alive); never renumber them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
#[repr(u32)]
pub enum DeathCause {
    /// A scheduled kill of this robot by id.
    Scheduled = 1,
    /// A scheduled kill of the cut vertex of the true graph.
    CutVertex = 2,
    /// A scheduled kill of a random robot.
    Random = 3,
    /// Its process died without being told to (crash, exit, a kill from
    /// outside).
    Died = 4,
    /// It did not answer within the tick's deadline.
    TimedOut = 5,
    /// A scheduled kill of the live robot with the most links.
    MaxDegree = 6,
    /// Inside the sphere of a scheduled area kill.
    Area = 7,
    /// The host it ran on was lost (its `swarm host` ended, its machine or
    /// its network went).
    HostLost = 8,
}

impl DeathCause {
    pub const ALL: [DeathCause; 8] = [
        Self::Scheduled,
        Self::CutVertex,
        Self::Random,
        Self::Died,
        Self::TimedOut,
        Self::MaxDegree,
        Self::Area,
        Self::HostLost,
    ];

    /// The cause a wire code names; 0 (alive) and unknown codes name none.
    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|c| *c as u32 == code)
    }

    pub fn code(self) -> u32 {
        self as u32
    }

    /// The name used in summaries and recordings.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Scheduled => "scheduled",
            Self::CutVertex => "cut-vertex",
            Self::Random => "random",
            Self::Died => "died",
            Self::TimedOut => "timeout",
            Self::MaxDegree => "max-degree",
            Self::Area => "area",
            Self::HostLost => "host-lost",
        }
    }

    /// Deaths the world decided, which the orchestrator must carry out by
    /// killing the robot's process (a robot that `Died` is already gone,
    /// one whose host was lost is out of reach).
    pub fn needs_kill(self) -> bool {
        !matches!(self, Self::Died | Self::HostLost)
    }
}

/// One robot's true state at a tick.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    pub position: DVec3,
    /// S_i(k): the radar range in force at this tick.
    pub range_km: f64,
    /// `None` while the robot lives.
    pub death: Option<DeathCause>,
    /// Inside an active jam ([`crate::jam`]): it neither detects nor is
    /// detected, though its radar still spends energy.
    pub jammed: bool,
}

impl Body {
    /// A live robot at `position` with range `range_km`.
    pub fn new(position: DVec3, range_km: f64) -> Self {
        Self {
            position,
            range_km,
            death: None,
            jammed: false,
        }
    }

    pub fn is_alive(&self) -> bool {
        self.death.is_none()
    }

    /// Destroys the robot (a destroyed robot stays destroyed, with its
    /// first cause).
    pub fn destroy(&mut self, cause: DeathCause) {
        self.death.get_or_insert(cause);
    }
}

/// What the world had to correct in one robot's commands, counted over a
/// run.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Corrections {
    /// Non-finite velocity, applied as zero.
    pub nonfinite: u32,
    /// Faster than Ms, scaled down to Ms.
    pub overspeed: u32,
    /// Out-of-range power setting, clamped; non-finite, ignored.
    pub invalid_range: u32,
    /// For another tick or run, ignored.
    pub wrong_tick: u32,
    /// Commands beyond one per tick (flooding), ignored.
    pub flood: u32,
}

impl Corrections {
    pub fn add(&mut self, other: Self) {
        self.nonfinite += other.nonfinite;
        self.overspeed += other.overspeed;
        self.invalid_range += other.invalid_range;
        self.wrong_tick += other.wrong_tick;
        self.flood += other.flood;
    }

    pub fn is_zero(&self) -> bool {
        *self == Self::default()
    }
}

/// How punctual one robot's commands were, counted over a run (realtime
/// mode; in lockstep nothing is ever late).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct Lateness {
    /// Ticks whose command was not in by the tick's cutoff: the late
    /// policy was applied.
    pub missed: u32,
    /// Commands that arrived after their tick had been applied, discarded.
    pub late: u32,
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn death_codes_round_trip_and_zero_is_no_death() {
        for cause in DeathCause::ALL {
            assert_eq!(DeathCause::from_code(cause.code()), Some(cause));
        }
        assert_eq!(DeathCause::from_code(0), None);
        assert_eq!(DeathCause::from_code(9), None);
        assert!(!DeathCause::Died.needs_kill());
        assert!(DeathCause::TimedOut.needs_kill());
        assert!(!DeathCause::HostLost.needs_kill());
    }

    #[test]
    fn the_first_cause_of_death_stays() {
        let mut b = Body::new(DVec3::ZERO, 5.0);
        assert!(b.is_alive());
        b.destroy(DeathCause::Random);
        b.destroy(DeathCause::Died);
        assert_eq!(b.death, Some(DeathCause::Random));
        assert!(!b.is_alive());
    }

    #[test]
    fn corrections_add_up() {
        let mut a = Corrections {
            nonfinite: 1,
            flood: 2,
            ..Corrections::default()
        };
        assert!(!a.is_zero() && Corrections::default().is_zero());
        a.add(a);
        assert_eq!((a.nonfinite, a.flood, a.overspeed), (2, 4, 0));
    }
}

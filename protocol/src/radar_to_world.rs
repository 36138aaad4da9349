//! radar-emulator → world-server: the commands of one tick, gathered.
//!
//! The radar is busy fanning detections out while the robots answer, so it
//! gathers their commands and wakes the world once per tick (TICK-FLOOR.md).

use iceoryx2::prelude::*;

use crate::Vec3;

/// Header of a gathered-commands sample; the payload is one
/// [`ForwardedCommand`] per robot, index = id − 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::TickHeader")]
pub struct TickHeader {
    pub run: u64,
    pub tick: u64,
    /// Commands and frames of the run so far that reached the radar without
    /// waking it (found when its wait ran out).
    pub lost_wakeups: u32,
    pub _reserved: u32,
}

/// Whether the radar got a command for this tick from the robot.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum CommandStatus {
    Received = 0,
    /// No command for this tick (the robot is already dead).
    Missing = 1,
    /// The robot's process died (the orchestrator said so): destroy it.
    Died = 2,
    /// The robot did not answer within `robot_timeout_ms`: destroy it (the
    /// orchestrator then kills its process).
    TimedOut = 3,
    /// Realtime: no command by the tick's cutoff; the world applies the
    /// late policy.
    Late = 4,
    /// The robot's host was lost (the orchestrator said so): destroy it.
    HostLost = 5,
}

impl CommandStatus {
    pub const ALL: [CommandStatus; 6] = [
        Self::Received,
        Self::Missing,
        Self::Died,
        Self::TimedOut,
        Self::Late,
        Self::HostLost,
    ];

    /// Its name in `swarm protocol --json`.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::Received => "received",
            Self::Missing => "missing",
            Self::Died => "died",
            Self::TimedOut => "timed_out",
            Self::Late => "late",
            Self::HostLost => "host_lost",
        }
    }

    pub fn code(self) -> u32 {
        self as u32
    }
}

/// A robot's command as the radar received it: unvalidated; the world
/// enforces the speed bound and rejects non-finite values.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::ForwardedCommand")]
pub struct ForwardedCommand {
    pub velocity_km_s: Vec3,
    pub next_range_km: f64,
    /// A [`CommandStatus`] as u32.
    pub status: u32,
    /// Commands for another run or tick the radar ignored this tick.
    pub wrong_tick: u32,
    /// Commands for this tick beyond the first (a flooding robot).
    pub extra: u32,
    /// Commands for an earlier tick, which that tick missed, received now
    /// (late), ignored.
    pub late: u32,
    /// From detections published to this command received (µs; 0: none).
    pub latency_us: u32,
    /// The largest latency of the late ones (µs; 0: none).
    pub late_latency_us: u32,
}

impl ForwardedCommand {
    pub const MISSING: Self = Self::without_command(CommandStatus::Missing);

    /// No command, for the given reason.
    pub const fn without_command(status: CommandStatus) -> Self {
        Self {
            velocity_km_s: [0.0; 3],
            next_range_km: f64::NAN,
            status: status as u32,
            wrong_tick: 0,
            extra: 0,
            late: 0,
            latency_us: 0,
            late_latency_us: 0,
        }
    }

    pub fn received(velocity_km_s: Vec3, next_range_km: f64) -> Self {
        Self {
            velocity_km_s,
            next_range_km,
            ..Self::without_command(CommandStatus::Received)
        }
    }

    pub fn is_received(&self) -> bool {
        self.status == CommandStatus::Received as u32
    }

    pub fn status(&self) -> Option<CommandStatus> {
        CommandStatus::ALL
            .into_iter()
            .find(|s| s.code() == self.status)
    }
}

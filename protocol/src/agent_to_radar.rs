//! robot-agent → radar-emulator (then forwarded to the world server).

use iceoryx2::prelude::*;

use crate::Vec3;

/// A robot's decision for tick `tick`: the velocity it wants for this step and
/// the radar power (range) it wants for the next one. MODEL.md decides
/// S_i(k+1) in the same step as v_i(k), so both travel in one message and a
/// robot is woken once per tick.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Command")]
pub struct Command {
    pub run: u64,
    pub tick: u64,
    pub velocity_km_s: Vec3,
    pub next_range_km: f64,
}

/// Header of a robot's outgoing radio message (`robot/{id}/radio`, only in
/// a run with `[radio]`); the payload is the message's bytes, at most the
/// run's `radio.max_bytes`. It names no sender: the medium stamps the
/// sender with the service's robot, so no robot can speak for another.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RadioHeader")]
pub struct RadioHeader {
    pub run: u64,
    /// The tick it is sent at: the tick of the command it goes with.
    pub tick: u64,
}

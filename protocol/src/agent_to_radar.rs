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

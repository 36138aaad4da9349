//! radar-emulator → orchestrator: what the radio medium did at a tick, per
//! robot (`radar/radio`, only in a run with `[radio]`).

use iceoryx2::prelude::*;

/// Header of a radio tally; the payload is one [`RadioTally`] per robot,
/// index = id − 1.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RadioTallyHeader")]
pub struct RadioTallyHeader {
    pub run: u64,
    pub tick: u64,
}

/// One robot's radio at one tick.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RadioTally")]
pub struct RadioTally {
    /// Messages it sent (0 or 1).
    pub sent: u32,
    /// Messages it heard (in its inbox of this tick).
    pub heard: u32,
    /// Messages to it over a link that could carry them, lost to the loss
    /// draws (Bernoulli, path loss).
    pub lost: u32,
    /// Messages it tried to send that the medium refused: longer than
    /// `radio.max_bytes`, or beyond one a tick.
    pub refused: u32,
    /// Realtime: messages of it that came after their tick's cutoff, sent
    /// one tick later.
    pub late: u32,
    pub _reserved: u32,
}

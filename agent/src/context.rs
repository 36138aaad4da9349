//! What a controller may know besides its detections and its range.

use swarm_protocol::{RobotId, RobotSetup, RunConfig};

use crate::params::Params;

/// A robot's view of where it is: who it is, the tick, the run's settings,
/// its own setup and its `[[agent]]`'s parameters. The agent's loop keeps
/// one for the process's life and updates it each tick and each run; more
/// may be added (it is `non_exhaustive`), so build one with [`Context::new`].
#[derive(Debug, Clone)]
#[non_exhaustive]
pub struct Context {
    /// This robot's id, 1..=N.
    pub id: RobotId,
    /// N, the run's robot count.
    pub robots: u32,
    /// The tick being decided, from 0 in each run.
    pub tick: u64,
    /// The run's settings (`dt_s`, `max_speed_km_s`, `max_range_km`,
    /// `n_min`, its number `run`, ...): PROTOCOL.md's `RunConfig`.
    pub config: RunConfig,
    /// This robot's setup in the run (its placement, its injected delay).
    pub setup: RobotSetup,
    /// The `[[agent]]`'s `params`, the same for every run of the process.
    pub params: Params,
}

impl Context {
    /// Robot `id` of `robots`, with `params`, before any run.
    pub fn new(id: RobotId, robots: u32, params: Params) -> Self {
        Self {
            id,
            robots,
            tick: 0,
            config: RunConfig::default(),
            setup: RobotSetup::default(),
            params,
        }
    }

    /// Whether this robot is the run's anchor (`[dynamics] anchor`): it
    /// keeps still, and the loop answers for it without asking the
    /// controller.
    pub fn is_anchor(&self) -> bool {
        self.id == self.config.anchor
    }
}

//! What a controller may know besides its detections and its range.

use swarm_protocol::{AgentLog, RobotId, RobotSetup, RunConfig};

use crate::params::Params;
use crate::radio::{Message, Radio, SendError};

/// A robot's view of where it is: who it is, the tick, the run's settings,
/// its own setup and its `[[agent]]`'s parameters. The agent's loop keeps
/// one for the process's life and updates it each tick and each run; more
/// may be added (it is `non_exhaustive`), so build one with [`Context::new`].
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
    /// The messages this robot heard this tick, in the order (tick sent,
    /// sender); empty in a run without `[radio]`.
    pub inbox: Vec<Message>,
    pub(crate) radio: Radio,
    /// What [`Context::log`] collected this tick, sent by the loop with
    /// the tick's command.
    pub(crate) values: AgentLog,
}

impl std::fmt::Debug for Context {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Context")
            .field("id", &self.id)
            .field("robots", &self.robots)
            .field("tick", &self.tick)
            .field("config", &self.config)
            .field("setup", &self.setup)
            .field("params", &self.params)
            .field("inbox", &self.inbox)
            .finish_non_exhaustive()
    }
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
            inbox: Vec::new(),
            radio: Radio::default(),
            values: AgentLog::new(),
        }
    }

    /// Broadcasts `payload` over the run's radio with this tick's command:
    /// every live robot in range hears it at the next tick (MODEL.md "The
    /// radio"), if the loss draws let it through. One message a tick, of
    /// at most `radio.max_bytes`; a run without `[radio]` refuses it.
    pub fn send(&mut self, payload: &[u8]) -> Result<(), SendError> {
        self.radio.send(payload)
    }

    /// `[radio] max_bytes`, or None in a run without a radio.
    pub fn radio_max_bytes(&self) -> Option<usize> {
        self.radio.keys.as_ref().map(|k| k.max_bytes)
    }

    /// Logs `value` under `name` for this tick: it reaches the run's
    /// `agent_values.csv`, the recording's `/agents/ID/values` and, when
    /// kept, a campaign's `agent-values/` (README "Your controller's own
    /// values"). Logging a name again in the same tick replaces its value.
    /// The orchestrator keeps finite values under names of 1 to 32 bytes,
    /// up to 16 names a robot per run, and counts what it drops; nothing
    /// here fails. A robot that never logs sends nothing.
    pub fn log(&mut self, name: &str, value: f64) {
        self.values.log(name, value);
    }

    /// Whether this robot is the run's anchor (`[dynamics] anchor`): it
    /// keeps still, and the loop answers for it without asking the
    /// controller.
    pub fn is_anchor(&self) -> bool {
        self.id == self.config.anchor
    }
}

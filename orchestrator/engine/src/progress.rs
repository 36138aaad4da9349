//! What a run tells its caller while it starts, for a caller that shows it
//! (the engine prints nothing itself). Its ticks reach the caller through
//! the run's `TickSink`s.

use std::fmt;

/// How far a run's start-up has got: of its `processes` (the world, the
/// radar and N robots), `started` have been spawned and `ready` have said
/// they are ready.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Startup {
    pub processes: u32,
    pub started: u32,
    pub ready: u32,
}

/// Told each step of a run's start-up.
pub trait StartupProgress: Send + Sync {
    fn starting(&self, now: Startup);
}

impl fmt::Debug for dyn StartupProgress {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("StartupProgress")
    }
}

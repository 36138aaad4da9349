//! What a run hands its outputs at every tick, as frames arrive: the
//! trajectory and connectivity files and a recording are written while the
//! run goes, so a run's memory does not grow with its length.

use swarm_model::Body;

use crate::{ConnectivityRow, DeathEvent, ResultsError, Summary, TimingRow};

/// One tick of a run, as the outputs see it.
#[derive(Debug, Clone, Copy)]
pub struct Tick<'a> {
    pub tick: u64,
    /// When the world published this tick's frame (CLOCK_MONOTONIC ns):
    /// for latency figures only, never for results.
    pub published_ns: u64,
    /// Every robot's true state (index = id − 1).
    pub bodies: &'a [Body],
    /// The true graph: each robot's out-neighbours by index.
    pub adjacency: &'a [Vec<usize>],
    pub connectivity: ConnectivityRow,
    /// The robots destroyed at this tick.
    pub deaths: &'a [DeathEvent],
    /// How the tick kept time.
    pub timing: TimingRow,
    /// The robots (ids) whose command missed the last tick's cutoff.
    pub missed: &'a [u32],
    /// What steering did at this tick.
    pub interventions: &'a [crate::Intervention],
}

/// An output written tick by tick and finished with the run's summary.
pub trait TickSink {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError>;

    /// The run completed: write what depends on its summary and put the
    /// output in place. A sink dropped without `finish` leaves nothing.
    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError>;
}

//! What a run hands its outputs at every tick, as frames arrive: the
//! trajectory and connectivity files and a recording are written while the
//! run goes, so a run's memory does not grow with its length.

use swarm_model::Body;

use crate::{
    AgentValueRow, ConnectivityRow, DeathEvent, ResultsError, Summary, TimingRow, VelocityRow,
};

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
    /// The velocities of the step into this tick (k − 1 → k), as
    /// `velocity.csv`'s rows of tick k − 1 (none at tick 0): a step is
    /// known once the frame after it has come.
    pub velocities: &'a [VelocityRow],
    /// The agents' values this frame completed (those of tick k − 1, which
    /// the robots sent before their commands), in the file's order.
    pub agent_values: &'a [AgentValueRow],
    /// The task's metrics at this tick, in the order the task names them
    /// (`Task::metric_names`).
    pub task_metrics: &'a [f64],
    /// The radio's rows this frame completed (`[radio]` only): tick k − 1's,
    /// whose messages the radar counted before the world stepped, and at
    /// the final tick that tick's too.
    pub radio: &'a [crate::RadioRow],
    /// This tick's radio graph, each robot's out-neighbours by index (the
    /// links that could carry a message), in a run with `[radio]`.
    pub radio_links: Option<&'a [Vec<usize>]>,
}

/// An output written tick by tick and finished with the run's summary.
pub trait TickSink {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError>;

    /// The run completed: write what depends on its summary and put the
    /// output in place. A sink dropped without `finish` leaves nothing.
    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError>;
}

//! The engine of `swarm`: a scenario ([`scenario`]) becomes a run of real
//! processes ([`pool`]): a fresh iceoryx2 domain, the world, the radar and
//! N robots spawned and supervised ([`supervisor`]), the frames scored as
//! they arrive ([`score`]) and handed to the run's outputs, and everything
//! removed afterwards.
//!
//! What it writes is `swarm-results`' schema; it knows nothing of plots,
//! recordings or campaigns, which are built on it.

pub mod agent_values;
pub mod connectivity;
pub mod console;
pub mod domains;
pub mod limits;
pub mod pool;
pub mod procs;
pub mod progress;
pub mod radio;
pub mod remote;
pub mod scenario;
pub mod score;
pub mod score_command;
pub mod shm_fault;
pub mod signals;
pub mod steering;
pub mod supervisor;
pub mod timing;
pub mod velocities;
pub mod wire;

pub mod agent_program;
mod frame;
mod logs;
mod readiness;
mod role;

pub use frame::Frame;
pub use pool::{Pool, RunError, RunOptions, RunOutcome, run};
pub use progress::{Startup, StartupProgress};
pub use scenario::{Scenario, ScenarioError};

//! What every process of a swarm run agrees on: the plain-data payloads that
//! travel through iceoryx2 shared memory, the names and sizes of the services
//! that carry them, and the per-run domain. What the payloads mean (a
//! robot's true state, a controller kind, a cause of death) is the model's:
//! `swarm-model`.
//!
//! Payload modules are split by direction of flow, one file per
//! sender → receiver pair, so that a reader sees at a glance who writes what.

pub mod agent_to_orchestrator;
pub mod agent_to_radar;
pub mod describe;
pub mod domain;
pub mod iceoryx_log;
pub mod orchestrator_to_all;
pub mod orchestrator_to_world;
pub mod process_args;
pub mod radar_to_agent;
pub mod radar_to_orchestrator;
pub mod radar_to_world;
pub mod radio_env;
pub mod services;
pub mod task_env;
pub mod wait;
pub mod world_to_all;
pub mod world_to_orchestrator;

pub use agent_to_orchestrator::{AgentLog, AgentValue, AgentValuesHeader, BadName};
pub use agent_to_radar::{Command, RadioHeader};
pub use domain::{Domain, DomainError};
pub use orchestrator_to_all::{
    AreaCenter, DeathNotice, DelaySpec, FailureKind, FailureSpec, RobotSetup, RunConfig, RunTag,
};
pub use orchestrator_to_world::{CENTER_ON_TARGET, Steer, SteerAction};
pub use process_args::ProcessArgs;
pub use radar_to_agent::{
    Detection, DetectionHeader, InboxHeader, MessageHeader, SenseControl, inbox,
};
pub use radar_to_orchestrator::{RadioTally, RadioTallyHeader};
pub use radar_to_world::{CommandStatus, ForwardedCommand, TickHeader};
pub use radio_env::{RADIO_VARIABLE, RadioEnvError, radio_from_env};
pub use services::{ServiceError, Services};
pub use task_env::{TASK_VARIABLE, TaskEnvError, task_from_env};
pub use world_to_all::{BodyState, FrameHeader, Latency, RunStatus};
pub use world_to_orchestrator::{SteerOutcome, Steered};

/// Bumped whenever a payload's layout or meaning changes. Every service is
/// created with this version as an attribute and opened only by processes
/// that require the same one, so mismatched binaries fail at connect time
/// instead of misreading shared memory.
pub const PROTOCOL_VERSION: u32 = 7;

/// A 3D vector as it travels in shared memory (km or km/s).
pub type Vec3 = [f64; 3];

pub use swarm_model::RobotId;

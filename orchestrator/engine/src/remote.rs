//! Where a robot runs: on this machine, or on a named host reached through
//! a transport. The pool knows hosts only through these traits; a transport
//! (the `swarm-hosts` crate's Zenoh one) implements them, and the binary
//! hands it to the pool in [`crate::RunOptions::transport`].
//!
//! A remote robot talks to a domain on its own host exactly as a local one
//! talks to the run's: the transport's bridge stands in for it here (it
//! takes its detections and publishes its commands, and says it is ready),
//! so the world, the radar and the scoring never know where it runs.

/// The environment variable that holds the token a run's home and its
/// hosts share: the orchestrator's and `swarm host`'s alone, never given to
/// a process they start.
pub const HOST_TOKEN_ENV: &str = "SWARM_HOST_TOKEN";

use std::sync::Arc;

use swarm_protocol::Domain;

use crate::scenario::{Agent, Host};

/// Where robot `id` runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Place<'a> {
    Here,
    On(&'a Host),
}

/// Where robot `id` of `hosts`' run runs.
pub fn place_of(hosts: &[Host], id: u32) -> Place<'_> {
    hosts
        .iter()
        .find(|h| h.runs(id))
        .map_or(Place::Here, Place::On)
}

/// What a transport is asked to set up: the run's N, its hosts and the
/// `[[agent]]` programs of their robots.
#[derive(Debug, Clone)]
pub struct RemotePlan {
    pub robots: u32,
    pub hosts: Vec<Host>,
    /// The run's `[[agent]]`s (a host runs those of its robots).
    pub agents: Vec<Agent>,
    /// The run's iceoryx2 log level, for the hosts' processes too.
    pub iceoryx_log: String,
    /// A lockstep run: a host may pin a small one's robots to one core
    /// where it measured that faster.
    pub lockstep: bool,
    /// The run's task, `SWARM_TASK` for the hosts' robots too.
    pub task: String,
    /// `[radio]` as the robots get it, `SWARM_RADIO`'s JSON object.
    pub radio: Option<String>,
}

/// Reaches hosts. Shared by every pool of a campaign.
pub trait Transport: Send + Sync + std::fmt::Debug {
    /// Reaches every host of `plan` and has each check that it can serve
    /// (the token, the protocol version, the programs it may run), starting
    /// nothing: a host that cannot serve is refused here, before anything
    /// starts anywhere.
    fn connect(&self, plan: &RemotePlan) -> Result<Box<dyn RemoteHosts>, HostError>;
}

/// One run's hosts, connected.
pub trait RemoteHosts: Send {
    /// Opens the bridges in `domain` (whose services exist) and has every
    /// host start its robots. They say they are ready on `run/ready`, as
    /// local robots do.
    fn start(&mut self, domain: &Domain) -> Result<(), HostError>;
    /// What happened on the hosts since the last call.
    fn poll(&mut self) -> Vec<HostEvent>;
    /// Kills robot `id`'s process on its host (the world destroyed it).
    fn kill(&mut self, id: u32);
    /// Ends the run on every host still there: its robots, its domain.
    fn close(&mut self);
}

/// Something that happened to a remote robot or host.
#[derive(Debug, Clone, PartialEq)]
pub enum HostEvent {
    /// A robot's process ended on its host.
    RobotEnded {
        id: u32,
        host: String,
        /// How, in words ("exit status 1", "killed by signal 9").
        status: String,
        /// Ended by SIGKILL (someone killed it, as a local SIGKILL is read).
        killed: bool,
        output: String,
    },
    /// A host stopped answering (its `swarm host` ended, its machine or its
    /// network went): its robots are lost.
    HostLost {
        host: String,
        robots: Vec<u32>,
        why: String,
    },
}

/// Why a host could not serve a run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("host {host:?} ({address}): {reason}")]
pub struct HostError {
    pub host: String,
    pub address: String,
    pub reason: String,
}

/// A transport to share.
pub type SharedTransport = Arc<dyn Transport>;

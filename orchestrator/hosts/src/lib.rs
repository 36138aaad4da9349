//! Robots on other hosts. [`daemon`] is `swarm host`, which lends a
//! machine's robots to runs ([`host_run`] serves one); [`home`] is the
//! run's side, the engine's [`Transport`](swarm_engine::remote::Transport)
//! over Zenoh. Both speak [`wire`]'s messages on [`session`]'s keys, and
//! admit each other by [`token`].

pub mod daemon;
pub mod faults;
pub mod home;
pub mod host_run;
pub mod session;
pub mod token;
pub mod wire;

pub use daemon::{DaemonError, HostOptions, serve};
pub use home::ZenohTransport;

//! Monte-Carlo campaigns: a grid of scenario settings ([`config`]),
//! checked and its folder made ready before anything starts ([`prepare`]),
//! J seeded runs per cell on K jobs that reuse their processes
//! ([`runner`]), each finished run recorded durably before it is counted,
//! resume after a crash ([`folder`], [`resume`]), tables with confidence
//! intervals ([`table`], [`stats`]), and campaigns cut into shards to run
//! on many machines ([`shard`]) and joined again ([`merge`]). It prints
//! nothing: the binary prints what it returns.

pub mod config;
pub mod differences;
mod error;
pub mod folder;
mod jobs;
pub mod merge;
pub mod metrics;
mod outputs;
pub mod prepare;
mod records_log;
pub mod resume;
pub mod runner;
pub mod shard;
pub mod stats;
pub mod table;
mod tables;

pub use config::{Campaign, CampaignError as ConfigError};
pub use error::CampaignError;
pub use merge::{MergeError, MergeOptions, Merged, merge};
pub use prepare::{Prepared, prepare};
pub use runner::{CampaignOptions, Finished, Recorder, Throughput, run};
pub use shard::Shard;

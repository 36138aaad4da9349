//! Monte-Carlo campaigns: a grid of scenario settings ([`config`]), J
//! seeded runs per cell on K jobs that reuse their processes
//! ([`runner`]), each finished run recorded durably before it is counted,
//! resume after a crash ([`folder`]), tables with confidence intervals
//! ([`table`], [`stats`]), and campaigns cut into shards to run on many
//! machines ([`shard`]) and joined again ([`merge`]).

pub mod config;
pub mod folder;
pub mod merge;
mod outputs;
pub mod resume;
pub mod runner;
pub mod shard;
pub mod stats;
pub mod table;

pub use config::{Campaign, CampaignError as ConfigError};
pub use merge::{MergeError, MergeOptions, Merged, merge};
pub use runner::{CampaignError, CampaignOptions, Finished, Recorder, run};
pub use shard::Shard;

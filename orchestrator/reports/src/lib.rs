//! Reports of runs and campaigns, built on their result files alone (the
//! `swarm-results` schema), never on the processes that made them:
//! figures ([`plot`]) and MCAP recordings for Foxglove and replay
//! ([`recording`]).

pub mod live;
pub mod plot;
pub mod recording;

//! The swarm orchestrator: scenarios, supervision, runs and scoring.
//!
//! `swarm run` is [`run::run`] over a [`scenario::Scenario`]; the processes
//! it starts are this same binary under another name (see `main.rs`).

pub mod bench;
pub mod campaign;
pub mod cli;
pub mod connectivity;
pub mod exit_codes;
pub mod failures;
pub mod output;
pub mod plot;
pub mod procs;
pub mod recording;
pub mod run;
pub mod scenario;
pub mod score;
pub mod supervisor;

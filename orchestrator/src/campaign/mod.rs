//! Monte-Carlo campaigns: a grid of scenario settings, J seeded runs per
//! cell, tables with confidence intervals.

pub mod config;
pub mod record;
pub mod runner;
pub mod stats;
pub mod table;

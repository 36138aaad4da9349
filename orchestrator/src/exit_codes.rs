//! The exit codes of `swarm`: a contract, documented in README.md.

/// The run completed (whether or not the robots met is in the result).
pub const OK: u8 = 0;
/// Unexpected internal failure (a bug): nothing is promised about outputs.
pub const INTERNAL: u8 = 1;
/// Bad input: nothing was started.
pub const BAD_INPUT: u8 = 2;
/// The run could not complete: a process of the run died, or a start failed.
pub const RUN_FAILED: u8 = 3;
/// Interrupted by SIGINT or SIGTERM; the run was stopped and cleaned up.
pub const INTERRUPTED: u8 = 130;

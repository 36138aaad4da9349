//! The radar emulator: every robot's variable-range radar. The radar model
//! is pure ([`model`]); the process around it fans detections out and
//! gathers commands.

pub mod cli;
pub mod model;
pub mod server;

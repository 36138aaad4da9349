//! The radar emulator: every robot's variable-range radar. The radar model
//! is pure ([`model`]), and so is the gathering of each tick's commands
//! ([`gather`]); the process around them fans detections out and moves
//! samples.

pub mod cli;
pub mod gather;
pub mod medium;
pub mod model;
pub mod server;
pub mod sweep;

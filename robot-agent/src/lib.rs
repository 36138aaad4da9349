//! One robot of the swarm. It sees only its own radar's detections and
//! decides its velocity and next radar range with a pure controller
//! ([`controllers`]); the process around it only moves messages.

pub mod agent;
pub mod cli;
pub mod controllers;

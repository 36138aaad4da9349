//! The world server: the ground truth of a swarm run. The dynamics are a
//! pure step over plain data ([`world`]); the process around it only
//! publishes frames and gathers commands.

pub mod cli;
pub mod server;
pub mod steering;
pub mod world;

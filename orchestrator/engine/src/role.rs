//! Which process of a run a child is: the key the supervisor and the
//! output's forwarder both know it by.

use std::fmt;

/// Which process of the run a child is.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Role {
    World,
    Radar,
    Robot(u32),
}

impl Role {
    /// The name the process shows in `ps` (argv[0] of the multi-call binary).
    pub fn program_name(self) -> &'static str {
        match self {
            Role::World => "world-server",
            Role::Radar => "radar-emulator",
            Role::Robot(_) => "robot-agent",
        }
    }
}

/// The label of one of `swarm`'s own processes (an `[[agent]]`'s program
/// gets its own: [`crate::agent_program::label`]).
impl fmt::Display for Role {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Role::World => f.write_str("world-server"),
            Role::Radar => f.write_str("radar-emulator"),
            Role::Robot(id) => write!(f, "robot-agent {id}"),
        }
    }
}

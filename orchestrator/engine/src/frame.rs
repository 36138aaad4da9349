//! One tick of ground truth as the orchestrator receives it from the world.

use swarm_model::{Body, Corrections};
use swarm_protocol::{BodyState, FrameHeader, RunStatus};

#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub tick: u64,
    /// When the world published it (CLOCK_MONOTONIC ns); latency only.
    pub published_ns: u64,
    pub status: RunStatus,
    /// Cut-vertex kills at this tick that found no cut vertex.
    pub no_cut_vertex: u32,
    /// Every robot's true state, index = id − 1.
    pub bodies: Vec<Body>,
    /// The commands the world corrected so far, by robot.
    pub corrections: Vec<Corrections>,
}

impl Frame {
    pub fn new(robots: usize) -> Self {
        Self {
            tick: 0,
            published_ns: 0,
            status: RunStatus::Running,
            no_cut_vertex: 0,
            bodies: Vec::with_capacity(robots),
            corrections: Vec::with_capacity(robots),
        }
    }

    /// Takes a frame sample's contents, reusing this frame's buffers.
    pub fn fill(&mut self, header: &FrameHeader, states: &[BodyState]) {
        self.tick = header.tick;
        self.published_ns = header.published_ns;
        self.status = header.status().unwrap_or(RunStatus::Running);
        self.no_cut_vertex = header.no_cut_vertex;
        self.bodies.clear();
        self.bodies.extend(states.iter().map(BodyState::body));
        self.corrections.clear();
        self.corrections
            .extend(states.iter().map(BodyState::corrections));
    }
}

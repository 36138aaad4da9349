//! One tick of ground truth as the orchestrator receives it from the world.

use swarm_model::{Body, Corrections, DVec3, Lateness};
use swarm_protocol::{BodyState, FrameHeader, Latency, RunStatus};

#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    pub tick: u64,
    /// When the world published it (CLOCK_MONOTONIC ns); timing only.
    pub published_ns: u64,
    /// When it was due (realtime: start + tick·dt/time_scale).
    pub scheduled_ns: u64,
    /// Realtime: when the radar had to hand over the tick's commands (0: no cutoff).
    pub commands_due_ns: u64,
    /// The world was not ready when the tick was due.
    pub overrun: bool,
    /// Commands and frames of the run so far that reached the radar without
    /// waking it (found when its wait ran out).
    pub lost_wakeups: u32,
    /// The world runs under SCHED_FIFO.
    pub realtime_priority: bool,
    pub status: RunStatus,
    /// Cut-vertex kills at this tick that found no cut vertex.
    pub no_cut_vertex: u32,
    /// Every robot's true state, index = id − 1.
    pub bodies: Vec<Body>,
    /// The commands the world corrected so far, by robot.
    pub corrections: Vec<Corrections>,
    /// How punctual each robot was so far.
    pub lateness: Vec<Lateness>,
    /// The latencies of each robot's commands at the last step.
    pub latency: Vec<Latency>,
    /// The velocity each robot was moved with at the last step (into this
    /// tick), after the world's corrections.
    pub velocities: Vec<DVec3>,
}

impl Frame {
    pub fn new(robots: usize) -> Self {
        Self {
            tick: 0,
            published_ns: 0,
            scheduled_ns: 0,
            overrun: false,
            commands_due_ns: 0,
            lost_wakeups: 0,
            realtime_priority: false,
            status: RunStatus::Running,
            no_cut_vertex: 0,
            bodies: Vec::with_capacity(robots),
            corrections: Vec::with_capacity(robots),
            lateness: Vec::with_capacity(robots),
            latency: Vec::with_capacity(robots),
            velocities: Vec::with_capacity(robots),
        }
    }

    /// Takes a frame sample's contents, reusing this frame's buffers.
    pub fn fill(&mut self, header: &FrameHeader, states: &[BodyState]) {
        self.tick = header.tick;
        self.published_ns = header.published_ns;
        self.scheduled_ns = header.scheduled_ns;
        self.commands_due_ns = header.commands_due_ns;
        self.overrun = header.overrun != 0;
        self.lost_wakeups = header.lost_wakeups;
        self.realtime_priority = header.realtime_priority != 0;
        self.status = header.status().unwrap_or(RunStatus::Running);
        self.no_cut_vertex = header.no_cut_vertex;
        self.bodies.clear();
        self.bodies.extend(states.iter().map(BodyState::body));
        self.corrections.clear();
        self.corrections
            .extend(states.iter().map(BodyState::corrections));
        self.lateness.clear();
        self.lateness.extend(states.iter().map(BodyState::lateness));
        self.latency.clear();
        self.latency.extend(states.iter().map(BodyState::latency));
        self.velocities.clear();
        self.velocities
            .extend(states.iter().map(BodyState::velocity));
    }
}

//! orchestrator → world, radar and robots: the settings of the next run.
//!
//! Processes are started once per domain and can serve many runs one after
//! another (a campaign reuses them). Each run begins with one of these
//! samples: every process rebuilds its state from it alone, so a reused
//! process starts every run from the same clean state as a fresh one.

use iceoryx2::prelude::*;

use swarm_model::ControllerKind;

use crate::Vec3;

/// Header of a run-config sample; the payload is the `[[robot]]` placements.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RunConfig")]
pub struct RunConfig {
    /// The run's number in this domain, from 1; frames, detections and
    /// commands carry it, so nothing of one run is taken for another's.
    pub run: u64,
    pub seed: u64,
    pub robots: u32,
    /// The static robot's id, 0 for none.
    pub anchor: u32,
    pub dt_s: f64,
    pub max_time_s: f64,
    pub rendezvous_km: f64,
    pub workspace_km: f64,
    pub max_speed_km_s: f64,
    pub process_noise_km: f64,
    pub initial_range_km: f64,
    pub max_range_km: f64,
    pub radar_noise_km: f64,
    pub range_step_km: f64,
    /// The robots' [`ControllerKind`] code (the anchor runs `Static`
    /// whatever this says).
    pub controller: u32,
    pub n_min: u32,
    pub lambda_steps: u32,
    /// 1: clamp the circumcenter step to the target (MODEL.md option).
    pub clamp_to_target: u32,
    /// A robot that has not answered this long after its detections were
    /// sent is destroyed.
    pub robot_timeout_ms: u32,
    pub _reserved: u32,
}

impl RunConfig {
    pub fn controller(&self) -> Option<ControllerKind> {
        ControllerKind::from_code(self.controller)
    }
}

/// A robot placed by hand.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::Placement")]
pub struct Placement {
    pub position_km: Vec3,
    pub id: u32,
    pub _reserved: u32,
}

/// What a scheduled failure kills.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u32)]
pub enum FailureKind {
    /// The robot `target`.
    Robot = 0,
    /// The live robot whose removal most increases the number of weak
    /// components of the true graph.
    CutVertex = 1,
    /// `count` random live robots.
    Random = 2,
}

/// One scheduled failure (the payload of `run/failures`, header
/// [`RunTag`]). The world applies it at the start of `tick`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::FailureSpec")]
pub struct FailureSpec {
    pub tick: u64,
    /// A [`FailureKind`] as u32.
    pub kind: u32,
    /// The robot id, for [`FailureKind::Robot`].
    pub target: u32,
    /// How many, for [`FailureKind::Random`].
    pub count: u32,
    /// 1: a cut-vertex kill that finds none kills a random robot instead.
    pub fallback_random: u32,
}

impl FailureSpec {
    pub fn kind(&self) -> Option<FailureKind> {
        match self.kind {
            0 => Some(FailureKind::Robot),
            1 => Some(FailureKind::CutVertex),
            2 => Some(FailureKind::Random),
            _ => None,
        }
    }
}

/// Which run a sample belongs to.
#[derive(Debug, Clone, Copy, Default, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::RunTag")]
pub struct RunTag {
    pub run: u64,
}

/// orchestrator → radar: robot `robot`'s process died during run `run`.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::DeathNotice")]
pub struct DeathNotice {
    pub run: u64,
    pub robot: u32,
    pub _reserved: u32,
}

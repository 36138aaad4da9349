//! A controller: what a robot decides each tick, and what it does when a
//! run begins.

use glam::DVec3;

use crate::context::Context;

/// What a robot sends for step k: v_i(k) (km/s) and S_i(k+1) (km).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Decision {
    pub velocity_km_s: DVec3,
    pub next_range_km: f64,
}

impl Decision {
    pub fn new(velocity_km_s: DVec3, next_range_km: f64) -> Self {
        Self {
            velocity_km_s,
            next_range_km,
        }
    }
}

/// A robot's controller. For one that keeps no state, a closure given to
/// [`run_agent`](crate::run_agent) is enough; one that keeps state between
/// ticks resets it in [`on_run`](Controller::on_run), since one process
/// serves many runs (a campaign reuses it while N stays the same).
pub trait Controller {
    /// Called at the start of every run the process serves, the first
    /// included, before that run's first [`decide`](Controller::decide),
    /// with the run's settings in `context` (the anchor's too, though it
    /// never decides).
    fn on_run(&mut self, context: &mut Context) {
        let _ = context;
    }

    /// The decision for `context.tick` from this robot's detections
    /// (relative positions in km, self at the origin, no ids, in no
    /// meaningful order) and the radar range they were sensed with, S_i(k).
    fn decide(&mut self, detections: &[DVec3], range_km: f64, context: &mut Context) -> Decision;
}

/// A closure as a [`Controller`] with no new-run hook.
pub struct Decide<F>(pub F);

impl<F> Controller for Decide<F>
where
    F: FnMut(&[DVec3], f64, &mut Context) -> Decision,
{
    fn decide(&mut self, detections: &[DVec3], range_km: f64, context: &mut Context) -> Decision {
        (self.0)(detections, range_km, context)
    }
}

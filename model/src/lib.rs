//! The model of MODEL.md, with no IPC: what every process
//! of a run and every report agree on about the robots.
//!
//! - [`Body`]: a robot's true state (position, radar range, fate);
//! - [`sensing`]: the one rule of who sees whom;
//! - [`graph`]: the true directed graph, its components, its cut vertices,
//!   and the choice of the robots a scheduled failure destroys;
//! - [`area`]: the spheres of area kills and jams;
//! - [`task`]: what the swarm is asked to do (the rendezvous, flocking,
//!   dispersion), with their metrics and success, over [`hull`] (the
//!   size of a convex hull) and [`laplacian`] (algebraic connectivity);
//! - [`rendezvous_reached`] and [`horizon_ticks`]: when a run ends;
//! - [`radar_energy`]: what a radar range costs;
//! - [`in_plane`]: what planar mode keeps of a motion or a noise;
//! - [`ControllerKind`]: which controller a robot runs, and [`delay`]: how
//!   long its controller is made to take;
//! - [`radio`]: the radio medium, who hears whom and what gets through;
//! - [`streams`]: the keyed random streams that keep a lockstep run
//!   deterministic.
//!
//! The process crates (world, radar, robot) and the orchestrator's scoring
//! and reports all take these definitions from here, so each rule is
//! written once.

pub mod area;
pub mod delay;
pub mod deployment;
pub mod graph;
pub mod hull;
pub mod laplacian;
pub mod network;
pub mod radio;
pub mod sensing;
pub mod streams;
pub mod task;

mod body;
mod clock;
mod controller;

pub use body::{Body, Corrections, DeathCause, Lateness};
pub use clock::{ClockMode, LatePolicy};
pub use controller::{ControllerKind, UnknownController};
pub use delay::{Delay, RandomDelay, Spend};
pub use glam::DVec3;

/// Robot ids are 1..=N, as in the paper; index = id − 1.
pub type RobotId = u32;

/// T/dt rounded: the last tick at which the rendezvous test runs.
pub fn horizon_ticks(max_time_s: f64, dt_s: f64) -> u64 {
    (max_time_s / dt_s).round() as u64
}

/// MODEL.md step 0: whether every pair of the points is strictly closer
/// than `delta_km` (vacuously true for 0 or 1 points). Generic over a
/// cloneable iterator so a caller can test its live robots without
/// collecting them.
pub fn rendezvous_reached(points: impl Iterator<Item = DVec3> + Clone, delta_km: f64) -> bool {
    points
        .clone()
        .enumerate()
        .all(|(k, a)| points.clone().skip(k + 1).all(|b| a.distance(b) < delta_km))
}

/// Planar mode (`[dynamics] planar`, MODEL.md): `v` with its z dropped.
/// The world moves robots by `in_plane` of their velocity and process
/// noise, the radar adds `in_plane` of its noise, and generated
/// deployments start at `in_plane` of their places: the same draws as in
/// 3D, so a seed gives the same x and y.
pub fn in_plane(v: DVec3) -> DVec3 {
    DVec3::new(v.x, v.y, 0.0)
}

/// Radar energy of one step at range S: (S/S_u)^4, the radar equation's
/// R^4 law relative to full power (a documented approximation).
/// `max_range_km` must be positive.
pub fn radar_energy(range_km: f64, max_range_km: f64) -> f64 {
    // Two squarings written out: `powi(4)` is the same at run time, but a
    // constant the compiler folds may be rounded otherwise, so two call
    // sites of one build could disagree in the last bit.
    let r = range_km / max_range_km;
    let r2 = r * r;
    r2 * r2
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn horizon_is_t_over_dt_rounded() {
        assert_eq!(horizon_ticks(300.0, 1.0), 300);
        assert_eq!(horizon_ticks(30.0, 0.1), 300);
        assert_eq!(horizon_ticks(1.0, 0.4), 3);
    }

    #[test]
    fn rendezvous_needs_every_pair_strictly_closer_than_delta() {
        let v = |x| DVec3::new(x, 0.0, 0.0);
        let meet = |points: &[DVec3]| rendezvous_reached(points.iter().copied(), 3.0);
        assert!(meet(&[]));
        assert!(meet(&[v(100.0)]));
        assert!(meet(&[v(0.0), v(2.9), v(1.0)]));
        assert!(!meet(&[v(0.0), v(3.0)]), "exactly delta is not closer");
        assert!(!meet(&[v(0.0), v(1.5), v(3.1)]), "every pair counts");
    }

    #[test]
    fn energy_follows_the_fourth_power() {
        assert_eq!(radar_energy(50.0, 50.0), 1.0);
        assert_eq!(radar_energy(25.0, 50.0), 1.0 / 16.0);
        assert_eq!(radar_energy(0.0, 50.0), 0.0);
        assert!((radar_energy(5.0, 50.0) - 1e-4).abs() < 1e-18);
    }
}

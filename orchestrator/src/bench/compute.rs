//! `swarm bench --in-process`: the compute floor of a tick, the bench's
//! scenario run in this one process with no IPC ([`Simulation`]): the
//! world's step, the radar model as the radar computes it and every
//! controller, timed by part.

use std::time::Instant;

use swarm_engine::wire;

use super::bench_scenario;
use super::stats::{median, quantile};
use crate::in_process::{Detector, Simulation};

/// One N's compute floor over all ticks of all runs.
#[derive(Debug, Clone, Copy)]
pub struct ComputeFloor {
    pub median_us: f64,
    pub p99_us: f64,
    /// Medians per tick of each part.
    pub radar_us: f64,
    pub controllers_us: f64,
    /// Failures, rendezvous test and step.
    pub world_us: f64,
    /// Detections per live robot per tick, over the whole run.
    pub detections_per_robot: f64,
}

/// `repeats` runs (seeds 1, 2, ...) of the bench's scenario for `robots`
/// robots, `ticks` ticks each, detections on `threads` threads as the
/// radar would.
pub fn measure(robots: u32, ticks: u32, repeats: u32, threads: usize) -> ComputeFloor {
    let mut tick_us = Vec::new();
    let mut radar_us = Vec::new();
    let mut controllers_us = Vec::new();
    let mut world_us = Vec::new();
    let (mut detections, mut observers) = (0u64, 0u64);
    for seed in 1..=u64::from(repeats.max(1)) {
        let scenario = bench_scenario(robots, ticks, seed);
        let config = wire::run_config(&scenario, 1);
        let failures = wire::failure_specs(&scenario);
        let mut simulation = Simulation::new(
            &config,
            &wire::robot_setups(&scenario),
            Detector::Radar { threads },
        );
        loop {
            let began = Instant::now();
            if simulation.begin_tick(&failures).is_final() {
                break;
            }
            let opened = began.elapsed();
            let work = simulation.finish_tick();
            tick_us.push(began.elapsed().as_secs_f64() * 1e6);
            radar_us.push(work.radar.as_secs_f64() * 1e6);
            controllers_us.push(work.controllers.as_secs_f64() * 1e6);
            world_us.push((opened + work.step).as_secs_f64() * 1e6);
            detections += work.detections;
            observers += u64::from(work.observers);
        }
    }
    ComputeFloor {
        median_us: median(&mut tick_us),
        p99_us: quantile(&mut tick_us, 0.99),
        radar_us: median(&mut radar_us),
        controllers_us: median(&mut controllers_us),
        world_us: median(&mut world_us),
        detections_per_robot: detections as f64 / observers.max(1) as f64,
    }
}

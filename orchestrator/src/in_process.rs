//! A run computed in one process with no IPC at all: the same world step,
//! radar model and controllers the processes run, called in turn. What a
//! lockstep run of real processes must reproduce bit for bit (tested), and
//! the compute floor of a tick.

use glam::DVec3;
use radar_emulator::model::{RadarParams, detect};
use robot_agent::agent::controller_of;
use robot_agent::controllers::decide;
use swarm_protocol::{BodyState, FailureSpec, ForwardedCommand, RobotSetup, RunConfig, RunStatus};
use world_server::server::params_of;
use world_server::world::World;

/// One tick as the world publishes it.
#[derive(Debug, Clone, PartialEq)]
pub struct SimulatedFrame {
    pub tick: u64,
    pub status: RunStatus,
    pub states: Vec<BodyState>,
}

/// Runs `config` to its end: at each tick the scheduled failures, the
/// rendezvous test, then every live robot's detections and decision, then
/// the world's step.
pub fn simulate(
    config: &RunConfig,
    placements: &[RobotSetup],
    failures: &[FailureSpec],
) -> Vec<SimulatedFrame> {
    let mut world = World::new(params_of(config, placements));
    let radar = RadarParams {
        seed: config.seed,
        noise_km: config.radar_noise_km,
    };
    let controllers: Vec<_> = (1..=config.robots)
        .map(|id| controller_of(id, config))
        .collect();
    let mut frames = Vec::new();
    let mut seen = Vec::new();
    let mut relative: Vec<DVec3> = Vec::new();
    loop {
        world.apply_failures(failures);
        let status = world.status();
        let states = (0..config.robots as usize)
            .map(|i| world.state(i))
            .collect();
        frames.push(SimulatedFrame {
            tick: world.tick(),
            status,
            states,
        });
        if status.is_final() {
            return frames;
        }
        let tick = world.tick();
        let commands: Vec<ForwardedCommand> = (1..=config.robots)
            .map(|id| {
                let body = world.bodies()[id as usize - 1];
                if !body.is_alive() {
                    return ForwardedCommand::MISSING;
                }
                detect(&radar, id, tick, world.bodies(), &mut seen);
                relative.clear();
                relative.extend(seen.iter().map(|d| DVec3::from_array(*d)));
                let decision = decide(&controllers[id as usize - 1], &relative, body.range_km);
                ForwardedCommand::received(
                    decision.velocity_km_s.to_array(),
                    decision.next_range_km,
                )
            })
            .collect();
        world.step(&commands);
    }
}

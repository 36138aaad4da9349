//! A run computed in one process with no IPC at all: the same world step,
//! radar model and controllers the processes run, called in turn. What a
//! lockstep run of real processes must reproduce bit for bit (tested), and
//! the compute floor of a tick (`swarm bench --in-process` times
//! [`Simulation`]'s parts).

use std::time::{Duration, Instant};

use glam::DVec3;
use radar_emulator::model::{RadarParams, detect};
use radar_emulator::sweep::{Sweep, worth_sweeping};
use robot_agent::agent::controller_of;
use robot_agent::controllers::{ControllerParams, decide};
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

/// How a tick's detections are computed. Both give the same lists (the
/// radar's sweep is tested against the model); they differ in cost only.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Detector {
    /// The model's `detect`, observer after observer: the reference.
    Model,
    /// As the radar process does it: `detect` observer after observer
    /// below [`PARALLEL_FROM`](radar_emulator::sweep::PARALLEL_FROM) live observers, the grid sweep on `threads`
    /// threads from there.
    Radar { threads: usize },
}

/// What one tick's sensing, decisions and step cost.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct TickWork {
    /// Every live robot's detections.
    pub radar: Duration,
    /// Every live robot's controller.
    pub controllers: Duration,
    /// The world's step to the next tick.
    pub step: Duration,
    /// Live robots (each one observer).
    pub observers: u32,
    /// Detections over all observers: the radar's pair work that found
    /// someone.
    pub detections: u64,
}

/// A run in one process, tick by tick: [`begin_tick`](Self::begin_tick)
/// gives the tick's status as the world would publish it, then
/// [`finish_tick`](Self::finish_tick) senses, decides and steps.
pub struct Simulation {
    world: World,
    radar: RadarParams,
    controllers: Vec<ControllerParams>,
    detector: Detector,
    sweep: Sweep,
    observes: Vec<bool>,
    /// Each observer's detections when not swept (index = id − 1).
    lists: Vec<Vec<[f64; 3]>>,
    relative: Vec<DVec3>,
    commands: Vec<ForwardedCommand>,
}

impl Simulation {
    pub fn new(config: &RunConfig, placements: &[RobotSetup], detector: Detector) -> Self {
        let n = config.robots as usize;
        let threads = match detector {
            Detector::Model => 1,
            Detector::Radar { threads } => threads,
        };
        Self {
            // The in-process run is the paper's rendezvous (`swarm bench`).
            world: World::new(params_of(
                config,
                placements,
                &swarm_engine::scenario::Task::default(),
            )),
            radar: RadarParams {
                seed: config.seed,
                noise_km: config.radar_noise_km,
                planar: config.is_planar(),
            },
            controllers: (1..=config.robots)
                .map(|id| controller_of(id, config))
                .collect(),
            detector,
            sweep: Sweep::new(n, threads),
            observes: vec![false; n],
            lists: vec![Vec::new(); n],
            relative: Vec::new(),
            commands: Vec::with_capacity(n),
        }
    }

    pub fn world(&self) -> &World {
        &self.world
    }

    /// Applies the failures due and tests the rendezvous: the status of
    /// the tick as the world publishes it.
    pub fn begin_tick(&mut self, failures: &[FailureSpec]) -> RunStatus {
        self.world.apply_failures(failures);
        self.world.status()
    }

    /// The current tick's frame.
    pub fn frame(&self, status: RunStatus) -> SimulatedFrame {
        SimulatedFrame {
            tick: self.world.tick(),
            status,
            states: (0..self.world.bodies().len())
                .map(|i| self.world.state(i))
                .collect(),
        }
    }

    /// Every live robot's detections, then every live robot's decision,
    /// then the world's step; each part timed as a whole (a clock read
    /// per robot would weigh on a sub-microsecond decision).
    pub fn finish_tick(&mut self) -> TickWork {
        let tick = self.world.tick();
        let bodies = self.world.bodies();
        for (observes, body) in self.observes.iter_mut().zip(bodies) {
            *observes = body.is_alive();
        }
        let observers = self.observes.iter().filter(|&&o| o).count();

        let began = Instant::now();
        let swept =
            matches!(self.detector, Detector::Radar { .. }) && worth_sweeping(&self.observes);
        if swept {
            self.sweep.run(&self.radar, tick, bodies, &self.observes);
        } else {
            for (index, list) in self.lists.iter_mut().enumerate() {
                if self.observes[index] {
                    detect(&self.radar, index as u32 + 1, tick, bodies, list);
                } else {
                    list.clear();
                }
            }
        }
        let sensed = Instant::now();

        let mut detections = 0;
        self.commands.clear();
        for (index, body) in bodies.iter().enumerate() {
            if !self.observes[index] {
                self.commands.push(ForwardedCommand::MISSING);
                continue;
            }
            let list = if swept {
                self.sweep.list(index)
            } else {
                &self.lists[index]
            };
            detections += list.len() as u64;
            self.relative.clear();
            self.relative
                .extend(list.iter().map(|d| DVec3::from_array(*d)));
            let decision = decide(&self.controllers[index], &self.relative, body.range_km);
            self.commands.push(ForwardedCommand::received(
                decision.velocity_km_s.to_array(),
                decision.next_range_km,
            ));
        }
        let decided = Instant::now();

        self.world.step(&self.commands);
        let stepped = Instant::now();
        TickWork {
            radar: sensed - began,
            controllers: decided - sensed,
            step: stepped - decided,
            observers: observers as u32,
            detections,
        }
    }
}

/// Runs `config` to its end: at each tick the scheduled failures, the
/// rendezvous test, then every live robot's detections and decision, then
/// the world's step.
pub fn simulate(
    config: &RunConfig,
    placements: &[RobotSetup],
    failures: &[FailureSpec],
) -> Vec<SimulatedFrame> {
    let mut simulation = Simulation::new(config, placements, Detector::Model);
    let mut frames = Vec::new();
    loop {
        let status = simulation.begin_tick(failures);
        frames.push(simulation.frame(status));
        if status.is_final() {
            return frames;
        }
        simulation.finish_tick();
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_engine::scenario::Scenario;
    use swarm_engine::wire;

    fn frames(scenario: &Scenario, detector: Detector) -> (Vec<SimulatedFrame>, u64) {
        let config = wire::run_config(scenario, 1);
        let failures = wire::failure_specs(scenario);
        let mut simulation = Simulation::new(&config, &wire::robot_setups(scenario), detector);
        let (mut frames, mut detections) = (Vec::new(), 0);
        loop {
            let status = simulation.begin_tick(&failures);
            frames.push(simulation.frame(status));
            if status.is_final() {
                return (frames, detections);
            }
            detections += simulation.finish_tick().detections;
        }
    }

    #[test]
    fn the_radars_sweep_gives_the_models_frames() {
        // Past PARALLEL_FROM, so the radar's way is the threaded grid.
        let defaults = Scenario::default();
        let scenario = Scenario {
            robots: radar_emulator::sweep::PARALLEL_FROM as u32 + 22,
            seed: 5,
            max_time_s: 12.0 * defaults.dt_s,
            rendezvous_km: 1e-9,
            ..defaults
        };
        let (model, seen) = frames(&scenario, Detector::Model);
        let (radar, radar_seen) = frames(&scenario, Detector::Radar { threads: 3 });
        assert_eq!(model.len(), 13);
        assert!(seen > 0);
        assert_eq!((model, seen), (radar, radar_seen));
    }
}

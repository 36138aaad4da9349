//! The ground truth of a run as a pure step (the model's "World" and "One
//! step k"): positions, radar ranges and liveness of every robot, moved by
//! the commands the radar gathered plus process noise.
//!
//! The world trusts nothing it is sent: a missing command is zero velocity, a
//! non-finite one is zero velocity, a too-fast one is scaled down to Ms, and
//! a range outside [0, S_u] is clamped. Each correction is counted per robot,
//! so a misbehaving agent is visible in the frames instead of poisoning the
//! run with NaN.

use glam::DVec3;
use rand::RngExt;
use swarm_model::area;
use swarm_model::streams::{Purpose, gaussian3, stream};
use swarm_model::{
    Body, Corrections, DeathCause, LatePolicy, Lateness, graph, horizon_ticks, in_plane,
    rendezvous_reached,
};
use swarm_protocol::{
    AreaCenter, BodyState, CommandStatus, FailureKind, FailureSpec, ForwardedCommand, Latency,
    RunStatus,
};

/// Relative slack on the speed bound, so that a command of exactly Ms that
/// picked up rounding on its way is not counted as over-speed.
const SPEED_TOLERANCE: f64 = 1e-12;

/// Everything the world needs to know about a run.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldParams {
    /// N; robot ids are 1..=N.
    pub robots: u32,
    pub seed: u64,
    /// dt.
    pub dt_s: f64,
    /// T.
    pub max_time_s: f64,
    /// δ.
    pub rendezvous_km: f64,
    /// Ms.
    pub max_speed_km_s: f64,
    /// D, process noise std per axis.
    pub noise_km: f64,
    /// Id of the static anchor, 0 for none.
    pub anchor: u32,
    /// S_i(0).
    pub initial_range_km: f64,
    /// S_u.
    pub max_range_km: f64,
    /// Edge of the cube initial positions are drawn from.
    pub workspace_km: f64,
    /// Robots placed by hand: (id, position).
    pub placements: Vec<(u32, [f64; 3])>,
    /// What a robot whose command missed its tick gets (realtime).
    pub late_policy: LatePolicy,
    /// Planar mode: every robot keeps its z (MODEL.md).
    pub planar: bool,
    /// Whether the rendezvous test ends the run (the task's
    /// `ends_on_success`: the rendezvous's; other tasks run to the horizon).
    pub ends_on_rendezvous: bool,
}

/// Initial positions, index = id − 1: placed robots at their placement,
/// others uniform in [0, workspace_km]^3 drawn from stream(seed,
/// InitialPosition, id, 0, 0) (planar: the same draw's x and y, z = 0).
/// One stream per robot, so placing robot 3 by hand does not move robot 4.
pub fn initial_positions(params: &WorldParams) -> Vec<DVec3> {
    (1..=params.robots)
        .map(|id| {
            if let Some((_, p)) = params.placements.iter().find(|(pid, _)| *pid == id) {
                return DVec3::from_array(*p);
            }
            let mut rng = stream(params.seed, Purpose::InitialPosition, id, 0, 0);
            let unit: [f64; 3] = [rng.random(), rng.random(), rng.random()];
            let drawn = DVec3::from_array(unit) * params.workspace_km;
            if params.planar {
                in_plane(drawn)
            } else {
                drawn
            }
        })
        .collect()
}

/// The velocity the world applies for `command`: zero when missing or
/// non-finite, scaled down to `max_speed` when too fast; `planar`: its z
/// dropped first, so only the x-y part is checked and applied.
fn accept_velocity(
    command: &ForwardedCommand,
    max_speed: f64,
    planar: bool,
    corrections: &mut Corrections,
) -> DVec3 {
    if !command.is_received() {
        return DVec3::ZERO;
    }
    let v = DVec3::from_array(command.velocity_km_s);
    let v = if planar { in_plane(v) } else { v };
    if !v.is_finite() {
        corrections.nonfinite += 1;
        return DVec3::ZERO;
    }
    if v.length() > max_speed * (1.0 + SPEED_TOLERANCE) {
        corrections.overspeed += 1;
        // Divided by the largest component first: ‖v‖ of a finite but
        // huge v overflows to infinity.
        return (v / v.abs().max_element()).normalize() * max_speed;
    }
    v
}

/// S_i(k+1) from `command`: clamped to [0, max_range]; a non-finite
/// request keeps the current range; a missing command changes nothing.
fn accept_range(
    command: &ForwardedCommand,
    max_range: f64,
    body: &mut Body,
    corrections: &mut Corrections,
) {
    if !command.is_received() {
        return;
    }
    let requested = command.next_range_km;
    if !requested.is_finite() {
        corrections.invalid_range += 1;
        return;
    }
    let clamped = requested.max(0.0).min(max_range);
    if clamped != requested {
        corrections.invalid_range += 1;
    }
    body.range_km = clamped;
}

/// A true state the world refuses to publish: a quantity of a robot that
/// is no longer a finite number (the arithmetic of the run overflowed).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NonFinite {
    pub robot: u32,
    pub tick: u64,
    /// "position x", "position y", "position z" or "range".
    pub quantity: &'static str,
    pub value: f64,
}

impl std::fmt::Display for NonFinite {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "robot {}'s {} is {} at tick {}: the run's arithmetic overflowed (scenario values too large?)",
            self.robot, self.quantity, self.value, self.tick
        )
    }
}

/// The world of one run at tick k.
#[derive(Debug, Clone)]
pub struct World {
    params: WorldParams,
    tick: u64,
    /// Index = id − 1, as are the other vectors.
    bodies: Vec<Body>,
    corrections: Vec<Corrections>,
    lateness: Vec<Lateness>,
    /// The latencies of the commands gathered for the last step.
    latency: Vec<Latency>,
    /// The velocity each robot was moved with at the last step, zero for
    /// one that did not move: what `hold` applies again (its range stays as
    /// it was set), and what the frame reports (`BodyState::velocity_km_s`).
    last_velocity: Vec<DVec3>,
    /// Robots each repeated cut-vertex adversary has destroyed so far, by
    /// the index of its failure in the schedule.
    adversary_kills: Vec<u32>,
}

impl World {
    /// Tick 0: positions from [`initial_positions`], every range S_i(0),
    /// everyone alive.
    pub fn new(params: WorldParams) -> World {
        let bodies: Vec<Body> = initial_positions(&params)
            .into_iter()
            .map(|position| Body::new(position, params.initial_range_km))
            .collect();
        let n = bodies.len();
        World {
            corrections: vec![Corrections::default(); n],
            lateness: vec![Lateness::default(); n],
            latency: vec![Latency::default(); n],
            last_velocity: vec![DVec3::ZERO; n],
            adversary_kills: Vec::new(),
            params,
            tick: 0,
            bodies,
        }
    }

    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    /// Ends the run at this tick, as a horizon here would: `max_time_s`
    /// becomes tick·dt, computed as a scenario of that horizon computes it.
    pub fn end_here(&mut self) {
        self.params.max_time_s = self.tick as f64 * self.params.dt_s;
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Index = id − 1.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// The commands the world corrected so far, by robot (index = id − 1).
    pub fn corrections(&self) -> &[Corrections] {
        &self.corrections
    }

    /// Step 0 at the current tick: Rendezvous if the live robots meet (in
    /// a task that ends so); else Horizon if the tick is the horizon's;
    /// else Running.
    pub fn status(&self) -> RunStatus {
        let live = self
            .bodies
            .iter()
            .filter(|b| b.is_alive())
            .map(|b| b.position);
        if self.params.ends_on_rendezvous && rendezvous_reached(live, self.params.rendezvous_km) {
            RunStatus::Rendezvous
        } else if self.tick >= horizon_ticks(self.params.max_time_s, self.params.dt_s) {
            RunStatus::Horizon
        } else {
            RunStatus::Running
        }
    }

    /// Steps k → k+1 with one command per robot (index = id − 1). A robot
    /// without an entry in `commands` is treated as missing.
    pub fn step(&mut self, commands: &[ForwardedCommand]) {
        let p = &self.params;
        for index in 0..self.bodies.len() {
            let body = &mut self.bodies[index];
            let corrections = &mut self.corrections[index];
            let command = commands
                .get(index)
                .copied()
                .unwrap_or(ForwardedCommand::MISSING);
            self.latency[index] = Latency {
                applied_us: command.latency_us,
                late_us: command.late_latency_us,
            };
            // Whatever does not move below moved with zero velocity.
            let held = std::mem::replace(&mut self.last_velocity[index], DVec3::ZERO);
            if !body.is_alive() {
                continue;
            }
            let id = index as u32 + 1;
            corrections.wrong_tick += command.wrong_tick;
            corrections.flood += command.extra;
            self.lateness[index].late += command.late;
            // A robot whose process died, or that missed its deadline, is
            // destroyed now: it moves no more.
            match command.status() {
                Some(CommandStatus::Died) => {
                    body.destroy(DeathCause::Died);
                    continue;
                }
                Some(CommandStatus::TimedOut) => {
                    body.destroy(DeathCause::TimedOut);
                    continue;
                }
                Some(CommandStatus::HostLost) => {
                    body.destroy(DeathCause::HostLost);
                    continue;
                }
                _ => {}
            }
            // The anchor's command is ignored altogether (it runs no
            // controller), but the world's noise still moves it (eq. 10).
            let velocity = if id == p.anchor {
                DVec3::ZERO
            } else if command.status() == Some(CommandStatus::Late) {
                // Missed its tick: the late policy, the range kept either way.
                self.lateness[index].missed += 1;
                match p.late_policy {
                    LatePolicy::Zero => DVec3::ZERO,
                    LatePolicy::Hold => held,
                }
            } else {
                let v = accept_velocity(&command, p.max_speed_km_s, p.planar, corrections);
                accept_range(&command, p.max_range_km, body, corrections);
                v
            };
            self.last_velocity[index] = velocity;
            let mut rng = stream(p.seed, Purpose::ProcessNoise, id, 0, self.tick);
            let noise = DVec3::from_array(gaussian3(&mut rng, p.noise_km));
            let mut position = body.position + velocity * p.dt_s + noise;
            if p.planar {
                // Exactly the z it had: no noise in z (and no -0 from +0).
                position.z = body.position.z;
            }
            body.position = position;
        }
        self.tick += 1;
    }

    /// Marks robot `id` destroyed: it no longer moves, is no longer detected
    /// and no longer counts for rendezvous. Unknown ids are ignored.
    pub fn kill(&mut self, id: u32, cause: DeathCause) {
        if let Some(body) = (id as usize)
            .checked_sub(1)
            .and_then(|i| self.bodies.get_mut(i))
        {
            body.destroy(cause);
        }
    }

    /// Applies the failures scheduled for the current tick, at its start
    /// (before the rendezvous test): victims are chosen from the true graph
    /// and the seed alone, so a lockstep run kills the same robots every
    /// time. Then marks who is jammed at this tick (after the kills, from
    /// the tick's positions). Returns how many one-off cut-vertex kills
    /// found no cut vertex (an adversary waiting for one is not counted).
    pub fn apply_failures(&mut self, failures: &[FailureSpec]) -> u32 {
        let (seed, tick) = (self.params.seed, self.tick);
        self.adversary_kills.resize(failures.len(), 0);
        let mut no_cut_vertex = 0;
        for (index, f) in failures.iter().enumerate() {
            if f.kind() == Some(FailureKind::CutVertex) && f.repeat != 0 {
                if tick >= f.tick
                    && self.adversary_kills[index] < f.count
                    && let Some(v) = graph::choose_cut_vertex(&self.bodies, seed, tick)
                {
                    self.kill(v as u32 + 1, DeathCause::CutVertex);
                    self.adversary_kills[index] += 1;
                }
                continue;
            }
            if f.tick != tick {
                continue;
            }
            match f.kind() {
                Some(FailureKind::Robot) => self.kill(f.target, DeathCause::Scheduled),
                Some(FailureKind::CutVertex) => {
                    match graph::choose_cut_vertex(&self.bodies, seed, tick) {
                        Some(index) => self.kill(index as u32 + 1, DeathCause::CutVertex),
                        None => {
                            no_cut_vertex += 1;
                            if f.fallback_random != 0 {
                                self.kill_random(1, DeathCause::Random);
                            }
                        }
                    }
                }
                Some(FailureKind::Random) => self.kill_random(f.count as usize, DeathCause::Random),
                Some(FailureKind::MaxDegree) => {
                    if let Some(index) = graph::choose_max_degree(&self.bodies, seed, tick) {
                        self.kill(index as u32 + 1, DeathCause::MaxDegree);
                    }
                }
                Some(FailureKind::Area) => self.kill_area(f),
                Some(FailureKind::Jam) | None => {}
            }
        }
        let jams = failures.iter().filter_map(FailureSpec::jam);
        area::mark_jammed(&mut self.bodies, jams, tick);
        no_cut_vertex
    }

    /// Every live robot in an area kill's sphere, at once.
    fn kill_area(&mut self, f: &FailureSpec) {
        let center = if f.center == AreaCenter::RandomRobot as u32 {
            match area::choose_center_robot(&self.bodies, self.params.seed, self.tick) {
                Some(index) => self.bodies[index].position,
                None => return,
            }
        } else {
            DVec3::from_array(f.center_km)
        };
        for index in f.sphere(center).live_inside(&self.bodies) {
            self.kill(index as u32 + 1, DeathCause::Area);
        }
    }

    fn kill_random(&mut self, count: usize, cause: DeathCause) {
        let alive: Vec<bool> = self.bodies.iter().map(Body::is_alive).collect();
        for index in graph::choose_random(&alive, count, self.params.seed, self.tick, &[]) {
            self.kill(index as u32 + 1, cause);
        }
    }

    /// The first quantity of a robot's true state that is not finite, if
    /// any: a frame must never carry NaN or infinity.
    pub fn nonfinite(&self) -> Option<NonFinite> {
        self.bodies.iter().enumerate().find_map(|(index, body)| {
            let p = body.position;
            [
                ("position x", p.x),
                ("position y", p.y),
                ("position z", p.z),
                ("range", body.range_km),
            ]
            .into_iter()
            .find(|(_, value)| !value.is_finite())
            .map(|(quantity, value)| NonFinite {
                robot: index as u32 + 1,
                tick: self.tick,
                quantity,
                value,
            })
        })
    }

    /// The frame entry of robot `index` (id − 1).
    pub fn state(&self, index: usize) -> BodyState {
        BodyState::new(
            &self.bodies[index],
            &self.corrections[index],
            &self.lateness[index],
            self.latency[index],
            self.last_velocity[index],
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Robot `index`'s corrected commands so far.
    fn fixed(w: &World, index: usize) -> Corrections {
        w.corrections()[index]
    }

    fn params(robots: u32) -> WorldParams {
        WorldParams {
            robots,
            seed: 42,
            dt_s: 1.0,
            max_time_s: 300.0,
            rendezvous_km: 3.0,
            max_speed_km_s: 0.2,
            noise_km: 0.0,
            anchor: 0,
            initial_range_km: 5.0,
            max_range_km: 50.0,
            workspace_km: 20.0,
            placements: Vec::new(),
            late_policy: LatePolicy::Zero,
            planar: false,
            ends_on_rendezvous: true,
        }
    }

    fn v(x: f64, y: f64, z: f64) -> DVec3 {
        DVec3::new(x, y, z)
    }

    fn go(velocity: [f64; 3], range: f64) -> ForwardedCommand {
        ForwardedCommand::received(velocity, range)
    }

    fn noise(p: &WorldParams, id: u32, tick: u64) -> DVec3 {
        let mut rng = stream(p.seed, Purpose::ProcessNoise, id, 0, tick);
        DVec3::from_array(gaussian3(&mut rng, p.noise_km))
    }

    #[test]
    fn initial_positions_are_deterministic_and_inside_the_cube() {
        let p = params(50);
        let a = initial_positions(&p);
        assert_eq!(a, initial_positions(&p));
        assert_eq!(a.len(), 50);
        for x in &a {
            assert!(x.cmpge(DVec3::ZERO).all() && x.cmple(DVec3::splat(20.0)).all());
        }
        let other_seed = initial_positions(&WorldParams { seed: 43, ..p });
        assert_ne!(a, other_seed);
    }

    #[test]
    fn initial_positions_honour_placements_and_are_independent() {
        let free = initial_positions(&params(5));
        let placed = initial_positions(&WorldParams {
            placements: vec![(3, [1.0, 2.0, 3.0])],
            ..params(5)
        });
        assert_eq!(placed[2], v(1.0, 2.0, 3.0));
        for i in [0, 1, 3, 4] {
            assert_eq!(placed[i], free[i]);
        }
        // Adding robots does not move the existing ones either.
        assert_eq!(&initial_positions(&params(8))[..5], &free[..]);
    }

    #[test]
    fn new_world_starts_at_tick_zero_with_initial_ranges() {
        let w = World::new(params(4));
        assert_eq!(w.tick(), 0);
        assert_eq!(w.bodies().len(), 4);
        for (i, b) in w.bodies().iter().enumerate() {
            assert!(b.is_alive());
            assert_eq!(b.range_km, 5.0);
            assert!(fixed(&w, i).is_zero());
        }
    }

    #[test]
    fn status_goes_from_running_to_horizon() {
        let mut w = World::new(WorldParams {
            max_time_s: 2.0,
            placements: vec![(1, [0.0; 3]), (2, [10.0, 0.0, 0.0])],
            ..params(2)
        });
        let idle = [ForwardedCommand::MISSING; 2];
        assert_eq!(w.status(), RunStatus::Running);
        w.step(&idle);
        assert_eq!(w.status(), RunStatus::Running);
        w.step(&idle);
        assert_eq!(w.tick(), 2);
        assert_eq!(w.status(), RunStatus::Horizon);
    }

    #[test]
    fn a_task_that_does_not_end_on_success_runs_to_the_horizon() {
        let mut w = World::new(WorldParams {
            placements: vec![(1, [0.0; 3]), (2, [1.0, 0.0, 0.0])],
            ends_on_rendezvous: false,
            ..params(2)
        });
        assert_eq!(w.status(), RunStatus::Running);
        while w.status() == RunStatus::Running {
            w.step(&[]);
        }
        assert_eq!(w.status(), RunStatus::Horizon);
        assert_eq!(w.tick(), 300);
    }

    #[test]
    fn status_is_rendezvous_when_live_robots_meet_even_at_the_horizon() {
        let mut w = World::new(WorldParams {
            max_time_s: 1.0,
            placements: vec![(1, [0.0; 3]), (2, [3.1, 0.0, 0.0])],
            ..params(2)
        });
        assert_eq!(w.status(), RunStatus::Running);
        w.step(&[go([0.2, 0.0, 0.0], 5.0), ForwardedCommand::MISSING]);
        assert_eq!(w.status(), RunStatus::Rendezvous);
    }

    #[test]
    fn zero_noise_step_moves_by_v_dt_exactly() {
        let mut w = World::new(WorldParams {
            dt_s: 0.5,
            placements: vec![(1, [1.0, 2.0, 3.0])],
            ..params(1)
        });
        w.step(&[go([0.1, -0.1, 0.05], 5.0)]);
        assert_eq!(w.bodies()[0].position, v(1.05, 1.95, 3.025));
        assert_eq!(w.tick(), 1);
    }

    #[test]
    fn noise_is_the_keyed_process_noise() {
        let p = WorldParams {
            noise_km: 0.05,
            placements: vec![(1, [1.0, 2.0, 3.0])],
            ..params(1)
        };
        let mut w = World::new(p.clone());
        w.step(&[go([0.0; 3], 5.0)]);
        w.step(&[go([0.0; 3], 5.0)]);
        let expected = v(1.0, 2.0, 3.0) + noise(&p, 1, 0) + noise(&p, 1, 1);
        assert!((w.bodies()[0].position - expected).length() < 1e-12);
        assert_ne!(noise(&p, 1, 0), DVec3::ZERO);
    }

    #[test]
    fn overspeed_is_scaled_to_exactly_ms_and_counted() {
        let mut w = World::new(WorldParams {
            placements: vec![(1, [0.0; 3])],
            ..params(1)
        });
        w.step(&[go([3.0, 4.0, 0.0], 5.0)]);
        let b = w.bodies()[0];
        assert!((b.position - v(0.12, 0.16, 0.0)).length() < 1e-15);
        assert!((b.position.length() - 0.2).abs() < 1e-15);
        assert_eq!(fixed(&w, 0).overspeed, 1);
        // Huge but finite: no overflow to a zero or NaN step.
        w.step(&[go([1e300, 1e300, 0.0], 5.0)]);
        let b = w.bodies()[0];
        assert!(b.position.is_finite());
        assert_eq!(fixed(&w, 0).overspeed, 2);
        assert!(
            (b.position - v(0.12, 0.16, 0.0) - v(0.2, 0.2, 0.0) / 2f64.sqrt()).length() < 1e-12
        );
    }

    #[test]
    fn exactly_ms_is_not_overspeed() {
        let mut w = World::new(params(1));
        w.step(&[go([0.2, 0.0, 0.0], 5.0)]);
        w.step(&[go([0.12, 0.16, 0.0], 5.0)]);
        assert_eq!(fixed(&w, 0).overspeed, 0);
    }

    #[test]
    fn nan_and_inf_are_zero_velocity_and_counted() {
        let start = v(5.0, 5.0, 5.0);
        let mut w = World::new(WorldParams {
            placements: vec![(1, start.to_array())],
            ..params(1)
        });
        for bad in [
            [f64::NAN, 0.0, 0.0],
            [0.0, f64::INFINITY, 0.0],
            [0.0, 0.0, f64::NEG_INFINITY],
        ] {
            w.step(&[go(bad, 5.0)]);
        }
        let b = w.bodies()[0];
        assert_eq!(b.position, start);
        assert_eq!(fixed(&w, 0).nonfinite, 3);
        assert_eq!(fixed(&w, 0).overspeed, 0);
    }

    #[test]
    fn missing_is_zero_velocity_and_keeps_the_range() {
        let start = v(5.0, 5.0, 5.0);
        let mut w = World::new(WorldParams {
            placements: vec![(1, start.to_array())],
            ..params(1)
        });
        let missing = ForwardedCommand {
            velocity_km_s: [0.2, 0.0, 0.0],
            next_range_km: 20.0,
            ..ForwardedCommand::MISSING
        };
        w.step(&[missing]);
        // A short command slice counts as missing too.
        w.step(&[]);
        let b = w.bodies()[0];
        assert_eq!(b.position, start);
        assert_eq!(b.range_km, 5.0);
        assert!(fixed(&w, 0).is_zero());
    }

    #[test]
    fn the_anchor_moves_only_by_noise_and_ignores_its_command() {
        let p = WorldParams {
            anchor: 1,
            noise_km: 0.05,
            placements: vec![(1, [1.0, 1.0, 1.0])],
            ..params(2)
        };
        let mut w = World::new(p.clone());
        w.step(&[go([f64::NAN, 9.0, 0.0], 40.0), go([0.0; 3], 5.0)]);
        let b = w.bodies()[0];
        assert!((b.position - v(1.0, 1.0, 1.0) - noise(&p, 1, 0)).length() < 1e-12);
        assert_eq!(b.range_km, 5.0);
        assert!(fixed(&w, 0).is_zero());
    }

    #[test]
    fn ranges_are_applied_clamped_and_counted() {
        let mut w = World::new(params(1));
        let range_after = |w: &mut World, r: f64| {
            w.step(&[go([0.0; 3], r)]);
            (w.bodies()[0].range_km, fixed(w, 0).invalid_range)
        };
        assert_eq!(range_after(&mut w, 10.0), (10.0, 0));
        assert_eq!(range_after(&mut w, 50.0), (50.0, 0));
        assert_eq!(range_after(&mut w, 80.0), (50.0, 1));
        assert_eq!(range_after(&mut w, -3.0), (0.0, 2));
        assert_eq!(range_after(&mut w, 7.0), (7.0, 2));
        assert_eq!(range_after(&mut w, f64::NAN), (7.0, 3));
        assert_eq!(range_after(&mut w, f64::INFINITY), (7.0, 4));
    }

    #[test]
    fn a_killed_robot_is_frozen_and_excluded_from_rendezvous() {
        let mut w = World::new(WorldParams {
            noise_km: 0.05,
            placements: vec![(1, [0.0; 3]), (2, [1.0, 0.0, 0.0]), (3, [15.0, 0.0, 0.0])],
            rendezvous_km: 3.0,
            ..params(3)
        });
        assert_eq!(w.status(), RunStatus::Running);
        w.kill(3, DeathCause::Scheduled);
        w.kill(0, DeathCause::Scheduled); // unknown ids are ignored
        w.kill(99, DeathCause::Scheduled);
        assert_eq!(w.status(), RunStatus::Rendezvous);
        let frozen = w.bodies()[2];
        w.step(&[
            go([0.0; 3], 5.0),
            go([0.0; 3], 5.0),
            go([0.2, 0.0, 0.0], 20.0),
        ]);
        assert_eq!(w.bodies()[2], frozen);
        assert_eq!(frozen.death, Some(DeathCause::Scheduled));
    }

    /// Robots 1..=n on the x axis, `gap` km apart, range 5 km, still.
    fn line(n: u32, gap: f64) -> World {
        World::new(WorldParams {
            placements: (1..=n)
                .map(|id| (id, [gap * f64::from(id), 0.0, 0.0]))
                .collect(),
            ..params(n)
        })
    }

    fn hold_still(w: &mut World) {
        let n = w.bodies().len();
        w.step(&vec![go([0.0; 3], 5.0); n]);
    }

    fn dead_by(w: &World) -> Vec<(u32, Option<DeathCause>)> {
        (1..)
            .zip(w.bodies().iter().map(|b| b.death))
            .filter(|(_, d)| d.is_some())
            .collect()
    }

    fn area_at(tick: u64, center_km: [f64; 3], radius_km: f64) -> FailureSpec {
        FailureSpec {
            center_km,
            radius_km,
            ..FailureSpec::new(tick, FailureKind::Area)
        }
    }

    #[test]
    fn an_area_kill_destroys_every_live_robot_in_its_sphere_at_its_tick() {
        let mut w = line(6, 2.0);
        let failures = [area_at(1, [6.0, 0.0, 0.0], 2.0)];
        w.apply_failures(&failures);
        assert!(dead_by(&w).is_empty(), "not before its tick");
        hold_still(&mut w);
        w.apply_failures(&failures);
        let area = Some(DeathCause::Area);
        assert_eq!(dead_by(&w), [(2, area), (3, area), (4, area)]);
    }

    #[test]
    fn an_area_kill_on_a_random_robot_is_centred_on_a_live_one_by_the_seed() {
        let run = |seed| {
            let mut w = World::new(WorldParams {
                seed,
                ..line(8, 3.0).params().clone()
            });
            w.kill(4, DeathCause::Scheduled);
            let failures = [FailureSpec {
                center: AreaCenter::RandomRobot as u32,
                ..area_at(0, [0.0; 3], 3.0)
            }];
            w.apply_failures(&failures);
            dead_by(&w)
        };
        let mut centres = std::collections::BTreeSet::new();
        for seed in 0..40 {
            let dead = run(seed);
            assert_eq!(dead, run(seed));
            let area: Vec<u32> = dead
                .iter()
                .filter(|(_, d)| *d == Some(DeathCause::Area))
                .map(|&(id, _)| id)
                .collect();
            // The centre robot and its live neighbours 3 km away, no more.
            assert!((1..=3).contains(&area.len()), "{area:?}");
            assert!(
                area.windows(2)
                    .all(|w| w[1] == w[0] + 1 || w[1] == w[0] + 2)
            );
            centres.insert(area.clone());
        }
        assert!(centres.len() > 3, "the centre varies with the seed");
    }

    #[test]
    fn the_repeated_adversary_kills_one_cut_vertex_a_tick_up_to_its_count() {
        // A path 1-2-...-7: every inner robot is a cut vertex.
        let mut w = line(7, 4.0);
        let failures = [FailureSpec {
            repeat: 1,
            count: 3,
            ..FailureSpec::new(2, FailureKind::CutVertex)
        }];
        let mut deaths_by_tick = Vec::new();
        for _ in 0..8 {
            assert_eq!(w.apply_failures(&failures), 0);
            deaths_by_tick.push(dead_by(&w).len());
            hold_still(&mut w);
        }
        assert_eq!(deaths_by_tick, [0, 0, 1, 2, 3, 3, 3, 3]);
        for (id, cause) in dead_by(&w) {
            assert!((2..=6).contains(&id));
            assert_eq!(cause, Some(DeathCause::CutVertex));
        }
    }

    #[test]
    fn the_adversary_waits_for_a_cut_vertex() {
        // Three robots all within range of each other: no cut vertex until
        // the third is killed by id.
        let mut w = line(3, 2.0);
        let failures = [
            FailureSpec {
                repeat: 1,
                count: 5,
                ..FailureSpec::new(0, FailureKind::CutVertex)
            },
            FailureSpec {
                target: 3,
                ..FailureSpec::new(0, FailureKind::Robot)
            },
        ];
        w.apply_failures(&failures);
        assert_eq!(dead_by(&w), [(3, Some(DeathCause::Scheduled))]);
        hold_still(&mut w);
        w.apply_failures(&failures);
        assert_eq!(
            dead_by(&w).len(),
            1,
            "two robots left: none is a cut vertex"
        );
    }

    #[test]
    fn a_jam_silences_the_robots_inside_while_it_lasts_and_kills_nobody() {
        let mut w = line(4, 2.0);
        let failures = [FailureSpec {
            until_tick: 3,
            center_km: [2.0, 0.0, 0.0],
            radius_km: 2.5,
            ..FailureSpec::new(1, FailureKind::Jam)
        }];
        let mut jammed = Vec::new();
        for _ in 0..5 {
            w.apply_failures(&failures);
            jammed.push((0..4).map(|i| w.state(i).jammed).collect::<Vec<_>>());
            hold_still(&mut w);
        }
        let on = vec![1, 1, 0, 0];
        let off = vec![0; 4];
        assert_eq!(jammed, [off.clone(), on.clone(), on, off.clone(), off]);
        assert!(dead_by(&w).is_empty());
    }

    fn late() -> ForwardedCommand {
        ForwardedCommand::without_command(CommandStatus::Late)
    }

    #[test]
    fn a_late_robot_under_zero_stays_and_keeps_its_range() {
        let mut w = World::new(WorldParams {
            placements: vec![(1, [1.0, 1.0, 1.0])],
            ..params(1)
        });
        w.step(&[go([0.1, 0.0, 0.0], 10.0)]);
        let before = w.bodies()[0];
        w.step(&[late()]);
        w.step(&[late()]);
        assert_eq!(w.bodies()[0], before);
        assert_eq!(w.state(0).missed_ticks, 2);
    }

    #[test]
    fn a_late_robot_under_hold_moves_as_last_time() {
        let mut w = World::new(WorldParams {
            placements: vec![(1, [1.0, 1.0, 1.0])],
            late_policy: LatePolicy::Hold,
            ..params(1)
        });
        // An over-speed command is held as the world applied it, once
        // corrected.
        w.step(&[go([0.4, 0.0, 0.0], 10.0)]);
        w.step(&[late()]);
        w.step(&[late()]);
        let b = w.bodies()[0];
        assert!((b.position - v(1.6, 1.0, 1.0)).length() < 1e-12, "{b:?}");
        assert_eq!(b.range_km, 10.0);
        assert_eq!(fixed(&w, 0).overspeed, 1, "counted once");
        assert_eq!(w.state(0).missed_ticks, 2);
        // Late commands and latencies are carried to the frame.
        let mut command = go([0.0; 3], 10.0);
        command.late = 2;
        command.latency_us = 150;
        command.late_latency_us = 1_200_000;
        w.step(&[command]);
        let s = w.state(0);
        assert_eq!(
            (s.late_commands, s.latency_us, s.late_latency_us),
            (2, 150, 1_200_000)
        );
    }

    #[test]
    fn the_frame_carries_the_velocity_each_robot_was_moved_with_after_corrections() {
        let mut w = World::new(WorldParams {
            anchor: 4,
            late_policy: LatePolicy::Hold,
            ..params(5)
        });
        let velocity =
            |w: &World| -> Vec<[f64; 3]> { (0..5).map(|i| w.state(i).velocity_km_s).collect() };
        assert_eq!(velocity(&w), vec![[0.0; 3]; 5], "tick 0 came by no step");
        let before: Vec<DVec3> = w.bodies().iter().map(|b| b.position).collect();
        w.step(&[
            go([0.1, -0.05, 0.02], 5.0),
            go([f64::NAN, 0.1, 0.0], 5.0),
            go([0.4, 0.0, 0.0], 5.0),
            go([0.1, 0.1, 0.1], 5.0),
            ForwardedCommand::without_command(CommandStatus::TimedOut),
        ]);
        assert_eq!(
            velocity(&w),
            vec![
                [0.1, -0.05, 0.02],
                [0.0; 3],
                [0.2, 0.0, 0.0],
                [0.0; 3],
                [0.0; 3]
            ],
            "as applied: NaN as zero, over-speed scaled, the anchor and the destroyed still"
        );
        // Without noise the step is exactly u(k) + v·dt.
        for (i, b) in w.bodies().iter().enumerate() {
            assert_eq!(
                b.position,
                before[i] + w.state(i).velocity() * 1.0,
                "robot {}",
                i + 1
            );
        }
        // Held: the velocity applied again; a dead robot moves no more.
        w.step(&[late(), late(), late(), late(), late()]);
        assert_eq!(velocity(&w)[2], [0.2, 0.0, 0.0]);
        assert_eq!(velocity(&w)[4], [0.0; 3]);
        w.kill(3, DeathCause::Scheduled);
        w.step(&[late(), late(), late(), late(), late()]);
        assert_eq!(velocity(&w)[2], [0.0; 3], "killed before the step");
    }

    #[test]
    fn an_overflowing_state_is_found_naming_robot_tick_and_quantity() {
        let mut p = params(3);
        p.noise_km = 1e308;
        let mut w = World::new(p);
        assert_eq!(w.nonfinite(), None, "tick 0 is finite");
        let mut found = None;
        for _ in 0..10 {
            hold_still(&mut w);
            found = w.nonfinite();
            if found.is_some() {
                break;
            }
        }
        let bad = found.expect("noise of 1e308 km overflows within 10 ticks");
        assert!(!bad.value.is_finite());
        assert!((1..=3).contains(&bad.robot));
        assert_eq!(bad.tick, w.tick());
        assert!(bad.quantity.starts_with("position "), "{bad:?}");
        let shown = bad.to_string();
        for needle in [
            format!("robot {}", bad.robot),
            bad.quantity.to_owned(),
            format!("tick {}", bad.tick),
        ] {
            assert!(shown.contains(&needle), "{shown}");
        }
    }

    #[test]
    fn states_mirror_the_bodies_and_corrections() {
        let mut w = World::new(params(3));
        w.kill(2, DeathCause::Scheduled);
        w.step(&[go([f64::NAN; 3], 60.0); 3]);
        for (i, b) in w.bodies().iter().enumerate() {
            let s = w.state(i);
            assert_eq!(s.body(), *b);
            assert_eq!(s.corrections(), fixed(&w, i));
        }
        assert_eq!((w.state(0).alive, w.state(1).alive), (1, 0));
        assert_eq!(w.state(1).death_cause, DeathCause::Scheduled.code());
        let c = fixed(&w, 0);
        assert_eq!((c.nonfinite, c.invalid_range), (1, 1));
    }

    #[test]
    fn same_params_and_commands_give_identical_runs() {
        let p = WorldParams {
            noise_km: 0.05,
            anchor: 1,
            ..params(6)
        };
        let run = || {
            let mut w = World::new(p.clone());
            for k in 0..20 {
                let commands: Vec<_> = (0..6)
                    .map(|i| go([0.05 * i as f64, -0.01 * k as f64, 0.3], 5.0 + k as f64))
                    .collect();
                w.step(&commands);
            }
            w.bodies().to_vec()
        };
        assert_eq!(run(), run());
    }

    #[test]
    fn a_planar_world_keeps_every_z_and_moves_x_and_y_as_in_3d() {
        let solid = WorldParams {
            noise_km: 0.05,
            anchor: 1,
            placements: vec![(3, [4.0, 5.0, 7.25])],
            ..params(5)
        };
        let flat = WorldParams {
            planar: true,
            ..solid.clone()
        };
        // The same draw's x and y; drawn robots at z = 0, the placed one at its z.
        let (a, b) = (initial_positions(&solid), initial_positions(&flat));
        for (i, (a, b)) in a.iter().zip(&b).enumerate() {
            assert_eq!((a.x, a.y), (b.x, b.y), "robot {}", i + 1);
            assert_eq!(b.z, if i == 2 { 7.25 } else { 0.0 }, "robot {}", i + 1);
        }
        let (mut w3, mut w2) = (World::new(solid), World::new(flat));
        let start: Vec<f64> = w2.bodies().iter().map(|b| b.position.z).collect();
        for k in 0..30 {
            // Within Ms in x-y either way; z asked for, and a NaN z too.
            let vz = if k % 7 == 3 { f64::NAN } else { 0.15 };
            let planar: Vec<_> = (0..5)
                .map(|i| go([0.1, -0.02 * i as f64, vz], 5.0))
                .collect();
            let level: Vec<_> = (0..5)
                .map(|i| go([0.1, -0.02 * i as f64, 0.0], 5.0))
                .collect();
            w2.step(&planar);
            w3.step(&level);
            for (i, (b2, b3)) in w2.bodies().iter().zip(w3.bodies()).enumerate() {
                assert_eq!(b2.position.z, start[i], "tick {k}, robot {}", i + 1);
                assert_eq!(
                    (b2.position.x, b2.position.y),
                    (b3.position.x, b3.position.y),
                    "tick {k}, robot {}",
                    i + 1
                );
            }
        }
        // A z the robot may not use is no correction of its command.
        assert!((0..5).all(|i| fixed(&w2, i).is_zero()));
    }

    #[test]
    fn a_planar_command_is_held_to_ms_in_x_and_y_alone() {
        let mut w = World::new(WorldParams {
            planar: true,
            placements: vec![(1, [1.0, 1.0, 1.0])],
            ..params(1)
        });
        w.step(&[go([0.2, 0.0, 3.0], 5.0)]);
        assert_eq!(w.bodies()[0].position, v(1.2, 1.0, 1.0));
        assert_eq!(fixed(&w, 0).overspeed, 0);
        w.step(&[go([0.0, 0.4, 3.0], 5.0)]);
        assert!((w.bodies()[0].position - v(1.2, 1.2, 1.0)).length() < 1e-12);
        assert_eq!(fixed(&w, 0).overspeed, 1);
    }

    fn component() -> impl Strategy<Value = f64> {
        prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(f64::NEG_INFINITY),
            Just(f64::MAX),
            -1e300f64..1e300,
            -1.0f64..1.0,
        ]
    }

    proptest! {
        #[test]
        fn positions_stay_finite_and_steps_stay_within_ms_dt(
            commands in prop::collection::vec(
                (prop::array::uniform3(component()), component(), any::<bool>()),
                1..8,
            ),
            dt in 0.01f64..5.0,
            speed in 0.0f64..2.0,
            noise_km in 0.0f64..0.5,
            anchor in 0u32..4,
        ) {
            let p = WorldParams {
                robots: 3,
                dt_s: dt,
                max_speed_km_s: speed,
                noise_km,
                anchor,
                ..params(3)
            };
            let mut w = World::new(p.clone());
            for (tick, (velocity, range, received)) in commands.into_iter().enumerate() {
                let command = if received {
                    go(velocity, range)
                } else {
                    ForwardedCommand::MISSING
                };
                let before: Vec<DVec3> = w.bodies().iter().map(|b| b.position).collect();
                w.step(&[command; 3]);
                for (i, b) in w.bodies().iter().enumerate() {
                    prop_assert!(b.position.is_finite());
                    prop_assert!(b.range_km.is_finite());
                    prop_assert!((0.0..=p.max_range_km).contains(&b.range_km));
                    let moved = b.position - before[i] - noise(&p, i as u32 + 1, tick as u64);
                    prop_assert!(moved.length() <= speed * dt * (1.0 + 1e-9) + 1e-9);
                }
            }
        }
    }
}

//! The ground truth of a run as a pure step (MODEL.md "World" and "One step
//! k"): positions, radar ranges and liveness of every robot, moved by the
//! commands the radar gathered plus process noise.
//!
//! The world trusts nothing it is sent: a missing command is zero velocity, a
//! non-finite one is zero velocity, a too-fast one is scaled down to Ms, and
//! a range outside [0, S_u] is clamped. Each correction is counted per robot,
//! so a misbehaving agent is visible in the frames instead of poisoning the
//! run with NaN.

use glam::DVec3;
use rand::RngExt;
use swarm_protocol::streams::{Purpose, gaussian3, stream};
use swarm_protocol::{
    BodyState, CommandStatus, DeathCause, FailureKind, FailureSpec, ForwardedCommand, RunStatus,
};

/// Relative slack on the speed bound, so that a command of exactly Ms that
/// picked up rounding on its way is not counted as over-speed.
const SPEED_TOLERANCE: f64 = 1e-12;

/// Everything the world needs to know about a run.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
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
}

impl WorldParams {
    /// T/dt: the last tick at which the rendezvous test runs.
    pub fn horizon_ticks(&self) -> u64 {
        (self.max_time_s / self.dt_s).round() as u64
    }
}

/// Initial positions, index = id − 1: placed robots at their placement,
/// others uniform in [0, workspace_km]^3 drawn from stream(seed,
/// InitialPosition, id, 0, 0). One stream per robot, so placing robot 3 by
/// hand does not move robot 4.
pub fn initial_positions(params: &WorldParams) -> Vec<DVec3> {
    (1..=params.robots)
        .map(|id| {
            if let Some((_, p)) = params.placements.iter().find(|(pid, _)| *pid == id) {
                return DVec3::from_array(*p);
            }
            let mut rng = stream(params.seed, Purpose::InitialPosition, id, 0, 0);
            let unit: [f64; 3] = [rng.random(), rng.random(), rng.random()];
            DVec3::from_array(unit) * params.workspace_km
        })
        .collect()
}

/// Whether every pair of the points is closer than `delta_km`. Generic over
/// a cloneable iterator so the world can test its live bodies without
/// collecting them.
fn all_pairs_closer(points: impl Iterator<Item = DVec3> + Clone, delta_km: f64) -> bool {
    points
        .clone()
        .enumerate()
        .all(|(k, a)| points.clone().skip(k + 1).all(|b| a.distance(b) < delta_km))
}

/// True when all pairwise distances among the given positions are < delta
/// (vacuously true for 0 or 1 robots).
pub fn rendezvous_reached(positions: &[DVec3], delta_km: f64) -> bool {
    all_pairs_closer(positions.iter().copied(), delta_km)
}

/// One robot's true state, and the running counts of the commands the world
/// had to correct.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Body {
    pub position: DVec3,
    /// S_i(k).
    pub range_km: f64,
    pub alive: bool,
    pub nonfinite_commands: u32,
    pub overspeed_commands: u32,
    pub invalid_range_commands: u32,
    pub wrong_tick_commands: u32,
    pub flood_commands: u32,
    /// Why it is dead ([`DeathCause::Alive`] while it is not).
    pub death_cause: DeathCause,
}

impl From<&Body> for BodyState {
    fn from(body: &Body) -> Self {
        BodyState {
            position_km: body.position.to_array(),
            range_km: body.range_km,
            alive: u32::from(body.alive),
            nonfinite_commands: body.nonfinite_commands,
            overspeed_commands: body.overspeed_commands,
            invalid_range_commands: body.invalid_range_commands,
            wrong_tick_commands: body.wrong_tick_commands,
            flood_commands: body.flood_commands,
            death_cause: body.death_cause as u32,
            _reserved: 0,
        }
    }
}

impl Body {
    fn destroy(&mut self, cause: DeathCause) {
        self.alive = false;
        self.death_cause = cause;
    }

    /// A live robot at `position` with range `range_km` and clean counters.
    pub fn new(position: DVec3, range_km: f64) -> Self {
        Self {
            position,
            range_km,
            alive: true,
            nonfinite_commands: 0,
            overspeed_commands: 0,
            invalid_range_commands: 0,
            wrong_tick_commands: 0,
            flood_commands: 0,
            death_cause: DeathCause::Alive,
        }
    }

    /// The velocity the world applies for `command`: zero when missing or
    /// non-finite, scaled down to `max_speed` when too fast.
    fn accept_velocity(&mut self, command: &ForwardedCommand, max_speed: f64) -> DVec3 {
        if !command.is_received() {
            return DVec3::ZERO;
        }
        let v = DVec3::from_array(command.velocity_km_s);
        if !v.is_finite() {
            self.nonfinite_commands += 1;
            return DVec3::ZERO;
        }
        if v.length() > max_speed * (1.0 + SPEED_TOLERANCE) {
            self.overspeed_commands += 1;
            // Divided by the largest component first: ‖v‖ of a finite but
            // huge v overflows to infinity.
            return (v / v.abs().max_element()).normalize() * max_speed;
        }
        v
    }

    /// S_i(k+1) from `command`: clamped to [0, max_range]; a non-finite
    /// request keeps the current range; a missing command changes nothing.
    fn accept_range(&mut self, command: &ForwardedCommand, max_range: f64) {
        if !command.is_received() {
            return;
        }
        let requested = command.next_range_km;
        if !requested.is_finite() {
            self.invalid_range_commands += 1;
            return;
        }
        let clamped = requested.max(0.0).min(max_range);
        if clamped != requested {
            self.invalid_range_commands += 1;
        }
        self.range_km = clamped;
    }
}

/// The world of one run at tick k.
#[derive(Debug, Clone)]
pub struct World {
    params: WorldParams,
    tick: u64,
    bodies: Vec<Body>,
}

impl World {
    /// Tick 0: positions from [`initial_positions`], every range S_i(0),
    /// everyone alive.
    pub fn new(params: WorldParams) -> World {
        let bodies = initial_positions(&params)
            .into_iter()
            .map(|position| Body::new(position, params.initial_range_km))
            .collect();
        World {
            params,
            tick: 0,
            bodies,
        }
    }

    pub fn params(&self) -> &WorldParams {
        &self.params
    }

    pub fn tick(&self) -> u64 {
        self.tick
    }

    /// Index = id − 1.
    pub fn bodies(&self) -> &[Body] {
        &self.bodies
    }

    /// MODEL.md step 0 at the current tick: Rendezvous if the live robots
    /// meet; else Horizon if tick >= horizon_ticks; else Running.
    pub fn status(&self) -> RunStatus {
        let live = self.bodies.iter().filter(|b| b.alive).map(|b| b.position);
        if all_pairs_closer(live, self.params.rendezvous_km) {
            RunStatus::Rendezvous
        } else if self.tick >= self.params.horizon_ticks() {
            RunStatus::Horizon
        } else {
            RunStatus::Running
        }
    }

    /// Steps k → k+1 with one command per robot (index = id − 1). A robot
    /// without an entry in `commands` is treated as missing.
    pub fn step(&mut self, commands: &[ForwardedCommand]) {
        let p = &self.params;
        for (index, body) in self.bodies.iter_mut().enumerate() {
            if !body.alive {
                continue;
            }
            let id = index as u32 + 1;
            let command = commands
                .get(index)
                .copied()
                .unwrap_or(ForwardedCommand::MISSING);
            body.wrong_tick_commands += command.wrong_tick;
            body.flood_commands += command.extra;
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
                _ => {}
            }
            // The anchor's command is ignored altogether (MODEL.md: it runs
            // no controller), but the world's noise still moves it (eq. 10).
            let velocity = if id == p.anchor {
                DVec3::ZERO
            } else {
                let v = body.accept_velocity(&command, p.max_speed_km_s);
                body.accept_range(&command, p.max_range_km);
                v
            };
            let mut rng = stream(p.seed, Purpose::ProcessNoise, id, 0, self.tick);
            let noise = DVec3::from_array(gaussian3(&mut rng, p.noise_km));
            body.position += velocity * p.dt_s + noise;
        }
        self.tick += 1;
    }

    /// Marks robot `id` destroyed: it no longer moves, is no longer detected
    /// and no longer counts for rendezvous. Unknown ids are ignored.
    pub fn kill(&mut self, id: u32, cause: DeathCause) {
        if let Some(body) = (id as usize)
            .checked_sub(1)
            .and_then(|i| self.bodies.get_mut(i))
            && body.alive
        {
            body.destroy(cause);
        }
    }

    /// Applies the failures scheduled for the current tick, at its start
    /// (before the rendezvous test): victims are chosen from the true graph
    /// and the seed alone, so a lockstep run kills the same robots every
    /// time. Returns how many cut-vertex kills found no cut vertex.
    pub fn apply_failures(&mut self, failures: &[FailureSpec]) -> u32 {
        let (seed, tick) = (self.params.seed, self.tick);
        let mut no_cut_vertex = 0;
        for f in failures.iter().filter(|f| f.tick == tick) {
            match f.kind() {
                Some(FailureKind::Robot) => self.kill(f.target, DeathCause::Scheduled),
                Some(FailureKind::CutVertex) => {
                    match crate::graph::choose_cut_vertex(&self.bodies, seed, tick) {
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
                None => {}
            }
        }
        no_cut_vertex
    }

    fn kill_random(&mut self, count: usize, cause: DeathCause) {
        let alive: Vec<bool> = self.bodies.iter().map(|b| b.alive).collect();
        for index in crate::graph::choose_random(&alive, count, self.params.seed, self.tick, &[]) {
            self.kill(index as u32 + 1, cause);
        }
    }

    /// Writes the frame payload, one [`BodyState`] per robot, into `out`
    /// (which should be as long as there are robots; extra entries on either
    /// side are left alone).
    pub fn write_states(&self, out: &mut [BodyState]) {
        for (state, body) in out.iter_mut().zip(&self.bodies) {
            *state = BodyState::from(body);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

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
    fn horizon_is_t_over_dt() {
        assert_eq!(params(1).horizon_ticks(), 300);
        let p = WorldParams {
            dt_s: 0.1,
            max_time_s: 30.0,
            ..params(1)
        };
        assert_eq!(p.horizon_ticks(), 300);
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
    fn rendezvous_needs_every_pair_strictly_closer_than_delta() {
        assert!(rendezvous_reached(&[], 3.0));
        assert!(rendezvous_reached(&[v(1.0, 2.0, 3.0)], 3.0));
        assert!(rendezvous_reached(
            &[v(0.0, 0.0, 0.0), v(2.9, 0.0, 0.0), v(1.0, 1.0, 1.0)],
            3.0
        ));
        assert!(!rendezvous_reached(
            &[v(0.0, 0.0, 0.0), v(3.0, 0.0, 0.0)],
            3.0
        ));
        // Each is within δ of the middle one, but the ends are not.
        assert!(!rendezvous_reached(
            &[v(0.0, 0.0, 0.0), v(2.0, 0.0, 0.0), v(4.0, 0.0, 0.0)],
            3.0
        ));
    }

    #[test]
    fn new_world_starts_at_tick_zero_with_initial_ranges() {
        let w = World::new(params(4));
        assert_eq!(w.tick(), 0);
        assert_eq!(w.bodies().len(), 4);
        for b in w.bodies() {
            assert!(b.alive);
            assert_eq!(b.range_km, 5.0);
            assert_eq!(
                (
                    b.nonfinite_commands,
                    b.overspeed_commands,
                    b.invalid_range_commands
                ),
                (0, 0, 0)
            );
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
        assert_eq!(b.overspeed_commands, 1);
        // Huge but finite: no overflow to a zero or NaN step.
        w.step(&[go([1e300, 1e300, 0.0], 5.0)]);
        let b = w.bodies()[0];
        assert!(b.position.is_finite());
        assert_eq!(b.overspeed_commands, 2);
        assert!(
            (b.position - v(0.12, 0.16, 0.0) - v(0.2, 0.2, 0.0) / 2f64.sqrt()).length() < 1e-12
        );
    }

    #[test]
    fn exactly_ms_is_not_overspeed() {
        let mut w = World::new(params(1));
        w.step(&[go([0.2, 0.0, 0.0], 5.0)]);
        w.step(&[go([0.12, 0.16, 0.0], 5.0)]);
        assert_eq!(w.bodies()[0].overspeed_commands, 0);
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
        assert_eq!(b.nonfinite_commands, 3);
        assert_eq!(b.overspeed_commands, 0);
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
        assert_eq!(
            (
                b.nonfinite_commands,
                b.overspeed_commands,
                b.invalid_range_commands
            ),
            (0, 0, 0)
        );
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
        assert_eq!(
            (
                b.nonfinite_commands,
                b.overspeed_commands,
                b.invalid_range_commands
            ),
            (0, 0, 0)
        );
    }

    #[test]
    fn ranges_are_applied_clamped_and_counted() {
        let mut w = World::new(params(1));
        let range_after = |w: &mut World, r: f64| {
            w.step(&[go([0.0; 3], r)]);
            let b = w.bodies()[0];
            (b.range_km, b.invalid_range_commands)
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
        assert!(!frozen.alive);
    }

    #[test]
    fn states_mirror_the_bodies() {
        let mut w = World::new(params(3));
        w.kill(2, DeathCause::Scheduled);
        w.step(&[go([f64::NAN; 3], 60.0); 3]);
        let mut out = [BodyState {
            position_km: [0.0; 3],
            range_km: 0.0,
            alive: 7,
            ..BodyState::default()
        }; 3];
        w.write_states(&mut out);
        for (s, b) in out.iter().zip(w.bodies()) {
            assert_eq!(s.position_km, b.position.to_array());
            assert_eq!(s.range_km, b.range_km);
            assert_eq!(s.is_alive(), b.alive);
            assert_eq!(s.nonfinite_commands, b.nonfinite_commands);
            assert_eq!(s.invalid_range_commands, b.invalid_range_commands);
        }
        assert_eq!((out[0].alive, out[1].alive), (1, 0));
        assert_eq!(
            (out[0].nonfinite_commands, out[0].invalid_range_commands),
            (1, 1)
        );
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

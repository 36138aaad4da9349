//! Steering a running run: the world takes the orchestrator's requests at a
//! tick boundary (before the tick's failures are applied and its frame is
//! published), decides the tick each takes effect at, and answers each.
//!
//! Interventions are appended to the run's failure schedule exactly as a
//! scenario's `[[failure]]` and `[[jam]]` would be, after them and in the
//! order asked, so a scenario written from them gives the same run.

use iceoryx2::port::listener::Listener;
use swarm_model::horizon_ticks;
use swarm_protocol::services::{Ipc, MAX_FAILURES, SteerSubscriber, SteeredPublisher};
use swarm_protocol::wait::wait;
use swarm_protocol::world_to_all::monotonic_ns;
use swarm_protocol::{
    AreaCenter, CENTER_ON_TARGET, FailureKind, FailureSpec, Services, Steer, SteerAction,
    SteerOutcome, Steered,
};

use crate::server::{POLL, TickDriver, WorldError, failed, sleep_until};
use crate::world::World;

/// The world's ends of `run/steer` and `run/steered`.
pub struct SteerPorts {
    requests: SteerSubscriber,
    answers: SteeredPublisher,
}

impl SteerPorts {
    pub fn new(services: &Services) -> Result<Self, WorldError> {
        Ok(Self {
            requests: services.steer_subscriber()?,
            answers: services.steered_publisher()?,
        })
    }

    fn answer(&self, answer: Steered) -> Result<(), WorldError> {
        self.answers
            .send_copy(answer)
            .map(drop)
            .map_err(|e| failed("answering a steering request", e))
    }
}

/// One run's steering state.
pub struct Steering {
    run: u64,
    lockstep: bool,
    paused: bool,
    /// Ticks a step still runs before holding again.
    step: Option<u32>,
    /// Lockstep pacing: the least time between two ticks (0: none), and
    /// when the next may go.
    pace_ns: u64,
    next_ns: u64,
    /// Jams started here: the request's seq and the failure's index.
    jams: Vec<(u64, usize)>,
    /// Kills applied at this boundary, answered once they are done.
    kills: Vec<Steered>,
    stop: bool,
}

impl Steering {
    pub fn new(run: u64, lockstep: bool) -> Self {
        Self {
            run,
            lockstep,
            paused: false,
            step: None,
            pace_ns: 0,
            next_ns: 0,
            jams: Vec::new(),
            kills: Vec::new(),
            stop: false,
        }
    }

    /// At the boundary before `world.tick()`: takes every waiting request
    /// and, while paused, holds (shifting a realtime schedule by the
    /// hold); a stop makes this tick the run's last.
    pub fn at_boundary(
        &mut self,
        ports: &SteerPorts,
        control: &Listener<Ipc>,
        world: &mut World,
        failures: &mut Vec<FailureSpec>,
        driver: &mut dyn TickDriver,
    ) -> Result<(), WorldError> {
        // Read the clock only when holding: this runs every tick.
        let mut held_from = None;
        loop {
            while let Some(sample) = ports
                .requests
                .receive()
                .map_err(|e| failed("receiving a steering request", e))?
            {
                let request = *sample.payload();
                if request.run == self.run {
                    self.take(ports, request, world, failures)?;
                }
            }
            if self.stop {
                break;
            }
            match self.step {
                Some(left) if left > 0 => {
                    self.step = Some(left - 1);
                    break;
                }
                // The step is done: holding again.
                Some(_) => self.step = None,
                None => {}
            }
            if !self.paused {
                break;
            }
            held_from.get_or_insert_with(monotonic_ns);
            let _ = wait(control, POLL, |_| {});
        }
        if let Some(from) = held_from {
            driver.shift(monotonic_ns() - from);
        }
        if self.pace_ns > 0 {
            sleep_until(self.next_ns);
            self.next_ns = monotonic_ns() + self.pace_ns;
        }
        Ok(())
    }

    /// After the boundary's failures were applied: answers its kills with
    /// the robots destroyed at this tick (`alive_before` was taken before).
    pub fn after_failures(
        &mut self,
        ports: &SteerPorts,
        world: &World,
        alive_before: &[bool],
    ) -> Result<(), WorldError> {
        if self.kills.is_empty() {
            return Ok(());
        }
        let destroyed: Vec<u32> = world
            .bodies()
            .iter()
            .zip(alive_before)
            .enumerate()
            .filter(|(_, (body, was))| **was && !body.is_alive())
            .map(|(index, _)| index as u32 + 1)
            .collect();
        for mut answer in self.kills.drain(..) {
            answer.destroyed = destroyed.len() as u32;
            answer.first_destroyed = destroyed.first().copied().unwrap_or(0);
            ports.answer(answer)?;
        }
        Ok(())
    }

    /// Whether kills are waiting to be answered (the caller then keeps
    /// who was alive before the failures).
    pub fn has_kills(&self) -> bool {
        !self.kills.is_empty()
    }

    fn answer(&self, seq: u64, tick: u64, outcome: SteerOutcome) -> Steered {
        Steered {
            run: self.run,
            seq,
            tick,
            at_ns: monotonic_ns(),
            outcome: outcome as u32,
            ..Steered::default()
        }
    }

    fn take(
        &mut self,
        ports: &SteerPorts,
        request: Steer,
        world: &mut World,
        failures: &mut Vec<FailureSpec>,
    ) -> Result<(), WorldError> {
        let tick = world.tick();
        let outcome = match request.action() {
            None => SteerOutcome::Malformed,
            Some(SteerAction::Pause) => {
                self.paused = true;
                self.step = None;
                SteerOutcome::Applied
            }
            Some(SteerAction::Resume) => {
                self.paused = false;
                self.step = None;
                SteerOutcome::Applied
            }
            Some(SteerAction::Step) if !self.lockstep => SteerOutcome::NotLockstep,
            Some(SteerAction::Step) if !self.paused || self.step.is_some() => {
                SteerOutcome::NotPaused
            }
            Some(SteerAction::Step) => {
                self.step = Some(request.count.max(1));
                SteerOutcome::Applied
            }
            Some(SteerAction::Pace) if !self.lockstep => SteerOutcome::NotLockstep,
            Some(SteerAction::Pace) => {
                let rate = request.rate_hz;
                self.pace_ns = if rate > 0.0 && rate.is_finite() {
                    (1e9 / rate) as u64
                } else {
                    0
                };
                self.next_ns = monotonic_ns();
                SteerOutcome::Applied
            }
            Some(SteerAction::Stop) => {
                self.stop = true;
                world.end_here();
                // Nothing covers the last tick that a scenario ending here
                // would not.
                for f in failures.iter_mut() {
                    f.until_tick = f.until_tick.min(tick);
                }
                SteerOutcome::Applied
            }
            Some(SteerAction::EndJam) => {
                match self.jams.iter().find(|(s, _)| *s == request.jam_seq) {
                    Some(&(_, index)) if failures[index].until_tick > tick => {
                        failures[index].until_tick = tick;
                        SteerOutcome::Applied
                    }
                    _ => SteerOutcome::NoSuchJam,
                }
            }
            Some(SteerAction::Fail) => {
                return self.fail(ports, request, world, failures);
            }
        };
        ports.answer(self.answer(request.seq, tick, outcome))
    }

    /// A kill or a jam, appended to the schedule at this tick.
    fn fail(
        &mut self,
        ports: &SteerPorts,
        request: Steer,
        world: &World,
        failures: &mut Vec<FailureSpec>,
    ) -> Result<(), WorldError> {
        let tick = world.tick();
        let refuse = |outcome| ports.answer(self.answer(request.seq, tick, outcome));
        let alive = |id: u32| {
            id >= 1
                && world
                    .bodies()
                    .get(id as usize - 1)
                    .is_some_and(|b| b.is_alive())
        };
        if failures.len() >= MAX_FAILURES {
            return refuse(SteerOutcome::TooManyFailures);
        }
        let mut spec = FailureSpec::new(tick, FailureKind::Robot);
        spec.kind = request.kind;
        let Some(kind) = spec.kind() else {
            return refuse(SteerOutcome::Malformed);
        };
        spec.count = request.count.max(1);
        spec.radius_km = request.radius_km;
        spec.center_km = request.center_km;
        match kind {
            FailureKind::Robot if !alive(request.target) => {
                return refuse(SteerOutcome::RobotDead);
            }
            FailureKind::Robot => spec.target = request.target,
            FailureKind::Area if request.center == CENTER_ON_TARGET => {
                if !alive(request.target) {
                    return refuse(SteerOutcome::RobotDead);
                }
                let p = world.bodies()[request.target as usize - 1].position;
                spec.center_km = p.to_array();
            }
            FailureKind::Area if request.center == AreaCenter::RandomRobot as u32 => {
                spec.center = AreaCenter::RandomRobot as u32;
            }
            FailureKind::Jam => {
                let p = world.params();
                spec.until_tick = horizon_ticks(p.max_time_s, p.dt_s);
                self.jams.push((request.seq, failures.len()));
            }
            _ => {}
        }
        failures.push(spec);
        let mut answer = self.answer(request.seq, tick, SteerOutcome::Applied);
        answer.center_km = spec.center_km;
        // A held world answers a kill at once: it takes effect when the
        // run goes on, and who it destroys is not known before.
        let held = self.paused && self.step.is_none();
        match kind {
            FailureKind::Jam => ports.answer(answer),
            _ if held => {
                answer.destroyed = Steered::NOT_YET;
                ports.answer(answer)
            }
            _ => {
                self.kills.push(answer);
                Ok(())
            }
        }
    }
}

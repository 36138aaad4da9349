//! The ranges every scenario value must lie in.

use super::error::{ensure, non_negative, positive};
use super::{
    MAX_DISTANCE_KM, MAX_HORIZON_TICKS, MAX_LAMBDA_STEPS, MAX_ROBOTS, MAX_SPEED_KM_S,
    MAX_TICK_PERIOD_S, MAX_TIME_S, Scenario, ScenarioError,
};

/// A refusal of `value` at `key` above `max` (in `unit`), the bound of its
/// family of quantities.
pub(super) fn at_most(key: &str, value: f64, max: f64, unit: &str) -> Result<(), ScenarioError> {
    ensure(
        value <= max,
        key,
        shown(value),
        format!(
            "must be at most {max} {unit}, the bound of every such quantity \
             (beyond it the run's arithmetic is no longer sure to stay finite)"
        ),
    )
}

/// A number as a user would write it: 1e308, not its 309 digits.
pub(super) use swarm_model::delay::shown;

impl Scenario {
    /// Number of steps in the horizon, T / dt rounded (meaningful once validated).
    pub fn horizon_ticks(&self) -> u64 {
        swarm_model::horizon_ticks(self.max_time_s, self.dt_s)
    }

    /// Refuses values the emulator cannot run or that make no physical sense.
    pub fn validate(&self) -> Result<(), ScenarioError> {
        // Finiteness first: NaN slips through every range comparison.
        let floats = [
            ("dt_s", self.dt_s),
            ("max_time_s", self.max_time_s),
            ("rendezvous_km", self.rendezvous_km),
            ("workspace.size_km", self.workspace.size_km),
            ("dynamics.max_speed_km_s", self.dynamics.max_speed_km_s),
            ("dynamics.noise_km", self.dynamics.noise_km),
            ("radar.initial_range_km", self.radar.initial_range_km),
            ("radar.max_range_km", self.radar.max_range_km),
            ("radar.noise_km", self.radar.noise_km),
            ("controller.range_step_km", self.controller.range_step_km),
        ];
        for (key, value) in floats {
            ensure(value.is_finite(), key, value, "must be a finite number")?;
        }
        let (dynamics, radar) = (&self.dynamics, &self.radar);
        for (key, value) in [("dt_s", self.dt_s), ("max_time_s", self.max_time_s)] {
            at_most(key, value, MAX_TIME_S, "s")?;
        }
        let distances = [
            ("rendezvous_km", self.rendezvous_km),
            ("workspace.size_km", self.workspace.size_km),
            ("dynamics.noise_km", dynamics.noise_km),
            ("radar.initial_range_km", radar.initial_range_km),
            ("radar.max_range_km", radar.max_range_km),
            ("radar.noise_km", radar.noise_km),
            ("controller.range_step_km", self.controller.range_step_km),
        ];
        for (key, value) in distances {
            at_most(key, value, MAX_DISTANCE_KM, "km")?;
        }
        at_most(
            "dynamics.max_speed_km_s",
            dynamics.max_speed_km_s,
            MAX_SPEED_KM_S,
            "km/s",
        )?;

        // A TOML integer is signed: a larger seed could not be kept in the
        // run's scenario.toml (a file cannot give one either).
        ensure(
            i64::try_from(self.seed).is_ok(),
            "seed",
            self.seed,
            format!("must be at most {} (a TOML integer)", i64::MAX),
        )?;
        let n = self.robots;
        ensure(n >= 1, "robots", n, "at least one robot is needed")?;
        ensure(
            n <= MAX_ROBOTS,
            "robots",
            n,
            format!(
                "at most {MAX_ROBOTS}: every robot is a process, and the radar's memory grows with N²"
            ),
        )?;
        positive("dt_s", self.dt_s)?;
        positive("max_time_s", self.max_time_s)?;
        ensure(
            self.max_time_s >= self.dt_s,
            "max_time_s",
            self.max_time_s,
            format!("shorter than one step (dt_s = {})", self.dt_s),
        )?;
        ensure(
            self.horizon_ticks() <= MAX_HORIZON_TICKS,
            "max_time_s",
            self.max_time_s,
            format!(
                "{} ticks of dt_s = {} exceed the limit of {MAX_HORIZON_TICKS}",
                self.horizon_ticks(),
                self.dt_s
            ),
        )?;
        positive("rendezvous_km", self.rendezvous_km)?;
        positive("workspace.size_km", self.workspace.size_km)?;

        positive("dynamics.max_speed_km_s", dynamics.max_speed_km_s)?;
        non_negative("dynamics.noise_km", dynamics.noise_km)?;
        ensure(
            dynamics.anchor <= n,
            "dynamics.anchor",
            dynamics.anchor,
            format!("names no robot: ids are 1..={n} (0 = no anchor)"),
        )?;

        non_negative("radar.initial_range_km", radar.initial_range_km)?;
        positive("radar.max_range_km", radar.max_range_km)?;
        ensure(
            radar.initial_range_km <= radar.max_range_km,
            "radar.initial_range_km",
            radar.initial_range_km,
            format!(
                "initial range above the maximum (radar.max_range_km = {})",
                radar.max_range_km
            ),
        )?;
        non_negative("radar.noise_km", radar.noise_km)?;

        let controller = &self.controller;
        non_negative("controller.range_step_km", controller.range_step_km)?;
        ensure(
            (1..=MAX_LAMBDA_STEPS).contains(&controller.lambda_steps),
            "controller.lambda_steps",
            controller.lambda_steps,
            format!("the line search needs 1..={MAX_LAMBDA_STEPS} candidates"),
        )?;

        self.validate_placements()?;
        ensure(
            (1..=3_600_000).contains(&self.clock.robot_timeout_ms),
            "clock.robot_timeout_ms",
            self.clock.robot_timeout_ms,
            "a robot's deadline per tick must be 1 ms to 1 hour",
        )?;
        let time_scale = self.clock.time_scale;
        ensure(
            time_scale.is_finite() && time_scale > 0.0,
            "clock.time_scale",
            time_scale,
            "simulated seconds per wall-clock second must be a finite number > 0",
        )?;
        ensure(
            self.tick_period_s() <= MAX_TICK_PERIOD_S,
            "clock.time_scale",
            shown(time_scale),
            format!(
                "a realtime tick (dt_s / clock.time_scale = {} s) must last at most {MAX_TICK_PERIOD_S} s",
                shown(self.tick_period_s())
            ),
        )?;
        self.validate_delays()?;
        let bounds = super::failures::Bounds {
            robots: self.robots,
            max_time_s: self.max_time_s,
            dt_s: self.dt_s,
            workspace_km: self.workspace.size_km,
        };
        super::failures::validate_failures(&self.failure, &bounds)?;
        super::failures::validate_jams(&self.jam, self.failure.len(), &bounds)?;
        super::agents::validate_agents(&self.agent, self.robots)?;
        super::hosts::validate_hosts(&self.host, self.robots, self.max_time_s)?;
        ensure(
            !self.task().needs_radio() || self.radio.is_some(),
            "task.kind",
            self.task().kind(),
            "this task's robots talk over the radio: add a [radio] (README \"Robots that talk\")",
        )?;
        if let Some(radio) = &self.radio {
            let bounds = swarm_model::radio::RadioBounds {
                robots: self.robots,
                max_time_s: self.max_time_s,
                dt_s: self.dt_s,
            };
            radio
                .validate(&bounds)
                .map_err(|e| super::error::invalid(&e.key, e.value, e.reason))?;
        }
        self.task_section.validate_score()?;
        self.task()
            .validate(&self.task_context())
            .map_err(|e| super::error::invalid(&e.key, shown(e.value), e.reason))?;
        super::deployment::positions(self).map(|_| ())
    }

    fn validate_delays(&self) -> Result<(), ScenarioError> {
        ensure(
            self.delay.id.is_none(),
            "delay.id",
            self.delay.id.unwrap_or(0),
            "[delay] is every robot's; give one robot's in a [[robot_delay]] with its id",
        )?;
        validate_delay("delay", &self.delay, self.max_time_s)?;
        let n = self.robots;
        for (index, d) in self.robot_delay.iter().enumerate() {
            let key = format!("robot_delay[{index}]");
            let id = d.id.unwrap_or(0);
            ensure(
                (1..=n).contains(&id),
                &format!("{key}.id"),
                id,
                format!("each [[robot_delay]] names its robot: ids are 1..={n}"),
            )?;
            if let Some(first) = self.robot_delay[..index].iter().position(|o| o.id == d.id) {
                ensure(
                    false,
                    &format!("{key}.id"),
                    id,
                    format!("duplicate: robot_delay[{first}] already delays this robot"),
                )?;
            }
            validate_delay(&key, d, self.max_time_s)?;
        }
        Ok(())
    }

    /// A note for each setting that will work but hardly as asked: a
    /// realtime tick shorter than this machine class can plausibly serve
    /// (about 50 µs + 15 µs a robot on 2 cores, BENCHMARKS.md).
    pub fn warnings(&self) -> Vec<String> {
        let mut notes = Vec::new();
        if self.clock.mode == super::ClockMode::Realtime {
            let period_us = self.tick_period_s() * 1e6;
            let floor_us = 50.0 + 15.0 * f64::from(self.robots);
            if period_us < floor_us {
                notes.push(format!(
                    "clock.time_scale = {}: a tick of {period_us:.0} µs of wall time for {} robots is \
                     shorter than a machine like the one of BENCHMARKS.md serves (about {floor_us:.0} µs): \
                     expect late commands and overruns",
                    self.clock.time_scale, self.robots
                ));
            }
        }
        notes
    }

    fn validate_placements(&self) -> Result<(), ScenarioError> {
        let (n, size) = (self.robots, self.workspace.size_km);
        for (index, placement) in self.robot.iter().enumerate() {
            let id_key = format!("robot[{index}].id");
            ensure(
                (1..=n).contains(&placement.id),
                &id_key,
                placement.id,
                format!("no such robot: ids are 1..={n}"),
            )?;
            if let Some(first) = self.robot[..index]
                .iter()
                .position(|other| other.id == placement.id)
            {
                ensure(
                    false,
                    &id_key,
                    placement.id,
                    format!("duplicate: robot[{first}] already places this robot"),
                )?;
            }
            let position = placement.position_km;
            let position_key = format!("robot[{index}].position_km");
            let shown = format!("{position:?}");
            ensure(
                position.iter().all(|c| c.is_finite()),
                &position_key,
                &shown,
                "every coordinate must be a finite number",
            )?;
            ensure(
                position.iter().all(|c| (0.0..=size).contains(c)),
                &position_key,
                &shown,
                format!("outside the workspace [0, {size}]^3 (workspace.size_km)"),
            )?;
        }
        Ok(())
    }
}

/// A delay's parameters within their bounds ([`DelayConfig::check`]), or
/// the first that is not, named under `key`.
pub(super) fn validate_delay(
    key: &str,
    d: &super::DelayConfig,
    max_time_s: f64,
) -> Result<(), ScenarioError> {
    d.check(max_time_s)
        .map_err(|e| super::error::invalid(&format!("{key}.{}", e.name), e.value, e.reason))
}

//! The ranges every scenario value must lie in.

use super::error::{ensure, non_negative, positive};
use super::{MAX_HORIZON_TICKS, MAX_LAMBDA_STEPS, MAX_ROBOTS, Scenario, ScenarioError};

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

        let n = self.robots;
        ensure(n >= 1, "robots", n, "at least one robot is needed")?;
        ensure(
            n <= MAX_ROBOTS,
            "robots",
            n,
            format!(
                "at most {MAX_ROBOTS}: every robot is a process, and one machine's process limit bounds them"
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

        let dynamics = &self.dynamics;
        positive("dynamics.max_speed_km_s", dynamics.max_speed_km_s)?;
        non_negative("dynamics.noise_km", dynamics.noise_km)?;
        ensure(
            dynamics.anchor <= n,
            "dynamics.anchor",
            dynamics.anchor,
            format!("names no robot: ids are 1..={n} (0 = no anchor)"),
        )?;

        let radar = &self.radar;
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
        super::failures::validate_failures(&self.failure, self.robots, self.max_time_s)?;
        super::failures::validate_agents(&self.agent, self.robots)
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

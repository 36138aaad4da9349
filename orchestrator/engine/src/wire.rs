//! A scenario as the run's processes receive it: the run-config sample
//! (every setting any process needs), the placements and the failure
//! schedule with its ticks.

use rand::RngExt;
use swarm_model::area::Jam;
use swarm_model::streams::{Purpose, stream};
use swarm_protocol::{AreaCenter, DelaySpec, FailureKind, FailureSpec, RobotSetup, RunConfig};

use crate::scenario::{Kill, Scenario};

/// The run-config sample of run `run` of a pool.
pub fn run_config(s: &Scenario, run: u64) -> RunConfig {
    RunConfig {
        run,
        seed: s.seed,
        robots: s.robots,
        anchor: s.dynamics.anchor,
        dt_s: s.dt_s,
        max_time_s: s.max_time_s,
        rendezvous_km: s.rendezvous_km,
        workspace_km: s.workspace.size_km,
        max_speed_km_s: s.dynamics.max_speed_km_s,
        process_noise_km: s.dynamics.noise_km,
        initial_range_km: s.initial_range_km(),
        max_range_km: s.radar.max_range_km,
        radar_noise_km: s.radar.noise_km,
        range_step_km: s.controller.range_step_km,
        controller: s.controller.kind.code(),
        n_min: s.controller.n_min,
        lambda_steps: s.controller.lambda_steps,
        clamp_to_target: u32::from(s.controller.clamp_to_target),
        robot_timeout_ms: s.clock.robot_timeout_ms,
        clock_mode: s.clock.mode.code(),
        late_policy: s.clock.late.code(),
        planar: u32::from(s.dynamics.planar),
        time_scale: s.clock.time_scale,
    }
}

/// Every robot's setup (its `[[robot]]` placement, its delay), the
/// payload of the run-config sample.
pub fn robot_setups(s: &Scenario) -> Vec<RobotSetup> {
    // Validated with the scenario: a deployment that cannot be built never
    // gets here.
    let deployed = s.deployed_positions().unwrap_or_default();
    (1..=s.robots)
        .map(|id| {
            let placed = s
                .robot
                .iter()
                .find(|p| p.id == id)
                .map(|p| p.position_km)
                .or_else(|| deployed.as_ref().map(|d| d[id as usize - 1]));
            RobotSetup {
                position_km: placed.unwrap_or([0.0; 3]),
                id,
                placed: u32::from(placed.is_some()),
                delay: DelaySpec::from_delay(&s.delay_of(id)),
                task_value: s.task().start_value(s.seed, id),
            }
        })
        .collect()
}

/// What the world is sent: each failure with its tick, round(at_s / dt),
/// the moment drawn from the seed (stream keyed by the failure's index)
/// when the failure gives a window; then each jam, from round(at_s / dt)
/// up to round(until_s / dt).
pub fn failure_specs(s: &Scenario) -> Vec<FailureSpec> {
    let tick_of = |t: f64| (t / s.dt_s).round() as u64;
    let failures = s.failure.iter().enumerate().map(|(index, f)| {
        let at_s = match f.until_s {
            Some(until) => {
                let mut rng = stream(s.seed, Purpose::FailureTime, index as u32, 0, 0);
                f.at_s + (until - f.at_s) * rng.random::<f64>()
            }
            None => f.at_s,
        };
        let (kind, target) = match f.kill {
            Kill::Robot(id) => (FailureKind::Robot, id),
            Kill::CutVertex => (FailureKind::CutVertex, 0),
            Kill::MaxDegree => (FailureKind::MaxDegree, 0),
            Kill::Area => (FailureKind::Area, 0),
            Kill::Random => (FailureKind::Random, 0),
        };
        FailureSpec {
            target,
            count: f.count.unwrap_or(1),
            fallback_random: u32::from(f.fallback.as_deref() == Some("random")),
            repeat: u32::from(f.is_adversary()),
            center: if f.center.is_some() {
                AreaCenter::RandomRobot
            } else {
                AreaCenter::Fixed
            } as u32,
            center_km: f.center_km.unwrap_or_default(),
            radius_km: f.radius_km.unwrap_or_default(),
            ..FailureSpec::new(tick_of(at_s), kind)
        }
    });
    let jams = s.jam.iter().map(|jam| FailureSpec {
        until_tick: tick_of(jam.until_s),
        center_km: jam.center_km,
        radius_km: jam.radius_km,
        ..FailureSpec::new(tick_of(jam.at_s), FailureKind::Jam)
    });
    failures.chain(jams).collect()
}

/// The run's jams, as the world applies them.
pub fn jams(s: &Scenario) -> Vec<Jam> {
    failure_specs(s)
        .iter()
        .filter_map(FailureSpec::jam)
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::from_toml_str;

    #[test]
    fn specs_carry_ticks_kinds_and_options() {
        let s = from_toml_str(
            "dt_s = 0.5\n[[failure]]\nat_s = 10.0\nkill = 7\n[[failure]]\nat_s = 20.2\nkill = \"cut-vertex\"\nfallback = \"random\"\n[[failure]]\nat_s = 30.0\nkill = \"random\"\ncount = 3\n",
        )
        .unwrap();
        let specs = failure_specs(&s);
        assert_eq!(specs.len(), 3);
        assert_eq!((specs[0].tick, specs[0].target), (20, 7));
        assert_eq!(specs[0].kind(), Some(FailureKind::Robot));
        assert_eq!((specs[1].tick, specs[1].fallback_random), (40, 1));
        assert_eq!(specs[1].kind(), Some(FailureKind::CutVertex));
        assert_eq!((specs[2].tick, specs[2].count), (60, 3));
        assert_eq!(specs[2].kind(), Some(FailureKind::Random));
    }

    #[test]
    fn area_kills_adversaries_and_jams_carry_their_spheres_and_ticks() {
        let s = from_toml_str(concat!(
            "dt_s = 0.5\n",
            "[[failure]]\nat_s = 5.0\nkill = \"area\"\nradius_km = 3.0\ncenter_km = [1.0, 2.0, 3.0]\n",
            "[[failure]]\nat_s = 6.0\nkill = \"area\"\nradius_km = 2.0\ncenter = \"random-robot\"\n",
            "[[failure]]\nat_s = 7.0\nkill = \"cut-vertex\"\nrepeat = true\ncount = 4\n",
            "[[jam]]\nat_s = 10.0\nuntil_s = 40.0\ncenter_km = [5.0, 5.0, 5.0]\nradius_km = 4.0\n",
        ))
        .unwrap();
        let specs = failure_specs(&s);
        assert_eq!(specs.len(), 4);
        let area = specs[0];
        assert_eq!(area.kind(), Some(FailureKind::Area));
        assert_eq!(
            (area.tick, area.center, area.center_km, area.radius_km),
            (10, 0, [1.0, 2.0, 3.0], 3.0)
        );
        assert_eq!(
            (specs[1].center, specs[1].radius_km),
            (AreaCenter::RandomRobot as u32, 2.0)
        );
        assert_eq!((specs[2].tick, specs[2].repeat, specs[2].count), (14, 1, 4));
        let jam = specs[3].jam().expect("a jam");
        assert_eq!(
            (jam.from_tick, jam.until_tick, jam.sphere.radius_km),
            (20, 80, 4.0)
        );
        assert!(specs[..3].iter().all(|f| f.jam().is_none()));
    }

    #[test]
    fn a_time_window_gives_a_seeded_tick_inside_it() {
        let text = "[[failure]]\nat_s = 10.0\nuntil_s = 60.0\nkill = \"random\"\n";
        let mut s = from_toml_str(text).unwrap();
        let mut ticks = std::collections::BTreeSet::new();
        for seed in 1..20 {
            s.seed = seed;
            let tick = failure_specs(&s)[0].tick;
            assert!((10..=60).contains(&tick));
            assert_eq!(tick, failure_specs(&s)[0].tick, "same seed, same tick");
            ticks.insert(tick);
        }
        assert!(ticks.len() > 5, "the window is used: {ticks:?}");
    }

    #[test]
    fn each_robot_gets_its_own_delay_or_everyones() {
        let s = from_toml_str(
            "robots = 3\ndt_s = 0.5\n[delay]\nfixed_ms = 5\nhow = \"busy\"\n\
             [[robot_delay]]\nid = 2\ndistribution = \"exponential\"\nmean_ms = 40\nfrom_s = 2\n",
        )
        .unwrap();
        let delays: Vec<_> = robot_setups(&s).iter().map(|r| r.delay.delay()).collect();
        assert_eq!(delays[0], s.delay_of(1));
        assert_eq!(delays[0].fixed_ms, 5.0);
        assert_eq!(delays[0].spend, swarm_model::Spend::Busy);
        assert_eq!(
            delays[1].random,
            swarm_model::RandomDelay::Exponential { mean_ms: 40.0 }
        );
        assert_eq!((delays[1].fixed_ms, delays[1].from_tick), (0.0, 4));
        assert_eq!(delays[2], delays[0]);
    }

    #[test]
    fn the_config_carries_every_setting() {
        let s = from_toml_str(
            "robots = 4\nseed = 9\n[controller]\nkind = \"R\"\nclamp_to_target = true\n\
             [[robot]]\nid = 2\nposition_km = [1, 2, 3]\n",
        )
        .unwrap();
        let c = run_config(&s, 3);
        assert_eq!((c.run, c.seed, c.robots, c.anchor), (3, 9, 4, 1));
        assert_eq!(c.controller(), Some(swarm_model::ControllerKind::R));
        assert_eq!(c.clamp_to_target, 1);
        assert_eq!(c.robot_timeout_ms, 1000);
        assert_eq!(c.clock_mode(), Some(swarm_model::ClockMode::Lockstep));
        assert_eq!(c.time_scale, 1.0);
        let setups = robot_setups(&s);
        assert_eq!(setups.len(), 4);
        assert_eq!(
            (setups[1].id, setups[1].placed, setups[1].position_km),
            (2, 1, [1.0, 2.0, 3.0])
        );
        assert_eq!((setups[0].id, setups[0].placed), (1, 0));
    }
}

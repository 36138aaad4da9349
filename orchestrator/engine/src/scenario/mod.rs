//! The typed configuration of one run: a TOML scenario file whose every key
//! defaults to the paper's value (see `scenarios/paper.toml`), `--set
//! KEY=VALUE` overrides, and a validation that names the key, the value and
//! the reason of every refusal.
//!
//! Loading goes file → `toml::Table` → overrides → serde → [`Scenario::validate`],
//! so an override is checked by exactly the same code as a line of the file.

use serde::{Deserialize, Serialize};

mod agents;
mod deployment;
mod error;
mod failures;
mod hosts;
mod load;
mod robot_ids;
mod task_section;
mod validate;

pub use agents::{Agent, MAX_PARAM_NAME, MAX_PARAM_STRING, MAX_PARAMS, agent_of, check_params};
pub use deployment::DeploymentConfig;
pub use error::ScenarioError;
pub use failures::{Failure, Jam, Kill};
pub use hosts::{Host, MAX_HOSTS, NetworkConfig, check_address};
pub use load::{
    folder_of, from_table, from_toml_str, gives_agents, load, read_table, set_key, working_dir,
};
pub use robot_ids::RobotIds;
use swarm_model::Delay;
pub use swarm_model::task::Task;
pub use swarm_model::{ClockMode, ControllerKind, LatePolicy};
pub use task_section::{DEFAULT_SCORE_TIMEOUT_S, MAX_SCORE_TIMEOUT_S, TaskSection};

/// Most robots in one run: every robot is a process, and the radar's
/// memory grows with N² (56 GB at this bound). Below it, the machine's own
/// limits are checked when a run starts ([`crate::limits`]).
pub const MAX_ROBOTS: u32 = 10_000;
/// Most line-search candidates per step; more only slows every control step.
pub const MAX_LAMBDA_STEPS: u32 = 10_000;
/// Most ticks in one run (`max_time_s / dt_s`), to keep a run and its records bounded.
pub const MAX_HORIZON_TICKS: u64 = 1_000_000;

/// The bounds of every physical quantity of a scenario (README, "Scenario
/// files"). Far beyond any swarm, and far inside what the model's f64
/// arithmetic carries over a whole run: with every distance at most
/// 1e6 km, every speed 1e6 km/s, every time 1e9 s and at most
/// [`MAX_HORIZON_TICKS`] ticks, a position stays below about 1e15 km
/// (Ms·T plus the noise's walk) and its squares below 1e31, against f64's
/// 1.8e308. `dynamics.noise_km = 1e308` once ran to the end with NaN in
/// the trajectory.
pub const MAX_DISTANCE_KM: f64 = 1e6;
/// See [`MAX_DISTANCE_KM`].
pub const MAX_SPEED_KM_S: f64 = 1e6;
/// See [`MAX_DISTANCE_KM`]: dt_s and max_time_s, and so every time within a run.
pub const MAX_TIME_S: f64 = 1e9;
/// The longest realtime tick, dt_s / clock.time_scale (s): a day. Past it
/// the wall-clock schedule in ns would overflow.
pub const MAX_TICK_PERIOD_S: f64 = 86_400.0;
pub use swarm_model::delay::MAX_DELAY_SIGMA;

// Float fields need no helper to accept TOML integers (`noise_km = 1`):
// serde's own `f64` visitor takes integers too (tested below).

/// One run. Every key is optional; the defaults are the paper's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Scenario {
    /// N: number of robots, ids 1..=N.
    pub robots: u32,
    /// Seed of every random draw of the run.
    pub seed: u64,
    /// dt: sampling interval (s).
    pub dt_s: f64,
    /// T: horizon (s); a run that has not rendezvoused by then failed.
    pub max_time_s: f64,
    /// δ: rendezvous when all pairwise distances are below it (km).
    pub rendezvous_km: f64,
    pub workspace: Workspace,
    pub dynamics: Dynamics,
    pub radar: Radar,
    pub controller: Controller,
    pub clock: Clock,
    /// Where the robots start (`[deployment]`, default the uniform cube).
    #[serde(skip_serializing_if = "DeploymentConfig::is_uniform")]
    pub deployment: DeploymentConfig,
    /// What the swarm is asked to do (`[task]`, MODEL.md "Tasks"): the
    /// paper's rendezvous unless another is named, and then written out;
    /// with a score command of the user's own, if any.
    #[serde(rename = "task", skip_serializing_if = "TaskSection::is_default")]
    pub task_section: TaskSection,
    /// Robots placed by hand (`[[robot]]`), over the deployment's places.
    pub robot: Vec<Placement>,
    /// Scheduled kills (`[[failure]]`).
    pub failure: Vec<Failure>,
    /// Jammed spheres (`[[jam]]`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub jam: Vec<Jam>,
    /// Robots run by another program (`[[agent]]`).
    pub agent: Vec<Agent>,
    /// Machines that run some of the robots (`[[host]]`); the rest run here.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub host: Vec<Host>,
    /// Every robot's injected controller delay (`[delay]`).
    pub delay: DelayConfig,
    /// One robot's instead (`[[robot_delay]]`, with its `id`).
    pub robot_delay: Vec<DelayConfig>,
    /// Messages between robots over an emulated radio (`[radio]`, MODEL.md
    /// "The radio"); none without it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub radio: Option<swarm_model::radio::RadioKeys>,
}

/// Where robots start.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Workspace {
    /// Initial positions are uniform in the cube [0, size_km]^3 (km).
    pub size_km: f64,
}

/// Ground-truth motion, applied by the world server.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Dynamics {
    /// Ms: maximum speed, enforced by the world (km/s).
    pub max_speed_km_s: f64,
    /// D: process noise std per axis and step (km).
    pub noise_km: f64,
    /// Id of the static robot (no controller, still noisy); 0 = none.
    /// Robot 1 for the paper's rendezvous, none for any other task, when
    /// the scenario does not say (`load::anchorless_task`).
    pub anchor: u32,
    /// Planar mode (MODEL.md): every robot keeps the z it starts at
    /// (commands and noise move it in x and y only, detections carry the
    /// true dz), and generated deployments start in the plane z = 0. Not
    /// written out when false, so a 3D scenario writes as before.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub planar: bool,
}

/// The radar emulator.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Radar {
    /// S_i(0): initial range of every robot (km).
    pub initial_range_km: f64,
    /// S_u: upper bound of any range (km).
    pub max_range_km: f64,
    /// D_R: measurement noise std per axis (km).
    pub noise_km: f64,
}

/// The robots' controller.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Controller {
    pub kind: ControllerKind,
    /// N_min: [P] grows the range while fewer neighbours are seen; 0 = never grow.
    pub n_min: u32,
    /// β: range increment (km).
    pub range_step_km: f64,
    /// M: line-search grid, λ ∈ {1/M, 2/M, ..., 1}.
    pub lambda_steps: u32,
    /// false: the paper's Q = Ms·dt·T/‖T‖, which overshoots T when ‖T‖ < Ms·dt;
    /// true: the step is clamped to T.
    pub clamp_to_target: bool,
}

/// How the processes' time advances.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Clock {
    /// "lockstep" (time waits for every robot) or "realtime" (the world
    /// ticks on the wall clock).
    pub mode: ClockMode,
    /// Realtime: simulated seconds per wall-clock second (1 = real time;
    /// with dt_s = 1, 10 means 10 ticks a second).
    pub time_scale: f64,
    /// Realtime: what a robot whose command missed its tick gets, "zero"
    /// (v = 0, range kept) or "hold" (its last command again).
    pub late: LatePolicy,
    /// A robot that has not answered this long after its detections were
    /// sent is destroyed, and its process killed (ms).
    pub robot_timeout_ms: u32,
}

impl Default for Clock {
    fn default() -> Self {
        Self {
            mode: ClockMode::Lockstep,
            time_scale: 1.0,
            late: LatePolicy::Zero,
            robot_timeout_ms: 1000,
        }
    }
}

/// An injected controller delay (`[delay]` for every robot, `[[robot_delay]]`
/// with an `id` for one robot instead): fixed + random + a rare spike, spent
/// in the robot's process between its detections and its command. The keys
/// are the model's, shared with a host's `delay` and `[radio.latency]`.
pub use swarm_model::delay::{DelayDistribution, DelayKeys as DelayConfig, DelaySpend};

/// A robot placed by hand, for designed deployments.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Placement {
    pub id: u32,
    pub position_km: [f64; 3],
}

impl Scenario {
    /// Every robot's start as `[deployment]` puts it (before `[[robot]]`
    /// placements), or None for the uniform cube the world draws.
    pub fn deployed_positions(&self) -> Result<Option<Vec<[f64; 3]>>, ScenarioError> {
        deployment::positions(self)
    }

    /// Sets the folder every `[[agent]]` runs in and takes a relative
    /// program path from ([`Agent::dir`]): its `folder`, taken from `dir`
    /// (the folder of the file that named the agents) when relative, or
    /// `dir` itself. The score command's likewise ([`TaskSection::dir`]).
    pub fn set_agent_dir(&mut self, dir: &std::path::Path) {
        self.task_section.set_dir(dir);
        for agent in &mut self.agent {
            agent.dir = match &agent.folder {
                Some(folder) => dir.join(folder),
                None => dir.to_path_buf(),
            };
        }
    }

    /// The scenario as a TOML file that runs it again from any folder:
    /// every key as resolved (overrides and seed applied), each agent's
    /// folder absolute. A run's `--out` keeps it as `scenario.toml`.
    pub fn to_resolved_toml(&self) -> String {
        let mut resolved = self.clone();
        for agent in &mut resolved.agent {
            agent.folder = Some(agent.working_dir());
        }
        if !resolved.task_section.score.is_empty() {
            resolved.task_section.score_folder = Some(resolved.task_section.working_dir());
        }
        toml::to_string(&resolved).expect("a validated scenario serialises to TOML")
    }

    /// The host robot `id` runs on (none: this machine).
    pub fn host_of(&self, id: u32) -> Option<&Host> {
        self.host.iter().find(|h| h.runs(id))
    }

    /// The `[[agent]]` robot `id` runs (none: robot-agent).
    pub fn agent_of(&self, id: u32) -> Option<&Agent> {
        agent_of(&self.agent, id)
    }

    /// Points host `name` at `address` instead (`--host NAME=ADDR`).
    pub fn set_host_address(&mut self, name: &str, address: &str) -> Result<(), ScenarioError> {
        let names: Vec<&str> = self.host.iter().map(|h| h.name.as_str()).collect();
        let reason = match names.is_empty() {
            true => "the scenario has no [[host]]".to_string(),
            false => format!("the scenario's hosts are {}", names.join(", ")),
        };
        let arg = format!("{name}={address}");
        let Some(host) = self.host.iter_mut().find(|h| h.name == name) else {
            return Err(ScenarioError::HostOverride {
                arg,
                reason: format!("no host is named {name:?}: {reason}"),
            });
        };
        check_address(address).map_err(|reason| ScenarioError::HostOverride {
            arg: arg.clone(),
            reason: format!("host {name:?}: {reason}"),
        })?;
        host.address = address.to_string();
        Ok(())
    }

    /// Robot `id`'s injected delay: its `[[robot_delay]]`, else `[delay]`.
    pub fn delay_of(&self, id: u32) -> Delay {
        self.robot_delay
            .iter()
            .find(|d| d.id == Some(id))
            .unwrap_or(&self.delay)
            .delay(self.dt_s)
    }

    /// Realtime: a tick's wall-clock period (s).
    pub fn tick_period_s(&self) -> f64 {
        self.dt_s / self.clock.time_scale
    }

    /// What the task needs of the rest of the scenario, for its bounds and
    /// its scores.
    pub fn task_context(&self) -> swarm_model::task::TaskContext {
        swarm_model::task::TaskContext {
            robots: self.robots,
            dt_s: self.dt_s,
            max_time_s: self.max_time_s,
            rendezvous_km: self.rendezvous_km,
            max_range_km: self.radar.max_range_km,
            max_speed_km_s: self.dynamics.max_speed_km_s,
            planar: self.dynamics.planar,
            seed: self.seed,
        }
    }

    /// Every robot's radar range at tick 0: the range the task's law
    /// keeps, else (the rendezvous) `radar.initial_range_km`.
    pub fn initial_range_km(&self) -> f64 {
        self.task()
            .radar_range_km()
            .unwrap_or(self.radar.initial_range_km)
    }

    /// What the swarm is asked to do (`[task]` without its score command).
    pub fn task(&self) -> &Task {
        &self.task_section.task
    }

    /// `[radio]` as every process gets it in `SWARM_RADIO` (PROTOCOL.md
    /// "Environment"), when the scenario has one.
    pub fn radio_json(&self) -> Option<String> {
        self.radio
            .as_ref()
            .map(|r| serde_json::to_string(r).expect("[radio] serialises to JSON"))
    }

    /// The radio medium of this scenario's runs, when it has one.
    pub fn medium(&self) -> Option<swarm_model::radio::Medium> {
        self.radio.as_ref().map(|r| {
            let tick_ms = self.tick_period_s() * 1000.0;
            r.medium(
                self.dt_s,
                tick_ms,
                self.radar.noise_km,
                self.dynamics.planar,
            )
        })
    }

    /// The task as every process gets it in `SWARM_TASK` (PROTOCOL.md
    /// "Environment"): `[task]` as one JSON object, every key resolved.
    pub fn task_json(&self) -> String {
        serde_json::to_string(self.task()).expect("a task serialises to JSON")
    }
}

impl Default for Scenario {
    fn default() -> Self {
        Self {
            robots: 10,
            seed: 1,
            dt_s: 1.0,
            max_time_s: 300.0,
            rendezvous_km: 3.0,
            workspace: Workspace::default(),
            deployment: DeploymentConfig::default(),
            task_section: TaskSection::default(),
            dynamics: Dynamics::default(),
            radar: Radar::default(),
            controller: Controller::default(),
            clock: Clock::default(),
            robot: Vec::new(),
            failure: Vec::new(),
            jam: Vec::new(),
            agent: Vec::new(),
            host: Vec::new(),
            radio: None,
            delay: DelayConfig::default(),
            robot_delay: Vec::new(),
        }
    }
}

impl Default for Workspace {
    fn default() -> Self {
        Self { size_km: 20.0 }
    }
}

impl Default for Dynamics {
    fn default() -> Self {
        Self {
            max_speed_km_s: 0.2,
            noise_km: 0.05,
            anchor: 1,
            planar: false,
        }
    }
}

impl Default for Radar {
    fn default() -> Self {
        Self {
            initial_range_km: 5.0,
            max_range_km: 50.0,
            noise_km: 0.01,
        }
    }
}

impl Default for Controller {
    fn default() -> Self {
        Self {
            kind: ControllerKind::P,
            n_min: 5,
            range_step_km: 5.0,
            lambda_steps: 10,
            clamp_to_target: false,
        }
    }
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};
    use std::time::Duration;

    use toml::{Table, Value};

    use super::*;

    const PAPER_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../scenarios/paper.toml");
    const PAPER_TEXT: &str = include_str!(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../scenarios/paper.toml"
    ));

    fn strings(items: &[&str]) -> Vec<String> {
        items.iter().map(|s| s.to_string()).collect()
    }

    /// Asserts that `result` failed with a message containing every `needle`.
    fn assert_refused(case: &str, result: Result<Scenario, ScenarioError>, needles: &[&str]) {
        let message = match result {
            Ok(scenario) => panic!("{case}: accepted as {scenario:?}"),
            Err(error) => error.to_string(),
        };
        for needle in needles {
            assert!(
                message.contains(needle),
                "{case}: message lacks {needle:?}:\n{message}"
            );
        }
    }

    #[test]
    fn valid_texts_parse_to_the_expected_scenario() {
        type Edit = fn(&mut Scenario);
        let cases: &[(&str, &str, Edit)] = &[
            ("empty text is the defaults", "", |_| {}),
            ("paper.toml is the defaults", PAPER_TEXT, |_| {}),
            (
                "integer for a float field",
                "dt_s = 2\n[radar]\nnoise_km = 1",
                |s| {
                    s.dt_s = 2.0;
                    s.radar.noise_km = 1.0;
                },
            ),
            ("reference controller", "[controller]\nkind = \"R\"", |s| {
                s.controller.kind = ControllerKind::R
            }),
            (
                "n_min = 0 means never grow",
                "[controller]\nn_min = 0",
                |s| s.controller.n_min = 0,
            ),
            ("no anchor", "[dynamics]\nanchor = 0", |s| {
                s.dynamics.anchor = 0
            }),
            ("planar", "[dynamics]\nplanar = true", |s| {
                s.dynamics.planar = true
            }),
            (
                "placements, integer and edge coordinates",
                "[[robot]]\nid = 3\nposition_km = [1.0, 2.0, 3.0]\n\
                 [[robot]]\nid = 10\nposition_km = [0, 20, 20.0]",
                |s| {
                    s.robot = vec![
                        Placement {
                            id: 3,
                            position_km: [1.0, 2.0, 3.0],
                        },
                        Placement {
                            id: 10,
                            position_km: [0.0, 20.0, 20.0],
                        },
                    ]
                },
            ),
        ];
        for (case, text, edit) in cases {
            let mut expected = Scenario::default();
            edit(&mut expected);
            match from_toml_str(text) {
                Ok(scenario) => assert_eq!(scenario, expected, "{case}"),
                Err(error) => panic!("{case}: refused: {error}"),
            }
        }
    }

    #[test]
    fn invalid_texts_are_refused_naming_key_and_value() {
        let cases: &[(&str, &[&str])] = &[
            ("robts = 10", &["robts", "unknown field"]),
            ("[radar]\nrnage_km = 3", &["rnage_km", "unknown field"]),
            ("robots = \"ten\"", &["robots", "ten", "invalid type"]),
            ("robots = 0", &["robots = 0", "at least one"]),
            ("robots = 10001", &["robots = 10001", "at most 10000"]),
            ("dt_s = 0", &["dt_s = 0", "> 0"]),
            ("dt_s = -1", &["dt_s = -1", "> 0"]),
            ("dt_s = nan", &["dt_s = NaN", "finite"]),
            ("max_time_s = inf", &["max_time_s = inf", "finite"]),
            ("max_time_s = 0.5", &["max_time_s = 0.5", "one step"]),
            ("dt_s = 0.0001", &["max_time_s = 300", "ticks"]),
            ("rendezvous_km = 0", &["rendezvous_km = 0"]),
            ("[workspace]\nsize_km = -2", &["workspace.size_km = -2"]),
            (
                "[dynamics]\nmax_speed_km_s = 0",
                &["dynamics.max_speed_km_s = 0"],
            ),
            ("[dynamics]\nnoise_km = -0.1", &["dynamics.noise_km = -0.1"]),
            (
                "[dynamics]\nplanar = 1",
                &["planar", "invalid type", "a boolean"],
            ),
            (
                "[dynamics]\nplanar = \"yes\"",
                &["planar", "yes", "a boolean"],
            ),
            ("[radar]\nnoise_km = -1", &["radar.noise_km = -1"]),
            (
                "[radar]\ninitial_range_km = 60",
                &["radar.initial_range_km = 60", "above the maximum"],
            ),
            (
                "[dynamics]\nanchor = 11",
                &["dynamics.anchor = 11", "1..=10"],
            ),
            (
                "[controller]\nlambda_steps = 0",
                &["controller.lambda_steps = 0"],
            ),
            (
                "[controller]\nrange_step_km = -5",
                &["controller.range_step_km = -5"],
            ),
            (
                "[[robot]]\nid = 0\nposition_km = [1, 1, 1]",
                &["robot[0].id = 0", "no such robot"],
            ),
            (
                "[[robot]]\nid = 11\nposition_km = [1, 1, 1]",
                &["robot[0].id = 11", "no such robot"],
            ),
            (
                "[[robot]]\nid = 2\nposition_km = [1, 1, 1]\n\
                 [[robot]]\nid = 2\nposition_km = [2, 2, 2]",
                &["robot[1].id = 2", "duplicate"],
            ),
            (
                "[[robot]]\nid = 2\nposition_km = [1, 21, 1]",
                &["robot[0].position_km", "21", "outside the workspace"],
            ),
            (
                "[[robot]]\nid = 2\nposition_km = [1, nan, 1]",
                &["robot[0].position_km", "NaN", "finite"],
            ),
            ("[[robot]]\nid = 2", &["position_km", "missing field"]),
            (
                "[clock]\nmode = \"wallclock\"",
                &["mode", "wallclock", "lockstep", "realtime"],
            ),
            (
                "[controller]\nkind = \"Q\"",
                &["kind", "Q", "unknown variant"],
            ),
            ("[clock]\ntime_scale = 0", &["clock.time_scale = 0", "> 0"]),
            (
                "[clock]\ntime_scale = -2",
                &["clock.time_scale = -2", "> 0"],
            ),
            (
                "[clock]\ntime_scale = nan",
                &["clock.time_scale = NaN", "finite"],
            ),
            (
                "[clock]\ntime_scale = inf",
                &["clock.time_scale = inf", "finite"],
            ),
            (
                "[clock]\nlate = \"later\"",
                &["late", "later", "zero", "hold"],
            ),
            (
                "[delay]\ndistribution = \"gamma\"",
                &["distribution", "gamma", "lognormal", "exponential"],
            ),
            ("[delay]\nhow = \"nap\"", &["how", "nap", "sleep", "busy"]),
            ("[delay]\nmean_ms = -1", &["delay.mean_ms = -1", ">= 0"]),
            (
                "[delay]\nfixed_ms = nan",
                &["delay.fixed_ms = NaN", "finite"],
            ),
            ("[delay]\nsigma = inf", &["delay.sigma = inf", "finite"]),
            (
                "[delay]\nspike_probability = 1.5",
                &["delay.spike_probability = 1.5", "[0, 1]"],
            ),
            (
                "[delay]\nspike_probability = -0.1",
                &["delay.spike_probability = -0.1", "[0, 1]"],
            ),
            (
                "[delay]\nfrom_s = 400",
                &["delay.from_s = 400", "max_time_s"],
            ),
            ("[delay]\nid = 3", &["delay.id = 3", "robot_delay"]),
            (
                "[[robot_delay]]\nfixed_ms = 5",
                &["robot_delay[0].id = 0", "names its robot"],
            ),
            (
                "[[robot_delay]]\nid = 11",
                &["robot_delay[0].id = 11", "1..=10"],
            ),
            (
                "[[robot_delay]]\nid = 2\n[[robot_delay]]\nid = 2",
                &["robot_delay[1].id = 2", "duplicate"],
            ),
            (
                "[[robot_delay]]\nid = 2\nstd_ms = -3",
                &["robot_delay[0].std_ms = -3", ">= 0"],
            ),
            ("[delay]\nfixed_ms = 4e6", &["delay.fixed_ms", "an hour"]),
            ("[delay]\nmedian_ms = 4e6", &["delay.median_ms", "an hour"]),
            ("[delay]\nsigma = 11", &["delay.sigma = 11", "at most 10"]),
            // Bounded so that the model's arithmetic stays finite.
            (
                "[dynamics]\nnoise_km = 1e308",
                &["dynamics.noise_km = 1e308", "at most 1000000 km"],
            ),
            (
                "[workspace]\nsize_km = 1e308",
                &["workspace.size_km = 1e308", "at most 1000000 km"],
            ),
            ("rendezvous_km = 2e6", &["rendezvous_km = 2e6", "at most"]),
            (
                "[dynamics]\nmax_speed_km_s = 1e7",
                &["dynamics.max_speed_km_s = 1e7", "at most 1000000 km/s"],
            ),
            (
                "[radar]\nmax_range_km = 1e300\ninitial_range_km = 5",
                &["radar.max_range_km = 1e300", "at most"],
            ),
            (
                "[radar]\nnoise_km = 1e7",
                &["radar.noise_km = 1e7", "at most"],
            ),
            (
                "[controller]\nrange_step_km = 1e9",
                &["controller.range_step_km = 1e9", "at most"],
            ),
            (
                "dt_s = 1e10\nmax_time_s = 1e10",
                &["dt_s = 1e10", "at most 1000000000 s"],
            ),
            (
                "max_time_s = 2e9\ndt_s = 10000",
                &["max_time_s = 2e9", "at most 1000000000 s"],
            ),
            (
                "[clock]\ntime_scale = 1e-9",
                &["clock.time_scale", "86400 s"],
            ),
            (
                "[[failure]]\nat_s = 1\nkill = \"area\"\ncenter_km = [1, 1, 1]\nradius_km = 1e300",
                &["failure[0].radius_km = 1e300", "at most"],
            ),
            (
                "[[jam]]\nat_s = 1\nuntil_s = 5\ncenter_km = [1, 1, 1]\nradius_km = 1e7",
                &["jam[0].radius_km = 1e7", "at most"],
            ),
            (
                "[deployment]\nkind = \"clusters\"\ncluster_radius_km = 1e200",
                &["deployment.cluster_radius_km = 1e200", "at most"],
            ),
        ];
        for (text, needles) in cases {
            assert_refused(text, from_toml_str(text), needles);
        }
    }

    #[test]
    fn clock_and_delay_keys_parse_and_a_too_short_tick_is_warned_about() {
        let s = from_toml_str(
            "[clock]\nmode = \"realtime\"\ntime_scale = 10\nlate = \"hold\"\n\
             [delay]\nhow = \"busy\"\ndistribution = \"lognormal\"\nmedian_ms = 3\nsigma = 0.5\n\
             [[robot_delay]]\nid = 4\nfixed_ms = 250\n",
        )
        .expect("valid");
        assert_eq!(s.clock.mode, ClockMode::Realtime);
        assert_eq!((s.clock.time_scale, s.clock.late), (10.0, LatePolicy::Hold));
        assert_eq!(s.tick_period_s(), 0.1);
        assert_eq!(s.delay.how, DelaySpend::Busy);
        assert_eq!(s.delay_of(4).fixed_ms, 250.0);
        assert_eq!(s.delay_of(3), s.delay.delay(1.0));
        assert!(s.warnings().is_empty());
        let fast = load(
            None,
            &strings(&["clock.mode=realtime", "clock.time_scale=100000"]),
            None,
        )
        .expect("valid, only warned about");
        let warnings = fast.warnings();
        assert_eq!(warnings.len(), 1);
        assert!(
            warnings[0].contains("clock.time_scale = 100000"),
            "{warnings:?}"
        );
        // Lockstep never waits for the clock: nothing to warn about.
        let lockstep = load(None, &strings(&["clock.time_scale=100000"]), None).unwrap();
        assert!(lockstep.warnings().is_empty());
    }

    #[test]
    fn set_overrides_are_applied_in_order() {
        type Edit = fn(&mut Scenario);
        let cases: &[(&[&str], Edit)] = &[
            (&["robots=20"], |s| s.robots = 20),
            (&["controller.kind=R"], |s| {
                s.controller.kind = ControllerKind::R
            }),
            (&["controller.kind=\"R\""], |s| {
                s.controller.kind = ControllerKind::R
            }),
            (&["radar.noise_km=1"], |s| s.radar.noise_km = 1.0),
            (&["workspace.size_km=10"], |s| s.workspace.size_km = 10.0),
            (&["dynamics.noise_km = 0.1"], |s| s.dynamics.noise_km = 0.1),
            (&["controller.clamp_to_target=true"], |s| {
                s.controller.clamp_to_target = true
            }),
            (&["robots=20", "robots=30"], |s| s.robots = 30),
        ];
        for (sets, edit) in cases {
            let mut expected = Scenario::default();
            edit(&mut expected);
            match load(None, &strings(sets), None) {
                Ok(scenario) => assert_eq!(scenario, expected, "{sets:?}"),
                Err(error) => panic!("{sets:?}: refused: {error}"),
            }
        }
    }

    #[test]
    fn invalid_set_overrides_are_refused_naming_the_key() {
        let cases: &[(&[&str], &[&str])] = &[
            (&["nokey=1"], &["--set overrides", "nokey", "unknown field"]),
            (&["radar.rnage_km=1"], &["rnage_km", "unknown field"]),
            (&["robots"], &["--set `robots`", "KEY=VALUE"]),
            (&["=3"], &["--set `=3`", "empty key"]),
            (&["radar..noise_km=3"], &["empty key"]),
            (&["robots=abc"], &["robots", "abc", "invalid type"]),
            (&["robots.x=1"], &["robots.x", "`robots` is not a table"]),
            (&["robots=3", "robots.x=1"], &["`robots` is not a table"]),
            (&["robots=0"], &["with --set overrides", "robots = 0"]),
            (&["clock.mode=wallclock"], &["unknown variant", "realtime"]),
        ];
        for (sets, needles) in cases {
            assert_refused(
                &format!("{sets:?}"),
                load(None, &strings(sets), None),
                needles,
            );
        }
    }

    #[test]
    fn a_task_is_set_validated_and_written_back_only_when_not_the_rendezvous() {
        // The default writes no [task], so every run's scenario.toml is as before.
        let default = Scenario::default().to_resolved_toml();
        assert!(!default.contains("task"), "{default}");
        let rendezvous = load(None, &strings(&["task.kind=rendezvous"]), None).expect("loads");
        assert_eq!(rendezvous, Scenario::default());
        let sets = strings(&["task.kind=flocking", "task.spacing_km=4"]);
        let flocking = load(None, &sets, None).expect("loads");
        let Task::Flocking(law) = flocking.task() else {
            panic!("not flocking: {:?}", flocking.task());
        };
        assert_eq!(law.spacing_km, 4.0);
        // Another task has no anchor unless the scenario names one.
        assert_eq!(flocking.dynamics.anchor, 0);
        let anchored = strings(&["task.kind=dispersion", "dynamics.anchor=3"]);
        assert_eq!(
            load(None, &anchored, None).expect("loads").dynamics.anchor,
            3
        );
        // The task's range is every robot's first.
        assert_eq!(flocking.initial_range_km(), law.interaction_range_km());
        assert_eq!(Scenario::default().initial_range_km(), 5.0);
        // Written back, it runs again the same.
        let text = flocking.to_resolved_toml();
        assert!(
            text.contains("[task]\nkind = \"flocking\"\nspacing_km = 4.0"),
            "{text}"
        );
        assert_eq!(from_toml_str(&text).expect("reloads"), flocking);
        assert_eq!(
            flocking.task_json(),
            serde_json::to_string(flocking.task()).unwrap()
        );
        assert!(flocking.task_json().starts_with("{\"kind\":\"flocking\","));
    }

    #[test]
    fn a_score_command_is_kept_beside_the_task_and_out_of_its_environment() {
        let sets = strings(&[
            "task.kind=flocking",
            r#"task.score=["python3", "my_score.py"]"#,
            "task.score_timeout_s=5",
        ]);
        let scored = load(None, &sets, None).expect("loads");
        assert_eq!(scored.task_section.score, ["python3", "my_score.py"]);
        assert_eq!(scored.task_section.score_timeout(), Duration::from_secs(5));
        assert!(matches!(scored.task(), Task::Flocking(_)));
        // The processes get the task alone: a score changes no law.
        assert!(
            !scored.task_json().contains("score\""),
            "{}",
            scored.task_json()
        );
        let text = scored.to_resolved_toml();
        assert!(
            text.contains("score = [\"python3\", \"my_score.py\"]"),
            "{text}"
        );
        // Written back with the folder it ran in, so it runs there again.
        let mut expected = scored.clone();
        expected.task_section.score_folder = Some(expected.task_section.dir.clone());
        assert_eq!(from_toml_str(&text).expect("reloads"), expected);
        // A score alone is the rendezvous's, written back with its kind.
        let sets = strings(&[r#"task.score=["./s"]"#]);
        let rendezvous = load(None, &sets, None).expect("loads");
        assert!(rendezvous.task().is_default());
        assert_eq!(
            rendezvous.task_section.score_timeout(),
            Duration::from_secs_f64(DEFAULT_SCORE_TIMEOUT_S)
        );
        let text = rendezvous.to_resolved_toml();
        assert!(
            text.contains("[task]\nkind = \"rendezvous\"\nscore = [\"./s\"]"),
            "{text}"
        );
        let mut expected = rendezvous.clone();
        expected.task_section.score_folder = Some(expected.task_section.dir.clone());
        assert_eq!(from_toml_str(&text).expect("reloads"), expected);
    }

    #[test]
    fn bad_score_keys_are_refused_naming_them() {
        let cases: &[(&[&str], &[&str])] = &[
            (
                &["task.kind=rendezvous", r#"task.score=[""]"#],
                &["task.score[0]", "named"],
            ),
            (
                &[
                    "task.kind=flocking",
                    r#"task.score=["./s"]"#,
                    "task.score_timeout_s=0",
                ],
                &["task.score_timeout_s = 0", "(0, 3600]"],
            ),
            (
                &[
                    "task.kind=rendezvous",
                    r#"task.score=["./s"]"#,
                    "task.score_timeout_s=nan",
                ],
                &["task.score_timeout_s = NaN"],
            ),
            (
                &["task.kind=rendezvous", "task.score_timeout_s=5"],
                &["task.score_timeout_s = 5", "names none"],
            ),
            (&["task.kind=rendezvous", "task.score=\"./s\""], &["score"]),
            (&["task.kind=rendezvous", "task.score=[1]"], &["score"]),
            (&["task.spacing_km=4", r#"task.score=["./s"]"#], &["kind"]),
        ];
        for (sets, needles) in cases {
            assert_refused(
                &format!("{sets:?}"),
                load(None, &strings(sets), None),
                needles,
            );
        }
    }

    #[test]
    fn bad_task_keys_are_refused_naming_them() {
        let cases: &[(&[&str], &[&str])] = &[
            (
                &["task.kind=swarming"],
                &["swarming", "flocking", "dispersion"],
            ),
            (
                &["task.kind=flocking", "task.spacing=4"],
                &["unknown field `spacing`"],
            ),
            (&["task.spacing_km=4"], &["kind"]),
            (
                &["task.kind=flocking", "task.spacing_km=-1"],
                &["with --set overrides", "task.spacing_km = -1"],
            ),
            (
                &["task.kind=dispersion", "task.range_km=1e9"],
                &["task.range_km = 1e9"],
            ),
        ];
        for (sets, needles) in cases {
            assert_refused(
                &format!("{sets:?}"),
                load(None, &strings(sets), None),
                needles,
            );
        }
    }

    #[test]
    fn paper_toml_loads_as_the_defaults() {
        let scenario = load(Some(Path::new(PAPER_PATH)), &[], None).expect("paper.toml loads");
        assert_eq!(scenario, Scenario::default());
        assert_eq!(scenario.horizon_ticks(), 300);
        assert_eq!(scenario.controller.kind.as_str(), "P");
        assert_eq!(ControllerKind::R.as_str(), "R");
    }

    #[test]
    fn seed_option_overrides_file_and_set() {
        let sets = strings(&["seed=7"]);
        let scenario = load(Some(Path::new(PAPER_PATH)), &sets, Some(42)).expect("loads");
        assert_eq!(scenario.seed, 42);
        assert_eq!(load(None, &sets, None).expect("loads").seed, 7);
    }

    #[test]
    fn set_overrides_a_file_value_and_can_repair_it() {
        let path = temp_file("repair", "robots = \"ten\"\n");
        let repaired = load(Some(&path), &strings(&["robots=4"]), None);
        let broken = load(Some(&path), &[], None);
        std::fs::remove_file(&path).expect("remove temp file");
        assert_eq!(repaired.expect("override repairs the file").robots, 4);
        let shown = path.display().to_string();
        assert_refused("broken file", broken, &[&shown, "robots", "line 1"]);
    }

    #[test]
    fn unreadable_or_malformed_files_are_refused_naming_the_path() {
        let missing = Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../scenarios/no-such-file.toml"
        ));
        assert_refused(
            "missing file",
            load(Some(missing), &[], None),
            &["cannot read", "no-such-file.toml"],
        );

        let path = temp_file("syntax", "robots = = 3\n");
        let result = load(Some(&path), &[], None);
        std::fs::remove_file(&path).expect("remove temp file");
        let shown = path.display().to_string();
        assert_refused("bad syntax", result, &[&shown, "line 1"]);
    }

    #[test]
    fn serialized_scenario_reads_back_equal() {
        let mut scenario = Scenario::default();
        scenario.controller.kind = ControllerKind::R;
        scenario.robot.push(Placement {
            id: 2,
            position_km: [1.5, 0.0, 20.0],
        });
        let text = toml::to_string(&scenario).expect("serializes");
        assert_eq!(from_toml_str(&text).expect("reads back"), scenario);
    }

    #[test]
    fn a_resolved_scenario_reads_back_equal_to_the_last_bit() {
        // Floats that need all 17 digits, tiny and huge ones, every list.
        let sets = strings(&[
            "radar.noise_km=0.30000000000000004",
            "dynamics.noise_km=1e-300",
            "workspace.size_km=123456.78901234567",
            "dt_s=0.1",
            "seed=9223372036854775807",
            "deployment.kind=chain",
            "deployment.spacing_km=3.0000000000000004",
            "robot=[{id = 2, position_km = [1e-5, 0.1, 7.7]}]",
            "failure=[{at_s = 3.3, kill = \"random\", count = 2}]",
            "jam=[{at_s = 1.1, until_s = 2.2, center_km = [1.0, 2.0, 3.0], radius_km = 0.7}]",
            "agent=[{id = 3, command = [\"./agent\", \"-v\"]}]",
        ]);
        let scenario = load(None, &sets, None).expect("valid");
        let text = scenario.to_resolved_toml();
        let again = from_toml_str(&text).expect("reads back");
        // The agent's folder becomes a key, absolute: the same folder.
        let folder = working_dir();
        assert_eq!(again.agent[0].folder.as_deref(), Some(folder.as_path()));
        assert_eq!(again.agent[0].working_dir(), folder);
        let mut expected = scenario.clone();
        expected.agent[0].folder = Some(folder);
        assert_eq!(again, expected);
        assert_eq!(again.to_resolved_toml(), text);
    }

    #[test]
    fn a_seed_beyond_a_toml_integer_is_refused() {
        let seed = i64::MAX as u64 + 1;
        assert_refused("seed", load(None, &[], Some(seed)), &["seed", "TOML"]);
    }

    #[test]
    fn set_key_and_from_table_build_a_scenario_from_a_table() {
        let mut table = read_table(Path::new(PAPER_PATH)).expect("paper.toml reads");
        set_key(&mut table, "controller.kind", Value::from("R")).expect("sets");
        set_key(&mut table, "robots", Value::from(20)).expect("sets");
        let scenario = from_table(table, "cell").expect("valid");
        assert_eq!(scenario.controller.kind, ControllerKind::R);
        assert_eq!(scenario.robots, 20);

        let mut table = Table::new();
        let error = set_key(&mut table, "robots.x", Value::from(1)).expect_err("robots is a value");
        assert!(
            error.to_string().contains("`robots` is not a table"),
            "{error}"
        );

        let cases: &[(&str, Value, &[&str])] = &[
            (
                "robots",
                Value::from(0),
                &["cell a: robots = 0", "at least one"],
            ),
            (
                "robots",
                Value::from("ten"),
                &["cell a", "robots", "invalid type"],
            ),
            (
                "radar.rnage_km",
                Value::from(1),
                &["cell a", "rnage_km", "unknown field"],
            ),
        ];
        for (key, value, needles) in cases {
            let mut table = Table::new();
            set_key(&mut table, key, value.clone()).expect("sets");
            assert_refused(key, from_table(table, "cell a"), needles);
        }

        let missing = Path::new("/no/such/dir/x.toml");
        let error = read_table(missing).expect_err("missing");
        assert!(error.to_string().contains("/no/such/dir/x.toml"), "{error}");
    }

    #[test]
    fn a_number_after_a_list_indexes_it() {
        let text = "robots = 5\n[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { k = 1 }\n\
                    [[agent]]\nrobots = [\"3-4\"]\ncommand = [\"b\"]\n\
                    [[robot]]\nid = 1\nposition_km = [1.0, 2.0, 3.0]\n";
        let mut table: Table = toml::from_str(text).unwrap();
        set_key(&mut table, "agent.0.params.k", Value::from(3)).expect("sets");
        set_key(&mut table, "agent.1.params.gain", Value::from(0.5)).expect("sets");
        set_key(&mut table, "robot.0.position_km.2", Value::from(9.0)).expect("sets");
        let scenario = from_table(table.clone(), "cell").expect("valid");
        assert_eq!(scenario.agent[0].params["k"], Value::from(3));
        assert_eq!(scenario.agent[1].params_json(), r#"{"gain":0.5}"#);
        assert_eq!(scenario.robot[0].position_km, [1.0, 2.0, 9.0]);
        // A whole element, too.
        set_key(
            &mut table,
            "agent.1",
            toml::from_str::<Value>("x = { id = 5, command = [\"c\"] }").unwrap()["x"].clone(),
        )
        .expect("sets");
        assert_eq!(
            from_table(table.clone(), "cell").unwrap().agent[1].id,
            Some(5)
        );

        let refused: &[(&str, &str)] = &[
            (
                "agent.2.params.k",
                "`agent` has no element 2: it has 2 (indices 0 to 1)",
            ),
            (
                "agent.x.params.k",
                "`agent` is a list: name one of its elements by its index from 0, as in `agent.0`",
            ),
            ("agent.-1.params.k", "is a list"),
            (
                "robot.0.position_km.3",
                "`robot.0.position_km` has no element 3: it has 3",
            ),
            ("robot.0.id.x", "`robot.0.id` is not a table"),
            (
                "robot.0.position_km.0.x",
                "`robot.0.position_km.0` is not a table",
            ),
            // The defaults know the lists a file leaves out.
            ("failure.0.at_s", "`failure` has no element 0: it has none"),
        ];
        for (key, reason) in refused {
            let error = set_key(&mut table.clone(), key, Value::from(1)).expect_err(key);
            let text = error.to_string();
            assert!(text.starts_with(&format!("--set `{key}`: ")), "{text}");
            assert!(text.contains(reason), "{key}: {text}");
        }
        // --set: the file's agents keep their folder when a key inside one
        // is set, and not when the list or an element is given.
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("s.toml");
        std::fs::write(&file, text).unwrap();
        let folder = file.parent().unwrap().canonicalize().unwrap();
        let sets = |s: &[&str]| load(Some(&file), &strings(s), None);
        let scenario = sets(&["agent.0.params.k=7"]).expect("valid");
        assert_eq!(scenario.agent[0].params["k"], Value::from(7));
        assert_eq!(scenario.agent[0].dir, folder);
        let element = sets(&["agent.0={id = 2, command = [\"a\"]}"]).expect("valid");
        assert_eq!(element.agent[0].dir, working_dir());
        let err = sets(&["agent.5.params.k=7"]).unwrap_err().to_string();
        assert!(
            err.contains("--set `agent.5.params.k=7`: `agent` has no element 5: it has 2"),
            "{err}"
        );
        let err = sets(&["agent.0.params.k=[1]"]).unwrap_err().to_string();
        assert!(err.contains("agent[0].params.k = [1]"), "{err}");
    }

    /// A file under the system temp dir, unique to this process and test.
    fn temp_file(name: &str, contents: &str) -> PathBuf {
        let path =
            std::env::temp_dir().join(format!("swarm-scenario-{}-{name}.toml", std::process::id()));
        std::fs::write(&path, contents).expect("write temp file");
        path
    }
}

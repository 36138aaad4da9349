//! robot-agent's robot: the paper's controllers ([`crate::controllers`])
//! on the agent library's loop (`swarm_agent::serve`), the one loop every
//! Rust agent runs.

use swarm_agent::serve::serve;
pub use swarm_agent::serve::{Act, AgentConfig, AgentError};
use swarm_agent::{Context, Controller, DVec3, Decision};
use swarm_protocol::{Domain, RobotId, RunConfig};

use swarm_model::task::Task;

use crate::controllers::{ControllerKind, ControllerParams, consensus, decide_for_task};

/// Robot `id`'s controller for a run, from the run's config alone (the
/// anchor runs none).
pub fn controller_of(id: RobotId, config: &RunConfig) -> ControllerParams {
    // An unknown code is not ours to guess: stay put.
    let kind = config
        .controller()
        .unwrap_or(ControllerKind::Static)
        .of_robot(id, config.anchor);
    ControllerParams {
        kind,
        max_speed_km_s: config.max_speed_km_s,
        dt_s: config.dt_s,
        lambda_steps: config.lambda_steps,
        clamp_to_target: config.clamp_to_target != 0,
        n_min: config.n_min,
        range_step_km: config.range_step_km,
        max_range_km: config.max_range_km,
    }
}

/// The built-in controllers as the library's [`Controller`]: each run's
/// kind and settings come from its config, the law from the processes'
/// task (`SWARM_TASK`).
pub struct Builtin {
    params: ControllerParams,
    task: Task,
    /// The consensus's value, this run.
    value: f64,
}

impl Builtin {
    pub fn new(task: Task) -> Self {
        Self {
            params: controller_of(0, &RunConfig::default()),
            task,
            value: 0.0,
        }
    }
}

impl Default for Builtin {
    /// The paper's rendezvous.
    fn default() -> Self {
        Self::new(Task::default())
    }
}

impl Controller for Builtin {
    fn on_run(&mut self, context: &mut Context) {
        self.params = controller_of(context.id, &context.config);
        self.value = context.setup.task_value;
    }

    fn decide(&mut self, detections: &[DVec3], range_km: f64, context: &mut Context) -> Decision {
        if let Task::Consensus(task) = &self.task {
            self.talk(&task.value.clone(), context);
        }
        decide_for_task(&self.task, &self.params, detections, range_km)
    }
}

impl Builtin {
    /// Consensus: the value updated on what was heard, reported under the
    /// task's `value` name (and the messages heard, as `heard`) and sent. A run without a radio refuses the
    /// message, and the value stays.
    fn talk(&mut self, name: &str, context: &mut Context) {
        let heard: Vec<(f64, f64)> = context
            .inbox
            .iter()
            .filter_map(|m| consensus::decode(&m.payload))
            .collect();
        self.value = consensus::update(self.value, &heard);
        context.log(name, self.value);
        context.log("heard", context.inbox.len() as f64);
        let _ = context.send(&consensus::encode(self.value, heard.len()));
    }
}

/// Serves runs of `task` until the radar says the processes are shutting
/// down; returns the ticks answered.
pub fn run(domain: &Domain, config: &AgentConfig, task: Task) -> Result<u64, AgentError> {
    run_with(domain, config, task, Act::Send)
}

/// [`run`], with `act` deciding what becomes of each command (the
/// misbehaving fixtures of tests/fixtures/agents/).
pub fn run_with(
    domain: &Domain,
    config: &AgentConfig,
    task: Task,
    act: impl FnMut(swarm_protocol::Command) -> Act,
) -> Result<u64, AgentError> {
    serve(domain, config.clone(), &mut Builtin::new(task), act)
}

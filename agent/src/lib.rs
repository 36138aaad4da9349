//! One robot of a swarm run, in Rust: a controller is one function.
//!
//! ```no_run
//! use swarm_agent::{Context, DVec3, Decision, run_agent};
//!
//! fn main() -> std::process::ExitCode {
//!     run_agent(|detections: &[DVec3], range_km: f64, context: &mut Context| {
//!         // Head for the mean of what this robot sees, `gain` times its
//!         // distance per second (the world caps the speed at Ms).
//!         let gain = context.params.f64_or("gain", 1.0);
//!         let mean = detections.iter().sum::<DVec3>() / detections.len().max(1) as f64;
//!         Decision::new(mean * gain, range_km)
//!     })
//! }
//! ```
//!
//! [`run_agent`] reads the protocol's arguments (PROTOCOL.md: `--domain D
//! --root R --robots N --id I` or the `SWARM_*` variables, and the
//! `[[agent]]`'s `params` from `SWARM_PARAMS`), opens the robot's ports,
//! says it is ready, then serves every run of the processes' life: per
//! tick it waits for its detections (with a timeout: a wake-up can be
//! lost), takes the newest, asks the controller and sends the command for
//! that run and tick; it leaves cleanly when told to stop. A controller
//! that keeps state implements [`Controller`], whose [`Controller::on_run`]
//! is called at the start of every run (campaigns reuse the process across
//! runs) and is given to [`run_controller`]. `robot-agent` is this loop
//! with the paper's controllers.

mod args;
mod context;
mod controller;
mod params;
mod patience;
mod radio;
pub mod serve;
mod wake_times;

use std::process::ExitCode;

pub use args::{AgentArgs, ArgsError};
pub use context::Context;
pub use controller::{Controller, Decide, Decision};
pub use glam::DVec3;
pub use params::{PARAMS_VARIABLE, Param, Params, ParamsError};
pub use radio::{Message, SendError};
pub use serve::{AgentConfig, AgentError};
pub use swarm_protocol::{RobotSetup, RunConfig};

/// The whole agent for a controller that is one function
/// `decide(detections, range_km, context) -> Decision` (see
/// [`Controller::decide`]): [`run_controller`] with no new-run hook.
pub fn run_agent<F>(decide: F) -> ExitCode
where
    F: FnMut(&[DVec3], f64, &mut Context) -> Decision,
{
    run_controller(Decide(decide))
}

/// The whole agent: reads the protocol's arguments and `SWARM_PARAMS`,
/// connects, says ready, serves every run of the processes' life with
/// `controller` and leaves cleanly (exit 0). Missing or wrong arguments and
/// a connection the run refuses are printed and exit 2; a failure while
/// serving exits 1. A panic in the controller ends the process: the world
/// destroys the robot and the run goes on.
pub fn run_controller(mut controller: impl Controller) -> ExitCode {
    // Before any iceoryx2 call: its warnings are not for the user.
    swarm_protocol::iceoryx_log::init();
    prefer_batch_scheduling();
    let started = AgentArgs::from_env()
        .map_err(|e| e.to_string())
        .and_then(|args| {
            let domain = args.domain().map_err(|e| e.to_string())?;
            let params = Params::from_env().map_err(|e| e.to_string())?;
            let config = AgentConfig {
                id: args.id,
                robots: args.robots,
                params,
            };
            serve::Connection::open(&domain, config).map_err(|e| e.to_string())
        });
    let connection = match started {
        Ok(connection) => connection,
        Err(e) => {
            eprintln!("swarm_agent: {e}");
            return ExitCode::from(2);
        }
    };
    match connection.serve(&mut controller, serve::Act::Send) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("swarm_agent: {e}");
            ExitCode::FAILURE
        }
    }
}

/// Runs this process under SCHED_BATCH: a woken robot then no longer
/// preempts the radar in the middle of its fan-out, which made a lockstep
/// tick markedly cheaper on 2 cores (BENCHMARKS.md). It needs no privilege;
/// if it fails the robot runs as it is.
pub fn prefer_batch_scheduling() {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: plain system call on this process with a valid parameter.
    let _ = unsafe { libc::sched_setscheduler(0, libc::SCHED_BATCH, &param) };
}

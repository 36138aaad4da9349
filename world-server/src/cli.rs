//! `world-server`: the run's ground truth, started by the orchestrator (or by hand).

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;
use swarm_protocol::ProcessArgs;

use crate::server::run;

/// Ground truth of a swarm run: applies the dynamics and the noise and
/// publishes each tick's frame over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "world-server", version)]
pub struct Args {
    #[command(flatten)]
    pub process: ProcessArgs,
}

pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let _ = rustix::thread::set_name(c"world-server");
    // Before any iceoryx2 call: its warnings are not for the user.
    swarm_protocol::iceoryx_log::init();
    let args = Args::parse_from(args);
    let task = match swarm_protocol::task_from_env() {
        Ok(task) => task,
        Err(e) => {
            eprintln!("world-server: {e}");
            return ExitCode::from(2);
        }
    };
    args.process
        .serve("world-server", |domain, robots| run(domain, robots, &task))
}

//! `radar-emulator`: the run's radars, started by the orchestrator (or by hand).

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;
use swarm_protocol::ProcessArgs;

use crate::server::run;

/// The variable-range radars of a swarm run: noisy, anonymous relative
/// positions for each robot, over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "radar-emulator", version)]
pub struct Args {
    #[command(flatten)]
    pub process: ProcessArgs,
    /// Threads for the detections of a large tick (0: one per core). The
    /// detections are the same on any number.
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
}

pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let _ = rustix::thread::set_name(c"radar-emulator");
    // Before any iceoryx2 call: its warnings are not for the user.
    swarm_protocol::iceoryx_log::init();
    let args = Args::parse_from(args);
    let threads = match args.threads {
        0 => std::thread::available_parallelism().map_or(1, usize::from),
        n => n,
    };
    args.process.serve("radar-emulator", |domain, robots| {
        run(domain, robots, threads)
    })
}

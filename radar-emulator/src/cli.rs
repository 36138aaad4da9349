//! `radar-emulator`: the run's radars, started by the orchestrator (or by hand).

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;
use swarm_protocol::Domain;

use crate::server::run;

/// The variable-range radars of a swarm run: noisy, anonymous relative
/// positions for each robot, over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "radar-emulator", version)]
pub struct Args {
    /// The run's iceoryx2 domain prefix.
    #[arg(long)]
    pub domain: String,
    /// The run's iceoryx2 root path.
    #[arg(long)]
    pub root: String,
    /// N, the run's robot count (each run's settings come from the
    /// orchestrator's run config).
    #[arg(long)]
    pub robots: u32,
}

pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let _ = rustix::thread::set_name(c"radar-emulator");
    let args = Args::parse_from(args);
    let domain = match Domain::new(args.domain, args.root) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("radar-emulator: {e}");
            return ExitCode::from(2);
        }
    };
    match run(&domain, args.robots) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

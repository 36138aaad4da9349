//! `world-server`: the run's ground truth, started by the orchestrator (or by hand).

use std::ffi::OsString;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::Parser;
use swarm_protocol::Domain;

use crate::server::run;
use crate::world::WorldParams;

/// Ground truth of a swarm run: applies the dynamics and the noise and
/// publishes each tick's frame over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "world-server", version)]
pub struct Args {
    /// The run's iceoryx2 domain prefix.
    #[arg(long)]
    pub domain: String,
    /// The run's iceoryx2 root path.
    #[arg(long)]
    pub root: String,
    /// The world's parameters, as JSON (see `WorldParams`).
    #[arg(long)]
    pub config: PathBuf,
}

pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let _ = rustix::thread::set_name(c"world-server");
    let args = Args::parse_from(args);
    let domain = match Domain::new(args.domain, args.root) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("world-server: {e}");
            return ExitCode::from(2);
        }
    };
    let params: WorldParams = match std::fs::read_to_string(&args.config)
        .map_err(|e| e.to_string())
        .and_then(|text| serde_json::from_str(&text).map_err(|e| e.to_string()))
    {
        Ok(p) => p,
        Err(e) => {
            eprintln!("world-server: cannot read {}: {e}", args.config.display());
            return ExitCode::from(2);
        }
    };
    match run(&domain, params) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("{e}");
            ExitCode::FAILURE
        }
    }
}

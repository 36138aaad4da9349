//! `swarm`, a multi-call binary: started as `robot-agent`, `world-server` or
//! `radar-emulator` (argv[0], as the orchestrator spawns them) it is that
//! process; otherwise it is the orchestrator's CLI.

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let arg0 = std::env::args_os().next().unwrap_or_default();
    let role = Path::new(&arg0)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_owned();
    match role.as_str() {
        "robot-agent" => robot_agent::cli::main(std::env::args_os()),
        "world-server" => world_server::cli::main(std::env::args_os()),
        "radar-emulator" => radar_emulator::cli::main(std::env::args_os()),
        _ => orchestrator::cli::main(),
    }
}

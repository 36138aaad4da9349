//! `swarm`, a multi-call binary: started as `robot-agent`, `world-server` or
//! `radar-emulator` (argv[0], as the orchestrator spawns them) it is that
//! process (or `swarm-floor-echo`, the far end of `swarm bench --floor`);
//! otherwise it is the orchestrator's CLI. A panic anywhere exits
//! 1, the documented code of an internal error, after the usual message
//! (but a stdout that cannot be written exits 3, with one line).

use std::path::Path;
use std::process::ExitCode;

fn main() -> ExitCode {
    let arg0 = std::env::args_os().next().unwrap_or_default();
    let role = Path::new(&arg0)
        .file_name()
        .and_then(|n| n.to_str())
        .unwrap_or_default()
        .to_owned();
    let run = move || match role.as_str() {
        "robot-agent" => robot_agent::cli::main(std::env::args_os()),
        "world-server" => world_server::cli::main(std::env::args_os()),
        "radar-emulator" => radar_emulator::cli::main(std::env::args_os()),
        // Started only by `swarm bench --floor`: the other end of its hop.
        orchestrator::bench::floor::ECHO_PROGRAM => {
            orchestrator::bench::floor::echo_main(std::env::args_os())
        }
        _ => {
            orchestrator::install_stdout_hook();
            orchestrator::main()
        }
    };
    std::panic::catch_unwind(run)
        .unwrap_or_else(|_| ExitCode::from(orchestrator::panic_exit_code()))
}

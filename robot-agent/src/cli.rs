//! `robot-agent`: one robot, started by the orchestrator (or by hand).

use std::ffi::OsString;
use std::process::ExitCode;

use clap::Parser;
use swarm_protocol::ProcessArgs;

use crate::agent::{AgentConfig, run};

/// One robot of a swarm run: reads its own detections, runs its controller,
/// sends its command, all over iceoryx2 shared memory.
#[derive(Debug, Parser)]
#[command(name = "robot-agent", version)]
pub struct Args {
    #[command(flatten)]
    pub process: ProcessArgs,
    /// This robot's id, 1..=robots.
    #[arg(long)]
    pub id: u32,
}

pub fn main(args: impl IntoIterator<Item = OsString>) -> ExitCode {
    let _ = rustix::thread::set_name(c"robot-agent");
    // Before any iceoryx2 call: its warnings are not for the user.
    swarm_protocol::iceoryx_log::init();
    // Under SCHED_BATCH, as every agent of the library (BENCHMARKS.md).
    swarm_agent::prefer_batch_scheduling();
    let args = Args::parse_from(args);
    let domain = match args.process.domain() {
        Ok(d) => d,
        Err(e) => {
            eprintln!("robot-agent: {e}");
            return ExitCode::from(2);
        }
    };
    if args.id == 0 || args.id > args.process.robots {
        eprintln!(
            "robot-agent: --id {} is outside 1..={}",
            args.id, args.process.robots
        );
        return ExitCode::from(2);
    }
    let task = match swarm_protocol::task_from_env() {
        Ok(task) => task,
        Err(e) => {
            eprintln!("robot-agent: {e}");
            return ExitCode::from(2);
        }
    };
    let config = AgentConfig::new(args.id, args.process.robots);
    args.process.wait_for_gate();
    match run(&domain, &config, task) {
        Ok(_) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("robot-agent {}: {e}", args.id);
            ExitCode::FAILURE
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::process_args::AGENT_ARGUMENTS;

    /// The arguments `swarm protocol` says an agent gets are the ones
    /// `robot-agent` takes.
    #[test]
    fn the_described_agent_arguments_parse() {
        let given = AGENT_ARGUMENTS.map(|a| match a {
            "<prefix>" => "iox2_sw_x_",
            "<root>" => "/tmp/x",
            "<N>" => "7",
            "<id>" => "3",
            flag => flag,
        });
        let args = Args::try_parse_from(std::iter::once("robot-agent").chain(given)).unwrap();
        assert_eq!(
            (
                args.process.domain.as_str(),
                args.process.root.as_str(),
                args.process.robots,
                args.id
            ),
            ("iox2_sw_x_", "/tmp/x", 7, 3)
        );
        assert!(!args.process.gated);
    }
}

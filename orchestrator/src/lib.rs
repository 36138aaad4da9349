//! The `swarm` binary: the command line ([`cli`]), what each command does
//! ([`commands`]), the one error type and its exit codes ([`error`]), and
//! the benchmark ([`bench`]). Runs, campaigns and reports are the
//! `swarm-engine`, `swarm-campaign` and `swarm-reports` crates; this crate
//! only wires them to the command line.

pub mod bench;
pub mod cli;
pub mod commands;
pub mod error;
pub mod in_process;
pub mod summary_text;

pub use error::{CliError, exit_codes};

/// `swarm`'s command line, run to its exit code.
pub fn main() -> std::process::ExitCode {
    use clap::Parser;
    let cli = cli::Cli::parse();
    let (command, result) = commands::dispatch(cli);
    match result {
        Ok(()) => std::process::ExitCode::from(exit_codes::OK),
        Err(error) => {
            eprintln!("{command}: {error}");
            std::process::ExitCode::from(error.exit_code())
        }
    }
}

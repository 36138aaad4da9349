//! The `swarm` binary: the command line ([`cli`]), what each command does
//! ([`commands`]), the one error type and its exit codes ([`error`]), a
//! run's progress on a terminal ([`progress`]), its recording
//! ([`recorder`]) and its summary in words ([`summary_text`]), and the
//! benchmark ([`bench`]). Runs, campaigns and reports are the
//! `swarm-engine`, `swarm-campaign` and `swarm-reports` crates; this crate
//! only wires them to the command line.

pub mod bench;
pub mod campaign_progress;
pub mod cli;
pub mod commands;
pub mod control;
pub mod error;
pub mod in_process;
pub mod placement;
pub mod progress;
pub mod recorder;
pub mod sdk_log;
pub mod summary_text;

pub use error::{CliError, exit_codes};

/// `swarm`'s command line, run to its exit code.
pub fn main() -> std::process::ExitCode {
    use clap::Parser;
    swarm_engine::console::install(print_to_stderr);
    // iceoryx2 logs only fatal errors, in this process and (as it is given
    // this process's level) in every child, unless asked for more.
    if let Some(bad) = swarm_protocol::iceoryx_log::init() {
        eprintln!(
            "swarm: warning: {}={bad:?} is not a level (trace, debug, info, warn, error, fatal); iceoryx2 logs only fatal errors",
            swarm_protocol::iceoryx_log::ENV
        );
    }
    let cli = cli::Cli::parse();
    if cli.verbose() {
        swarm_protocol::iceoryx_log::set(swarm_protocol::iceoryx_log::VERBOSE);
    }
    let json = cli.wants_json();
    let (command, result) = commands::dispatch(cli);
    match result {
        Ok(()) => std::process::ExitCode::from(exit_codes::OK),
        Err(error) => {
            eprintln!("{command}: {error}");
            if json && !error.answered() {
                // A script that parses stdout gets an answer either way.
                let answer = serde_json::json!({
                    "error": format!("{command}: {error}"),
                    "exit_code": error.exit_code(),
                });
                use std::io::Write;
                let _ = writeln!(std::io::stdout(), "{answer}");
            }
            std::process::ExitCode::from(error.exit_code())
        }
    }
}

/// The engine's text on `swarm`'s stderr: a run's processes' lines
/// prefixed with their labels, its warnings as `swarm`'s (stdout stays the
/// command's own).
fn print_to_stderr(text: swarm_engine::console::Text<'_>) {
    use std::io::Write;
    use swarm_engine::console::Text;
    progress::above_the_bar(|| {
        let mut err = std::io::stderr().lock();
        let _ = match text {
            Text::Output { from, line } => writeln!(err, "[{from}] {line}"),
            Text::Warning(warning) => writeln!(err, "swarm: warning: {warning}"),
        };
    });
}

/// Whether stdout failed (full, closed): a panic of `println!` says so, and
/// the binary exits with [`exit_codes::RUN_FAILED`] instead of 1.
static STDOUT_FAILED: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// Turns a failed write to stdout (`swarm run --json > /dev/full`, a
/// closed pipe) into one line on stderr instead of a panic's message; every
/// other panic is reported as usual.
pub fn install_stdout_hook() {
    let default = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        let message = info
            .payload()
            .downcast_ref::<String>()
            .map(String::as_str)
            .or_else(|| info.payload().downcast_ref::<&str>().copied())
            .unwrap_or_default();
        if let Some(why) = message.strip_prefix("failed printing to stdout: ") {
            STDOUT_FAILED.store(true, std::sync::atomic::Ordering::Relaxed);
            eprintln!("swarm: cannot write to stdout: {why}");
        } else {
            default(info);
        }
    }));
}

/// The exit code of a panic: the stdout's failure, or an internal error.
pub fn panic_exit_code() -> u8 {
    if STDOUT_FAILED.load(std::sync::atomic::Ordering::Relaxed) {
        exit_codes::RUN_FAILED
    } else {
        exit_codes::INTERNAL
    }
}

//! The arguments every process of a run takes: its domain and N. Each
//! run's settings then come over shared memory (`RunConfig`).

use crate::{Domain, DomainError};

/// What a robot's program is started with, in this order: [`ProcessArgs`]
/// then the robot's `--id` (`robot-agent`'s arguments; a scenario's
/// `[[agent]]` program gets the same). The `<...>` are placeholders.
pub const AGENT_ARGUMENTS: [&str; 8] = [
    "--domain", "<prefix>", "--root", "<root>", "--robots", "<N>", "--id", "<id>",
];

#[derive(Debug, Clone, clap::Args)]
pub struct ProcessArgs {
    /// The run's iceoryx2 domain prefix.
    #[arg(long)]
    pub domain: String,
    /// The run's iceoryx2 root path.
    #[arg(long)]
    pub root: String,
    /// N, the runs' robot count.
    #[arg(long)]
    pub robots: u32,
    /// Connect only once stdin closes: the orchestrator starts its
    /// processes before it creates the run's services (a fork of a process
    /// holding thousands of them is slow) and closes stdin when they exist.
    #[arg(long, hide = true)]
    pub gated: bool,
}

impl ProcessArgs {
    /// Waits, if `--gated`, until the orchestrator opens the gate (closes
    /// this process's stdin); an orchestrator that died opens it too.
    pub fn wait_for_gate(&self) {
        if self.gated {
            let _ = std::io::copy(&mut std::io::stdin().lock(), &mut std::io::sink());
        }
    }

    pub fn domain(&self) -> Result<Domain, DomainError> {
        Domain::new(self.domain.clone(), self.root.clone())
    }

    /// A process's `main` around its `run`: a bad domain is exit 2, an
    /// error of `run` exit 1, each said on stderr by `name`.
    pub fn serve<E: std::fmt::Display>(
        &self,
        name: &str,
        run: impl FnOnce(&Domain, u32) -> Result<u64, E>,
    ) -> std::process::ExitCode {
        let domain = match self.domain() {
            Ok(d) => d,
            Err(e) => {
                eprintln!("{name}: {e}");
                return std::process::ExitCode::from(2);
            }
        };
        self.wait_for_gate();
        match run(&domain, self.robots) {
            Ok(_) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("{e}");
                std::process::ExitCode::FAILURE
            }
        }
    }
}

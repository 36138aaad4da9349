//! The one error of `swarm`'s commands, and the exit code of each kind: a
//! contract, documented in README.md.

use swarm_campaign::{CampaignError, MergeError};
use swarm_engine::{RunError, ScenarioError};
use swarm_reports::live::LiveError;
use swarm_reports::plot::PlotError;
use swarm_reports::recording::RecordingError;
use swarm_results::ResultsError;

/// The exit codes of `swarm`.
pub mod exit_codes {
    /// The command did its job (a run completed, whether or not the robots
    /// met).
    pub const OK: u8 = 0;
    /// Unexpected internal failure (a bug, a panic).
    pub const INTERNAL: u8 = 1;
    /// Bad input: nothing was started.
    pub const BAD_INPUT: u8 = 2;
    /// The run could not complete: a process of the run died, a start
    /// failed, it stalled, or its outputs could not be written.
    pub const RUN_FAILED: u8 = 3;
    /// The run completed and its files are kept, but its score command
    /// (`[task] score`) gave no score: the summary says why.
    pub const SCORE_FAILED: u8 = 4;
    /// Interrupted by SIGINT, SIGTERM, SIGHUP or SIGQUIT; stopped and
    /// cleaned up (`swarm run` keeps the ticks it had in its outputs).
    pub const INTERRUPTED: u8 = 130;
}

#[derive(Debug, thiserror::Error)]
pub enum CliError {
    #[error("bad scenario: {0}")]
    Scenario(#[from] ScenarioError),
    /// `swarm host` could not serve (no token, an address it cannot
    /// listen on).
    #[error("{0}")]
    Host(swarm_hosts::DaemonError),
    #[error("bad {option}: {source}")]
    Option {
        option: &'static str,
        #[source]
        source: ResultsError,
    },
    #[error("bad --domain-tag {0:?}: use 1 to 10 lowercase letters or digits")]
    DomainTag(String),
    /// A campaign (or a merge) whose tables are written but some of whose
    /// runs failed outside the robots: a scheduler must see it.
    #[error("{failed}; {hint}")]
    FailedRuns { failed: String, hint: String },
    #[error("bad --cpus: CPU {cpu} is not one this process may use; it may use CPUs {allowed}")]
    Cpus { cpu: usize, allowed: String },
    #[error(transparent)]
    Run(#[from] RunError),
    /// `swarm run` interrupted after its first tick: its outputs hold the
    /// ticks up to `tick`.
    #[error(
        "interrupted at tick {tick}; the run was stopped and cleaned up{}",
        kept_clause(*.tick, .kept)
    )]
    Interrupted {
        tick: u64,
        /// The run's `--out` folder and `--record` file, if any.
        kept: Vec<std::path::PathBuf>,
    },
    /// The run completed and its outputs are written (its summary says
    /// `task.score_error`), but its score command gave no score.
    #[error("the run completed{}, but {error}", score_kept_clause(.kept.as_deref()))]
    Score {
        error: swarm_engine::score_command::ScoreError,
        /// The run's `--out` folder; none when it had no --out (its
        /// scratch folder is gone).
        kept: Option<std::path::PathBuf>,
    },
    /// The run completed, but its outputs could not be written.
    #[error(transparent)]
    Output(ResultsError),
    #[error(transparent)]
    Campaign(#[from] CampaignError),
    #[error(transparent)]
    Merge(#[from] MergeError),
    #[error(transparent)]
    Plot(#[from] PlotError),
    #[error(transparent)]
    Recording(#[from] RecordingError),
    #[error(transparent)]
    Live(#[from] LiveError),
    #[error("bad {option} {value}: it must be a number above 0{zero}")]
    Rate {
        option: &'static str,
        value: f64,
        /// ", or 0" where 0 means "unpaced".
        zero: &'static str,
    },
    #[error("cannot find its own executable: {0}")]
    Executable(std::io::Error),
    #[error(transparent)]
    Floor(#[from] crate::bench::floor::FloorError),
    /// The run refused the request (it is unaffected).
    #[error("refused: {0}")]
    ControlRefused(String),
    /// No run of this user's has the tag, or it did not answer.
    #[error("{0}")]
    ControlUnreachable(String),
}

/// Where a run whose score failed keeps its files.
fn score_kept_clause(kept: Option<&std::path::Path>) -> String {
    match kept {
        Some(dir) => format!(" and its files are kept in {}", dir.display()),
        None => " (with --out DIR its files would be kept for another try)".to_owned(),
    }
}

/// Where an interrupted run's ticks were kept, as the end of its message.
fn kept_clause(tick: u64, kept: &[std::path::PathBuf]) -> String {
    if kept.is_empty() {
        return String::new();
    }
    let places: Vec<String> = kept.iter().map(|p| p.display().to_string()).collect();
    format!(
        "; ticks 0 to {tick} kept in {} (the summary says \"interrupted\": true)",
        places.join(" and ")
    )
}

impl CliError {
    /// Whether stdout already has the command's answer (a scored run's
    /// summary, its `task.score_error` saying what failed), so `--json`
    /// adds no error object after it.
    pub fn answered(&self) -> bool {
        matches!(self, Self::Score { .. })
    }

    pub fn exit_code(&self) -> u8 {
        use exit_codes::*;
        match self {
            Self::Scenario(_)
            | Self::Option { .. }
            | Self::DomainTag(_)
            | Self::Cpus { .. }
            | Self::Live(_)
            | Self::Rate { .. }
            | Self::ControlRefused(_)
            | Self::Host(_) => BAD_INPUT,
            Self::ControlUnreachable(_) => RUN_FAILED,
            // A recording, a figure's folder: a bad input file.
            Self::Plot(_) | Self::Recording(_) => BAD_INPUT,
            Self::Run(RunError::Interrupted { .. }) | Self::Interrupted { .. } => INTERRUPTED,
            Self::Run(_) | Self::Output(_) | Self::FailedRuns { .. } => RUN_FAILED,
            Self::Campaign(CampaignError::Interrupted { .. }) => INTERRUPTED,
            Self::Campaign(e) if e.is_bad_input() => BAD_INPUT,
            Self::Campaign(_) => RUN_FAILED,
            Self::Merge(e) if e.is_bad_input() => BAD_INPUT,
            // OUT could not be written.
            Self::Merge(_) => RUN_FAILED,
            Self::Executable(_) => INTERNAL,
            Self::Score { .. } => SCORE_FAILED,
            Self::Floor(crate::bench::floor::FloorError::Interrupted) => INTERRUPTED,
            Self::Floor(_) => RUN_FAILED,
        }
    }
}

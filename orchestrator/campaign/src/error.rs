//! Why a campaign was refused or stopped.

use std::path::PathBuf;

use swarm_results::{RUNS_FILE, ResultsError};

use crate::config;

#[derive(Debug, thiserror::Error)]
pub enum CampaignError {
    #[error(transparent)]
    Config(#[from] config::CampaignError),
    #[error("{0}")]
    Folder(ResultsError),
    #[error("--jobs must be at least 1")]
    NoJobs,
    #[error("--record-cells {cell}: the campaign has cells 0..{cells}")]
    NoSuchCell { cell: usize, cells: usize },
    #[error(
        "{} already holds a campaign ({RUNS_FILE}); pass --resume to finish it, or choose another --out",
        dir.display()
    )]
    Exists { dir: PathBuf },
    #[error("cannot --resume {}: {why}", dir.display())]
    Resume { dir: PathBuf, why: String },
    #[error(
        "{} is in use by another campaign ({holder}); wait for it to finish, or choose another --out",
        dir.display()
    )]
    Locked { dir: PathBuf, holder: String },
    #[error("cannot append to {}: {source}", path.display())]
    Records {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    #[error("{0}")]
    Tables(ResultsError),
    #[error("interrupted after {ran} of {total} runs; finish with: {resume}")]
    Interrupted {
        ran: usize,
        total: usize,
        /// The command that finishes the campaign.
        resume: String,
    },
}

impl CampaignError {
    /// Whether the campaign was refused before any run started.
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            Self::Config(_)
                | Self::Folder(_)
                | Self::NoJobs
                | Self::NoSuchCell { .. }
                | Self::Exists { .. }
                | Self::Resume { .. }
                | Self::Locked { .. }
        )
    }
}

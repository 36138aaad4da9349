//! The arguments every process of a run takes: its domain and N. Each
//! run's settings then come over shared memory (`RunConfig`).

use crate::{Domain, DomainError};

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
}

impl ProcessArgs {
    pub fn domain(&self) -> Result<Domain, DomainError> {
        Domain::new(self.domain.clone(), self.root.clone())
    }
}

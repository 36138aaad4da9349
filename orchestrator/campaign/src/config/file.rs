//! The campaign file as written, before resolution.

use std::collections::BTreeMap;

use serde::Deserialize;
use toml::Table;

/// The file as written, before resolution.
#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct CampaignFile {
    pub(super) name: Option<String>,
    pub(super) runs: Option<u32>,
    pub(super) seed: Option<u64>,
    pub(super) scenario: Option<String>,
    pub(super) base: Option<Table>,
    #[serde(default)]
    pub(super) grid: Table,
    /// Names for a grid axis's values in the tables, e.g. `failure =
    /// ["none", "1 random"]`: one per value.
    #[serde(default)]
    pub(super) labels: BTreeMap<String, Vec<String>>,
    #[serde(default)]
    pub(super) paper: Vec<PaperRow>,
    /// Summary fields to tabulate beside the built-in columns
    /// (`crate::metrics`).
    #[serde(default)]
    pub(super) metrics: Vec<String>,
}

#[derive(Debug, Deserialize)]
#[serde(deny_unknown_fields)]
pub(super) struct PaperRow {
    #[serde(default)]
    pub(super) cell: Table,
    pub(super) success: Option<f64>,
    pub(super) rendezvous_time_s: Option<f64>,
    pub(super) wall_s: Option<f64>,
}

//! A campaign's tables as their files hold them: `table.md` (with a note
//! under its title when it counts only part of the campaign) and
//! `table.csv`.

use std::path::{Path, PathBuf};

use swarm_results::{ResultsError, RunRecord, TABLE_CSV_FILE, TABLE_MD_FILE};

use crate::config::Campaign;
use crate::shard::{self, Shard};
use crate::table;

/// A campaign's tables, as their files hold them.
pub(crate) struct Tables {
    /// `table.md`.
    pub md: String,
    /// `table.csv`.
    pub csv: Vec<u8>,
}

impl Tables {
    /// Each table's file in `dir` and its bytes.
    pub fn files(&self, dir: &Path) -> [(PathBuf, &[u8]); 2] {
        [
            (dir.join(TABLE_MD_FILE), self.md.as_bytes()),
            (dir.join(TABLE_CSV_FILE), &self.csv),
        ]
    }
}

/// `table.md` and `table.csv` of `records` (sorted by cell and run), with
/// `part` (a paragraph saying what part of the campaign they count) under
/// `table.md`'s title.
pub(crate) fn tables(
    campaign: &Campaign,
    records: &[RunRecord],
    part: Option<&str>,
) -> Result<Tables, ResultsError> {
    let rows = table::cell_rows(campaign, records);
    let mut table_md = table::table_markdown(campaign, &rows);
    if let Some(part) = part {
        let title_end = table_md.find("\n\n").map_or(0, |i| i + 2);
        table_md.insert_str(title_end, &format!("{part}\n\n"));
    }
    let axes: Vec<String> = campaign.axes.iter().map(|(key, _)| key.clone()).collect();
    let mut csv = Vec::new();
    swarm_results::campaign::write_table(Path::new(TABLE_CSV_FILE), &mut csv, &axes, &rows)?;
    Ok(Tables { md: table_md, csv })
}

/// What a shard's tables count.
pub(crate) fn shard_part(campaign: &Campaign, shard: Shard) -> String {
    format!(
        "Shard {shard}: this table counts this shard's {} runs only, of the campaign's {}; \
         `swarm campaign merge` joins the shards' folders into the campaign's.",
        shard.runs(campaign).len(),
        campaign.total_runs()
    )
}

/// What a partial merge's tables count: the `runs` merged, which shards
/// are missing and how to finish the campaign in `dir`.
pub(crate) fn partial_part(
    campaign: &Campaign,
    runs: usize,
    missing: &[Shard],
    dir: &Path,
) -> String {
    format!(
        "Partial: this table counts {runs} of the campaign's {} runs; shard{} {} {} missing. \
         Finish it with `swarm campaign {} --out {} --resume`.",
        campaign.total_runs(),
        if missing.len() == 1 { "" } else { "s" },
        shard::list(missing),
        if missing.len() == 1 { "is" } else { "are" },
        dir.join(swarm_results::CAMPAIGN_FILE).display(),
        dir.display()
    )
}

//! Everything a campaign is refused for is refused here, before any
//! process starts: the campaign file, the options, the folder (locked,
//! created fresh or checked for a resume), and what is left to run.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use swarm_results::{CAMPAIGN_FILE, RUNS_FILE, ResultsError, RunRecord, prepare_dir};

use crate::config::{self, Campaign};
use crate::differences::{describe, differences};
use crate::error::CampaignError;
use crate::jobs::Task;
use crate::outputs::write_all_or_none;
use crate::runner::CampaignOptions;
use crate::shard::{SHARD_FILE, Shard};
use crate::{folder, resume};

/// A campaign ready to run: its folder locked, its records read, its runs
/// to do listed.
pub struct Prepared {
    /// Held until the campaign ends.
    pub(crate) _lock: folder::FolderLock,
    /// Whether to record the runs of each cell, by cell index.
    pub(crate) record: Vec<bool>,
    pub(crate) campaign: Campaign,
    pub(crate) dir: PathBuf,
    pub(crate) jobs: usize,
    pub(crate) tag: String,
    pub(crate) shard: Option<Shard>,
    /// The runs recorded already.
    pub(crate) records: Vec<RunRecord>,
    /// The runs to do, cell by cell.
    pub(crate) tasks: Vec<Task>,
    /// What to warn of, each once.
    warnings: Vec<String>,
}

impl Prepared {
    /// What the campaign is about to do, as one line: `NAME: C cells × J
    /// runs, R recorded, T to run on K jobs, into DIR (domain tag TAG)`.
    pub fn plan(&self) -> String {
        let campaign = &self.campaign;
        let part = match self.shard {
            Some(shard) => format!(
                ", shard {shard}: {} of its {} runs",
                shard.runs(campaign).len(),
                campaign.total_runs()
            ),
            None => String::new(),
        };
        format!(
            "{}: {} cells × {} runs{part}, {} recorded, {} to run on {} jobs, into {} (domain tag {})",
            campaign.name,
            campaign.cells.len(),
            campaign.runs,
            self.records.len(),
            self.tasks.len(),
            self.jobs,
            self.dir.display(),
            self.tag
        )
    }

    /// What the campaign warns of before it runs: an empty shard, what a
    /// resume dropped or removed, the scenarios' own warnings.
    pub fn warnings(&self) -> &[String] {
        &self.warnings
    }

    /// The runs left to do.
    pub fn to_run(&self) -> usize {
        self.tasks.len()
    }
}

pub fn prepare(options: &CampaignOptions) -> Result<Prepared, CampaignError> {
    let campaign = config::load(&options.campaign, options.runs)?;
    let mut record = vec![false; campaign.cells.len()];
    for &cell in &options.record_cells {
        match record.get_mut(cell) {
            Some(r) => *r = true,
            None => {
                return Err(CampaignError::NoSuchCell {
                    cell,
                    cells: campaign.cells.len(),
                });
            }
        }
    }
    let jobs = match options.jobs {
        Some(0) => return Err(CampaignError::NoJobs),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let dir = options
        .out
        .clone()
        .unwrap_or_else(|| folder::default_dir(&campaign.name));
    let resolved = campaign.resolved_toml();
    // The folder is locked before anything in it is read or written, so
    // two campaigns started into one folder at once cannot both run.
    prepare_dir(&dir).map_err(CampaignError::Folder)?;
    let lock = folder::lock(&dir).map_err(|e| match e {
        folder::LockError::Held { holder } => CampaignError::Locked {
            dir: dir.clone(),
            holder,
        },
        folder::LockError::Io(e) => {
            CampaignError::Folder(ResultsError::write(dir.join(folder::LOCK_FILE), e))
        }
    })?;
    let mut resume_warnings = Vec::new();
    let records = if options.resume {
        let resume_err = |why: String| CampaignError::Resume {
            dir: dir.clone(),
            why,
        };
        let recorded = std::fs::read_to_string(dir.join(CAMPAIGN_FILE))
            .map_err(|e| resume_err(format!("cannot read its {CAMPAIGN_FILE}: {e}")))?;
        same_campaign(&recorded, &resolved, &dir, &options.campaign).map_err(resume_err)?;
        let recorded_shard = Shard::read(&dir).map_err(resume_err)?;
        if recorded_shard != options.shard {
            return Err(resume_err(shard_mismatch(recorded_shard, options.shard)));
        }
        let path = dir.join(RUNS_FILE);
        if let Some(shard) = options.shard
            && let Some(r) = folder::parse_records(&path, &campaign)
                .map_err(resume_err)?
                .records
                .iter()
                .map(|(r, _)| r)
                .find(|r| !shard.holds(&campaign, r.cell_index, r.run))
        {
            return Err(resume_err(format!(
                "its {RUNS_FILE} records cell {} run {}, which is not in shard {shard}",
                r.cell_index, r.run
            )));
        }
        // Checked: from here the resume changes the folder.
        let resumed = resume::read_records(&path, &campaign).map_err(resume_err)?;
        resume_warnings = resumed.warnings;
        resume_warnings.extend(resume::remove_stale_temporaries(&dir));
        resumed.records
    } else {
        if dir.join(RUNS_FILE).exists() {
            return Err(CampaignError::Exists { dir });
        }
        // Which shard the folder holds is written before the campaign, so
        // that a folder with a campaign.toml always says it.
        match options.shard {
            Some(shard) => shard.write(&dir),
            None => match std::fs::remove_file(dir.join(SHARD_FILE)) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
                    Err(ResultsError::write(dir.join(SHARD_FILE), e))
                }
                _ => Ok(()),
            },
        }
        .map_err(CampaignError::Folder)?;
        write_all_or_none(&[(dir.join(CAMPAIGN_FILE), resolved.as_bytes())])
            .map_err(CampaignError::Folder)?;
        Vec::new()
    };
    let tag = folder::campaign_tag(&resolved, &dir);
    if options.resume {
        swarm_engine::domains::remove_tagged(&tag);
    }
    swarm_engine::domains::remove_stale();
    if record.iter().any(|r| *r) {
        prepare_dir(&dir.join(folder::RECORDINGS_DIR)).map_err(CampaignError::Folder)?;
    }
    if options.keep_agent_values {
        prepare_dir(&dir.join(folder::AGENT_VALUES_DIR)).map_err(CampaignError::Folder)?;
    }
    let shard = options.shard;
    let tasks = tasks(&campaign, shard, &records);
    let mut warnings = Vec::new();
    if let Some(shard) = shard
        && shard.runs(&campaign).is_empty()
    {
        warnings.push(format!(
            "shard {shard} holds no run: the campaign has {} runs, fewer than {} shards",
            campaign.total_runs(),
            shard.count()
        ));
    }
    let scenario_warnings = campaign.cells.iter().flat_map(|c| c.scenario.warnings());
    let mut warned = BTreeSet::new();
    for warning in resume_warnings.into_iter().chain(scenario_warnings) {
        if warned.insert(warning.clone()) {
            warnings.push(warning);
        }
    }
    Ok(Prepared {
        _lock: lock,
        record,
        campaign,
        dir,
        jobs,
        tag,
        shard,
        records,
        tasks,
        warnings,
    })
}

/// The runs of `shard` (all without one) not in `records`, cell by cell: a
/// job's consecutive runs then mostly share N and reuse its processes.
fn tasks(campaign: &Campaign, shard: Option<Shard>, records: &[RunRecord]) -> Vec<Task> {
    let done: BTreeSet<(usize, u32)> = records.iter().map(|r| (r.cell_index, r.run)).collect();
    (0..campaign.cells.len())
        .flat_map(|cell| (0..campaign.runs).map(move |run| Task { cell, run }))
        .filter(|t| shard.is_none_or(|s| s.holds(campaign, t.cell, t.run)))
        .filter(|t| !done.contains(&(t.cell, t.run)))
        .collect()
}

/// Why a folder's shard refuses a resume with `--shard given`.
fn shard_mismatch(recorded: Option<Shard>, given: Option<Shard>) -> String {
    match (recorded, given) {
        (Some(recorded), Some(given)) => format!(
            "it holds shard {recorded} of its campaign, not --shard {given}; resume it with --shard {recorded}"
        ),
        (Some(recorded), None) => format!(
            "it holds shard {recorded} of its campaign ({SHARD_FILE}); resume it with --shard {recorded}"
        ),
        (None, Some(given)) => {
            format!("it holds a whole campaign, not --shard {given}; resume it without --shard")
        }
        (None, None) => unreachable!("the same shard"),
    }
}

/// Whether a folder's recorded `campaign.toml` is the campaign resolved
/// now: the same text, or text an older binary wrote that resolves to the
/// same (the grid's place in the file changed when case axes came). If not,
/// why: it is no campaign (the error, with its line), or which of its
/// keys differ from those of `given` (the campaign file), with both
/// values, and the command that resumes what the folder holds.
fn same_campaign(recorded: &str, resolved: &str, dir: &Path, given: &Path) -> Result<(), String> {
    if recorded == resolved {
        return Ok(());
    }
    let recorded_file = dir.join(CAMPAIGN_FILE);
    let campaign = config::from_toml_str(recorded, &recorded_file, None)
        .map_err(|e| format!("its {CAMPAIGN_FILE} is not a campaign: {e}"))?;
    let recorded = campaign.resolved_toml();
    if recorded == resolved {
        return Ok(());
    }
    let shard = Shard::read(dir)
        .ok()
        .flatten()
        .map_or_else(String::new, |s| format!(" --shard {s}"));
    Err(format!(
        "it holds a different campaign than {}: {}; to resume the campaign it holds: swarm campaign {}{shard} --out {} --resume",
        given.display(),
        describe(
            &differences(&recorded, resolved),
            &recorded_file.display().to_string(),
            &given.display().to_string()
        ),
        recorded_file.display(),
        dir.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_campaign_toml_of_an_older_layout_is_the_same_campaign() {
        let dir = Path::new("/nonexistent/campaign-folder");
        let text = "name = \"t\"\nruns = 3\nseed = 9\n[base]\nrobots = 4\n[grid]\n\
                    \"controller.kind\" = [\"P\", \"R\"]\n[labels]\n\"controller.kind\" = [\"p\", \"r\"]\n";
        let campaign = config::from_toml_str(text, &dir.join(CAMPAIGN_FILE), None).unwrap();
        let resolved = campaign.resolved_toml();
        let given = Path::new("t.toml");
        assert!(same_campaign(&resolved, &resolved, dir, given).is_ok());
        // Before case axes the grid came before [labels] (and [[paper]]):
        // the same campaign, another text.
        let older = "name = \"t\"\nruns = 3\nseed = 9\n\n[base]\nrobots = 4\n\n[grid]\n\
                     \"controller.kind\" = [\"P\", \"R\"]\n\n[labels]\n\"controller.kind\" = [\"p\", \"r\"]\n";
        assert_ne!(older, resolved);
        assert!(same_campaign(older, &resolved, dir, given).is_ok());
        // A garbled file: the TOML error and its line, not "different".
        let garbled = older.replace("[grid]", "[grid");
        let err = same_campaign(&garbled, &resolved, dir, given).unwrap_err();
        assert!(
            err.contains("campaign.toml is not a campaign")
                && err.contains("TOML parse error at line 8")
                && !err.contains("different"),
            "{err}"
        );
    }

    #[test]
    fn another_campaign_is_named_by_its_differing_keys_and_values_and_the_resume_it_needs() {
        let dir = Path::new("/nonexistent/campaign-folder");
        let text = "name = \"t\"\nruns = 3\nseed = 9\n[base]\nrobots = 4\n[grid]\n\
                    \"controller.kind\" = [\"P\", \"R\"]\n";
        let resolved = config::from_toml_str(text, &dir.join(CAMPAIGN_FILE), None)
            .unwrap()
            .resolved_toml();
        let other = text
            .replace("runs = 3", "runs = 4")
            .replace("robots = 4", "robots = 6");
        let err = same_campaign(&other, &resolved, dir, Path::new("t.toml")).unwrap_err();
        let recorded = "/nonexistent/campaign-folder/campaign.toml";
        for needle in [
            "different campaign than t.toml: ".to_owned(),
            format!("base.robots = 6 in {recorded}, 4 in t.toml"),
            format!("runs = 4 in {recorded}, 3 in t.toml"),
            format!(
                "to resume the campaign it holds: swarm campaign {recorded} --out /nonexistent/campaign-folder --resume"
            ),
        ] {
            assert!(err.contains(&needle), "lacks {needle:?}: {err}");
        }
    }
}

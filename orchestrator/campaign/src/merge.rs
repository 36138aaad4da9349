//! `swarm campaign merge OUT DIR...`: joins the folders of a campaign's
//! shards (`--shard I/K`) into one campaign folder, as if the campaign had
//! run whole: the same `campaign.toml`, `runs.jsonl` in table order and the
//! tables computed from every shard's records.
//!
//! Everything is checked before anything is written: every folder must be
//! a finished shard (every run of its shard recorded, no torn line, not in
//! use) of one resolved campaign, with one K, each shard once, no run
//! twice, and all K shards unless `partial`. The shards' folders are only
//! read. OUT is built in a temporary folder beside it and renamed into
//! place, so it appears whole or not at all.

use std::collections::BTreeMap;
use std::fs::File;
use std::path::{Path, PathBuf};

use swarm_results::{CAMPAIGN_FILE, RUNS_FILE, ResultsError, RunRecord, prepare_dir, write_atomic};

use crate::config::{self, Campaign};
use crate::differences::{describe, differences};
use crate::folder::{self, FolderLock, LockError};
use crate::outputs::write_all_or_none;
use crate::shard::{self, SHARD_FILE, Shard};
use crate::tables::{partial_part, tables};

/// The folder of a campaign's recordings (`--record-cells`).
const RECORDINGS: &str = folder::RECORDINGS_DIR;
/// The folders of a run's own files: its recording, its agents' values
/// (`--keep-agent-values`), each merged file by file.
const RUN_FOLDERS: [&str; 2] = [RECORDINGS, folder::AGENT_VALUES_DIR];

/// What a merge is asked to do.
#[derive(Debug, Clone)]
pub struct MergeOptions {
    /// The campaign folder to create: it must not exist, or be empty.
    pub out: PathBuf,
    /// The shards' folders.
    pub shards: Vec<PathBuf>,
    /// Merge even if some of the K shards are not given.
    pub partial: bool,
}

/// A merge that was written.
#[derive(Debug, Clone)]
pub struct Merged {
    pub dir: PathBuf,
    /// `table.md`'s text.
    pub table_md: String,
    pub name: String,
    /// The shards merged, in order, and those missing (only when partial).
    pub shards: Vec<Shard>,
    pub missing: Vec<Shard>,
    /// Runs merged, and the campaign's.
    pub runs: usize,
    pub total: usize,
    /// The merged runs that failed, by fault.
    pub failures: swarm_results::Failures,
}

#[derive(Debug, thiserror::Error)]
pub enum MergeError {
    /// A folder given to merge cannot be merged, and why.
    #[error("cannot merge {}: {why}", dir.display())]
    Folder { dir: PathBuf, why: String },
    /// OUT cannot be created.
    #[error("cannot merge into {}: {why}", dir.display())]
    Out { dir: PathBuf, why: String },
    #[error(
        "shard{} {} of campaign {name} missing (given: {}); add {}, or pass --partial to merge what there is",
        if missing.len() == 1 { "" } else { "s" },
        shard::list(missing),
        shard::list(given),
        if missing.len() == 1 { "its folder" } else { "their folders" }
    )]
    Missing {
        name: String,
        missing: Vec<Shard>,
        given: Vec<Shard>,
    },
    /// OUT could not be written.
    #[error("{0}")]
    Write(ResultsError),
}

impl MergeError {
    /// Whether the merge was refused before anything was written.
    pub fn is_bad_input(&self) -> bool {
        !matches!(self, Self::Write(_))
    }
}

/// A shard's folder, read and checked on its own.
struct ShardFolder {
    dir: PathBuf,
    shard: Shard,
    campaign: Campaign,
    resolved: String,
    /// (cell, run, line of runs.jsonl without its newline).
    lines: Vec<(usize, u32, String)>,
    records: Vec<RunRecord>,
    /// The files in its recordings/ and agent-values/ folders, by folder.
    run_files: Vec<(&'static str, PathBuf)>,
    /// No campaign runs or resumes in it while it is merged.
    _lock: Option<FolderLock>,
}

/// The command that finishes an interrupted shard in `dir`.
fn resume_command(dir: &Path, shard: Shard) -> String {
    format!(
        "swarm campaign {} --shard {shard} --out {} --resume",
        dir.join(CAMPAIGN_FILE).display(),
        dir.display()
    )
}

fn open(dir: &Path) -> Result<ShardFolder, MergeError> {
    let refuse = |why: String| MergeError::Folder {
        dir: dir.to_owned(),
        why,
    };
    if !dir.is_dir() {
        return Err(refuse(if dir.exists() {
            "not a folder".into()
        } else {
            "no such folder".into()
        }));
    }
    let campaign_path = dir.join(CAMPAIGN_FILE);
    let text = match std::fs::read_to_string(&campaign_path) {
        Ok(text) => text,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            return Err(refuse(format!(
                "not a campaign folder (no {CAMPAIGN_FILE})"
            )));
        }
        Err(e) => return Err(refuse(format!("cannot read its {CAMPAIGN_FILE}: {e}"))),
    };
    let lock = folder::lock_to_read(dir).map_err(|e| match e {
        LockError::Held { holder } => refuse(format!(
            "it is in use by a campaign ({holder}); wait for it to finish"
        )),
        LockError::Io(e) => refuse(format!("cannot lock it: {e}")),
    })?;
    let campaign = config::from_toml_str(&text, &campaign_path, None)
        .map_err(|e| refuse(format!("its {CAMPAIGN_FILE} is not a campaign: {e}")))?;
    let shard = match Shard::read(dir).map_err(&refuse)? {
        Some(shard) => shard,
        None => {
            return Err(refuse(format!(
                "it holds a whole campaign, not a shard (no {SHARD_FILE}: it was not run with --shard)"
            )));
        }
    };
    let file = folder::parse_records(&dir.join(RUNS_FILE), &campaign).map_err(&refuse)?;
    if file.torn {
        return Err(refuse(format!(
            "shard {shard} is unfinished: its {RUNS_FILE} ends in a torn line (it was interrupted); finish it with: {}",
            resume_command(dir, shard)
        )));
    }
    let mut line_of: BTreeMap<(usize, u32), usize> = BTreeMap::new();
    let mut lines = Vec::new();
    let mut records = Vec::new();
    for (i, (record, line)) in file.records.into_iter().enumerate() {
        let key = (record.cell_index, record.run);
        if !shard.holds(&campaign, key.0, key.1) {
            return Err(refuse(format!(
                "its {RUNS_FILE} line {} records cell {} run {}, which is shard {}'s, not shard {shard}'s",
                i + 1,
                key.0,
                key.1,
                Shard::of_run(shard.count(), campaign.runs, key.0, key.1)
            )));
        }
        if let Some(first) = line_of.insert(key, i + 1) {
            return Err(refuse(format!(
                "its {RUNS_FILE} records cell {} run {} twice (lines {first} and {})",
                key.0,
                key.1,
                i + 1
            )));
        }
        lines.push((key.0, key.1, line));
        records.push(record);
    }
    let expected = shard.runs(&campaign);
    if line_of.len() < expected.len() {
        let missing: Vec<String> = expected
            .iter()
            .filter(|key| !line_of.contains_key(key))
            .take(3)
            .map(|(cell, run)| format!("cell {cell} run {run}"))
            .collect();
        return Err(refuse(format!(
            "shard {shard} is unfinished: {} of its {} runs recorded (missing {}{}); finish it with: {}",
            line_of.len(),
            expected.len(),
            missing.join(", "),
            if expected.len() - line_of.len() > missing.len() {
                ", …"
            } else {
                ""
            },
            resume_command(dir, shard)
        )));
    }
    let mut run_files = Vec::new();
    for name in RUN_FOLDERS {
        let files = list_files(&dir.join(name)).map_err(&refuse)?;
        run_files.extend(files.into_iter().map(|f| (name, f)));
    }
    Ok(ShardFolder {
        dir: dir.to_owned(),
        shard,
        resolved: campaign.resolved_toml(),
        campaign,
        lines,
        records,
        run_files,
        _lock: lock,
    })
}

/// The files of a run folder (none if there is no such folder), leaving
/// out hidden ones (a file being written).
fn list_files(dir: &Path) -> Result<Vec<PathBuf>, String> {
    let entries = match std::fs::read_dir(dir) {
        Ok(entries) => entries,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("cannot read {}: {e}", dir.display())),
    };
    let mut files = Vec::new();
    for entry in entries {
        let entry = entry.map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
        if !entry.file_name().to_string_lossy().starts_with('.')
            && entry.file_type().is_ok_and(|t| t.is_file())
        {
            files.push(entry.path());
        }
    }
    files.sort();
    Ok(files)
}

/// Checks that OUT can be created: it must hold nothing yet. Returns its
/// parent folder and its name.
fn check_out(out: &Path) -> Result<(PathBuf, String), MergeError> {
    let refuse = |why: String| MergeError::Out {
        dir: out.to_owned(),
        why,
    };
    let name = match out.file_name() {
        Some(name) => name.to_string_lossy().into_owned(),
        None => return Err(refuse("not a folder's name".into())),
    };
    let parent = out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_owned();
    match std::fs::read_dir(out) {
        Ok(mut entries) => {
            if out.join(CAMPAIGN_FILE).exists() || out.join(RUNS_FILE).exists() {
                return Err(refuse(
                    "it already holds a campaign; choose another OUT (nothing was changed)".into(),
                ));
            }
            if entries.next().is_some() {
                return Err(refuse(
                    "it is not empty; choose a new or empty folder (nothing was changed)".into(),
                ));
            }
        }
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
        Err(_) if out.exists() && !out.is_dir() => return Err(refuse("not a folder".into())),
        Err(e) => return Err(refuse(format!("cannot read it: {e}"))),
    }
    prepare_dir(&parent).map_err(|e| refuse(e.to_string()))?;
    Ok((parent, name))
}

/// A folder being built, removed unless it was renamed into place.
struct Building(Option<PathBuf>);

impl Drop for Building {
    fn drop(&mut self) {
        if let Some(dir) = self.0.take() {
            let _ = std::fs::remove_dir_all(dir);
        }
    }
}

/// Merges the shards' folders into `options.out`.
pub fn merge(options: &MergeOptions) -> Result<Merged, MergeError> {
    let out = &options.out;
    let (parent, name) = check_out(out)?;
    let mut seen: BTreeMap<PathBuf, &Path> = BTreeMap::new();
    for dir in &options.shards {
        let canonical = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.clone());
        if let Some(first) = seen.insert(canonical, dir) {
            return Err(MergeError::Folder {
                dir: dir.clone(),
                why: format!("it is given twice (also as {})", first.display()),
            });
        }
    }
    let folders = options
        .shards
        .iter()
        .map(|dir| open(dir))
        .collect::<Result<Vec<_>, _>>()?;
    let Some(first) = folders.first() else {
        return Err(MergeError::Out {
            dir: out.clone(),
            why: "no shard folder given".into(),
        });
    };
    let count = first.shard.count();
    let mut by_shard: BTreeMap<Shard, &ShardFolder> = BTreeMap::new();
    let mut run_owner: BTreeMap<(usize, u32), &Path> = BTreeMap::new();
    let mut file_owner: BTreeMap<PathBuf, &Path> = BTreeMap::new();
    for folder in &folders {
        let refuse = |why: String| MergeError::Folder {
            dir: folder.dir.clone(),
            why,
        };
        if folder.resolved != first.resolved {
            return Err(refuse(format!(
                "it holds a different campaign than {} (their {CAMPAIGN_FILE} differ: {})",
                first.dir.display(),
                describe(
                    &differences(&first.resolved, &folder.resolved),
                    &first.dir.display().to_string(),
                    &folder.dir.display().to_string(),
                )
            )));
        }
        if folder.shard.count() != count {
            return Err(refuse(format!(
                "it is shard {} and {} is shard {}: the shards of one merge are of one K",
                folder.shard,
                first.dir.display(),
                first.shard
            )));
        }
        if let Some(other) = by_shard.insert(folder.shard, folder) {
            return Err(refuse(format!(
                "it is shard {}, and so is {}: each shard once",
                folder.shard,
                other.dir.display()
            )));
        }
        for &(cell, run, _) in &folder.lines {
            if let Some(other) = run_owner.insert((cell, run), &folder.dir) {
                return Err(refuse(format!(
                    "it records cell {cell} run {run}, and so does {}",
                    other.display()
                )));
            }
        }
        for (name, file) in &folder.run_files {
            let inside = Path::new(name).join(file.file_name().unwrap_or_default());
            if let Some(other) = file_owner.insert(inside.clone(), &folder.dir) {
                return Err(refuse(format!(
                    "its {} is also in {}",
                    inside.display(),
                    other.display()
                )));
            }
        }
    }
    let given: Vec<Shard> = by_shard.keys().copied().collect();
    let missing: Vec<Shard> = Shard::all(count)
        .filter(|s| !by_shard.contains_key(s))
        .collect();
    let campaign = &first.campaign;
    if !missing.is_empty() && !options.partial {
        return Err(MergeError::Missing {
            name: campaign.name.clone(),
            missing,
            given,
        });
    }

    // Everything is checked: build OUT beside it, then rename it in.
    let write_err =
        |path: &Path, e: std::io::Error| MergeError::Write(ResultsError::write(path, e));
    let tmp = parent.join(format!(".{name}.merge.{}.tmp", std::process::id()));
    let _ = std::fs::remove_dir_all(&tmp);
    std::fs::create_dir(&tmp).map_err(|e| write_err(&tmp, e))?;
    let mut building = Building(Some(tmp.clone()));
    write_atomic(&tmp.join(CAMPAIGN_FILE), first.resolved.as_bytes()).map_err(MergeError::Write)?;
    let lines: Vec<(usize, u32, &str)> = folders
        .iter()
        .flat_map(|f| f.lines.iter().map(|(c, r, l)| (*c, *r, l.as_str())))
        .collect();
    let runs = lines.len();
    write_atomic(
        &tmp.join(RUNS_FILE),
        folder::in_table_order(lines).as_bytes(),
    )
    .map_err(MergeError::Write)?;
    let mut records: Vec<RunRecord> = folders.iter().flat_map(|f| f.records.clone()).collect();
    records.sort_by_key(|r| (r.cell_index, r.run));
    // A partial merge's table says what it lacks.
    let part = (!missing.is_empty()).then(|| partial_part(campaign, runs, &missing, out));
    let tables = tables(campaign, &records, part.as_deref()).map_err(MergeError::Write)?;
    let failures = swarm_results::Failures::of(&records);
    write_all_or_none(&tables.files(&tmp)).map_err(MergeError::Write)?;
    let table_md = tables.md;
    for name in RUN_FOLDERS {
        let files: Vec<&PathBuf> = folders
            .iter()
            .flat_map(|f| &f.run_files)
            .filter(|(n, _)| *n == name)
            .map(|(_, file)| file)
            .collect();
        if files.is_empty() {
            continue;
        }
        let into = tmp.join(name);
        std::fs::create_dir(&into).map_err(|e| write_err(&into, e))?;
        for file in files {
            let to = into.join(file.file_name().unwrap_or_default());
            // A hard link where OUT shares the shards' file system (a
            // run's file is never changed once written), else a copy.
            if std::fs::hard_link(file, &to).is_err() {
                std::fs::copy(file, &to).map_err(|e| write_err(&to, e))?;
                File::open(&to)
                    .and_then(|f| f.sync_all())
                    .map_err(|e| write_err(&to, e))?;
            }
        }
        File::open(&into)
            .and_then(|d| d.sync_all())
            .map_err(|e| write_err(&into, e))?;
    }
    File::open(&tmp)
        .and_then(|d| d.sync_all())
        .map_err(|e| write_err(&tmp, e))?;
    // rename(2) replaces OUT only if it is an empty folder, and fails if
    // anything was put in it since it was checked.
    if let Err(e) = std::fs::rename(&tmp, out) {
        return Err(if out.join(CAMPAIGN_FILE).exists() {
            MergeError::Out {
                dir: out.clone(),
                why: "another campaign was written into it meanwhile (nothing was changed)".into(),
            }
        } else {
            write_err(out, e)
        });
    }
    building.0 = None;
    let _ = File::open(&parent).and_then(|d| d.sync_all());
    Ok(Merged {
        dir: out.clone(),
        table_md,
        name: campaign.name.clone(),
        shards: given,
        missing,
        runs,
        total: campaign.total_runs(),
        failures,
    })
}

#[cfg(test)]
mod tests {
    use swarm_results::{RunOutcome, TABLE_CSV_FILE, TABLE_MD_FILE};

    use super::*;
    use crate::table::tests::summary;

    const CAMPAIGN: &str = "name = \"m\"\nruns = 4\nseed = 2\n[grid]\n\
                            \"controller.kind\" = [\"P\", \"R\"]\nrobots = [3, 5]\n";

    fn campaign(text: &str) -> Campaign {
        config::from_toml_str(text, Path::new("m.toml"), None).expect("valid")
    }

    /// A record as a campaign writes it: completed, but for run 3 of cell 1.
    fn record(campaign: &Campaign, cell: usize, run: u32) -> RunRecord {
        RunRecord {
            cell: campaign.cells[cell].settings_json(),
            cell_index: cell,
            run,
            outcome: if (cell, run) == (1, 3) {
                RunOutcome::Failed {
                    seed: config::run_seed(campaign.seed, run),
                    reason: "the radar died".into(),
                    fault: Some(swarm_results::Fault::Infrastructure),
                }
            } else {
                let met = cell < 2;
                RunOutcome::Completed(Box::new(summary(
                    met,
                    met.then_some(10.0 * f64::from(run + 1) + cell as f64),
                    0.1,
                )))
            },
        }
    }

    /// A finished campaign folder of `runs` (as (cell, run)), in the order
    /// given, as a campaign with `shard` writes it.
    fn folder(
        root: &Path,
        name: &str,
        text: &str,
        shard: Option<Shard>,
        runs: &[(usize, u32)],
    ) -> PathBuf {
        let campaign = campaign(text);
        let dir = root.join(name);
        std::fs::create_dir_all(&dir).unwrap();
        std::fs::write(dir.join(CAMPAIGN_FILE), campaign.resolved_toml()).unwrap();
        if let Some(shard) = shard {
            shard.write(&dir).unwrap();
        }
        let mut records: Vec<RunRecord> =
            runs.iter().map(|&(c, r)| record(&campaign, c, r)).collect();
        let jsonl: String = records.iter().map(|r| r.to_json_line() + "\n").collect();
        std::fs::write(dir.join(RUNS_FILE), jsonl).unwrap();
        records.sort_by_key(|r| (r.cell_index, r.run));
        let part = shard.map(|shard| crate::tables::shard_part(&campaign, shard));
        let tables = tables(&campaign, &records, part.as_deref()).unwrap();
        write_all_or_none(&tables.files(&dir)).unwrap();
        dir
    }

    fn shard(i: u32, k: u32) -> Shard {
        Shard::new(i, k).unwrap()
    }

    /// Shard i/k of CAMPAIGN, its runs in reverse order (as if they had
    /// finished so).
    fn shard_folder(root: &Path, i: u32, k: u32) -> PathBuf {
        let mut runs = shard(i, k).runs(&campaign(CAMPAIGN));
        runs.reverse();
        folder(
            root,
            &format!("s{i}of{k}"),
            CAMPAIGN,
            Some(shard(i, k)),
            &runs,
        )
    }

    fn merge_into(out: &Path, dirs: &[&Path], partial: bool) -> Result<Merged, MergeError> {
        merge(&MergeOptions {
            out: out.to_owned(),
            shards: dirs.iter().map(|d| d.to_path_buf()).collect(),
            partial,
        })
    }

    fn read(path: &Path) -> String {
        std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
    }

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = std::fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn shards_merge_into_the_whole_campaigns_folder() {
        let root = tempfile::tempdir().unwrap();
        let root = root.path();
        let all = campaign(CAMPAIGN);
        let every: Vec<(usize, u32)> = (0..4).flat_map(|c| (0..4).map(move |r| (c, r))).collect();
        let whole = folder(root, "whole", CAMPAIGN, None, &every);
        for k in [1, 2, 3, 5, 16, 20] {
            let shards: Vec<PathBuf> = (1..=k).map(|i| shard_folder(root, i, k)).collect();
            // A recording of each run of cell 0, the agent values of
            // every run of cell 1.
            for dir in &shards {
                let runs = Shard::read(dir).unwrap().unwrap().runs(&all);
                std::fs::create_dir_all(dir.join(RECORDINGS)).unwrap();
                std::fs::create_dir_all(dir.join(folder::AGENT_VALUES_DIR)).unwrap();
                for (cell, run) in runs.iter().filter(|(c, _)| *c < 2) {
                    let (name, ext) =
                        [(RECORDINGS, "mcap"), (folder::AGENT_VALUES_DIR, "csv")][*cell];
                    let file = dir.join(name).join(folder::run_file(*cell, *run, ext));
                    std::fs::write(file, "x").unwrap();
                }
            }
            let out = root.join(format!("merged{k}"));
            // The shards in any order.
            let mut dirs: Vec<&Path> = shards.iter().map(PathBuf::as_path).collect();
            dirs.reverse();
            let merged = merge_into(&out, &dirs, false).unwrap_or_else(|e| panic!("{k}: {e}"));
            assert_eq!((merged.runs, merged.total), (16, 16));
            assert!(merged.missing.is_empty());
            for file in [CAMPAIGN_FILE, RUNS_FILE, TABLE_MD_FILE, TABLE_CSV_FILE] {
                assert_eq!(
                    read(&out.join(file)),
                    read(&whole.join(file)),
                    "K = {k}: {file}"
                );
            }
            assert_eq!(merged.table_md, read(&whole.join(TABLE_MD_FILE)));
            let recordings: Vec<String> = (0..4).map(|r| format!("cell0-run{r}.mcap")).collect();
            assert_eq!(names(&out.join(RECORDINGS)), recordings, "K = {k}");
            let values: Vec<String> = (0..4).map(|r| format!("cell1-run{r}.csv")).collect();
            assert_eq!(
                names(&out.join(folder::AGENT_VALUES_DIR)),
                values,
                "K = {k}"
            );
            assert_eq!(
                names(&out),
                [
                    folder::AGENT_VALUES_DIR,
                    CAMPAIGN_FILE,
                    RECORDINGS,
                    RUNS_FILE,
                    TABLE_CSV_FILE,
                    TABLE_MD_FILE
                ]
            );
            // Nothing left beside it.
            assert!(
                !names(root).iter().any(|n| n.ends_with(".tmp")),
                "{:?}",
                names(root)
            );
            // A shard's table says it is one.
            assert!(read(&shards[0].join(TABLE_MD_FILE)).contains(&format!("Shard 1/{k}: ")));
        }
    }

    /// Runs `merge` expecting a refusal naming `needles`, and checks that
    /// nothing was written.
    fn refused(out: &Path, dirs: &[&Path], partial: bool, needles: &[&str]) {
        let before = out.exists().then(|| names(out));
        let err = match merge_into(out, dirs, partial) {
            Ok(merged) => panic!("merged {dirs:?}: {merged:?}"),
            Err(e) => e,
        };
        assert!(err.is_bad_input(), "{err}");
        let message = err.to_string();
        for needle in needles {
            assert!(message.contains(needle), "lacks {needle:?}: {message}");
        }
        assert_eq!(out.exists().then(|| names(out)), before, "{message}");
        let parent = out.parent().unwrap();
        assert!(
            !names(parent).iter().any(|n| n.ends_with(".tmp")),
            "{message}"
        );
    }

    #[test]
    fn what_cannot_be_merged_is_refused_naming_the_folder_and_why() {
        let root = tempfile::tempdir().unwrap();
        let root = root.path();
        let [s1, s2, s3] = [1, 2, 3].map(|i| shard_folder(root, i, 3));
        let out = root.join("out");
        let show = |p: &Path| p.display().to_string();

        // Another campaign: another seed, shard 3/3 of it.
        let other_text = CAMPAIGN.replace("seed = 2", "seed = 9");
        let other = folder(
            root,
            "other",
            &other_text,
            Some(shard(3, 3)),
            &shard(3, 3).runs(&campaign(&other_text)),
        );
        refused(
            &out,
            &[&s1, &s2, &other],
            false,
            &[&show(&other), "different campaign", "seed"],
        );
        // Another K, the same shard twice, a folder twice.
        let k4 = shard_folder(root, 3, 4);
        refused(
            &out,
            &[&s1, &s2, &k4],
            false,
            &[&show(&k4), "shard 3/4", "shard 1/3"],
        );
        let copy = root.join("copy");
        std::fs::create_dir(&copy).unwrap();
        for file in names(&s2) {
            std::fs::copy(s2.join(&file), copy.join(&file)).unwrap();
        }
        refused(
            &out,
            &[&s1, &s2, &copy, &s3],
            false,
            &[&show(&copy), "shard 2/3", &show(&s2)],
        );
        refused(&out, &[&s1, &s2, &s1], false, &[&show(&s1), "given twice"]);
        // A run claimed by two shards: shard 1's first record in shard 2 too.
        let first = read(&s1.join(RUNS_FILE)).lines().next().unwrap().to_owned();
        std::fs::write(
            copy.join(RUNS_FILE),
            format!("{}{first}\n", read(&s2.join(RUNS_FILE))),
        )
        .unwrap();
        refused(
            &out,
            &[&s1, &copy, &s3],
            false,
            &[&show(&copy), "line 6", "shard 1/3's, not shard 2/3's"],
        );
        // A shard recorded twice over.
        let twice = format!("{0}{0}", read(&s2.join(RUNS_FILE)));
        std::fs::write(copy.join(RUNS_FILE), twice).unwrap();
        refused(&out, &[&s1, &copy, &s3], false, &[&show(&copy), "twice"]);
        // Unfinished: a run missing, a torn last line, no record at all.
        let text = read(&s2.join(RUNS_FILE));
        let (head, last) = text.trim_end().rsplit_once('\n').unwrap();
        std::fs::write(copy.join(RUNS_FILE), format!("{head}\n")).unwrap();
        refused(
            &out,
            &[&s1, &copy, &s3],
            false,
            &[
                &show(&copy),
                "unfinished",
                "4 of its 5 runs",
                "--shard 2/3",
                "--resume",
            ],
        );
        std::fs::write(
            copy.join(RUNS_FILE),
            format!("{head}\n{}", &last[..last.len() / 2]),
        )
        .unwrap();
        refused(
            &out,
            &[&s1, &copy, &s3],
            false,
            &[&show(&copy), "unfinished", "torn"],
        );
        std::fs::remove_file(copy.join(RUNS_FILE)).unwrap();
        refused(
            &out,
            &[&s1, &copy, &s3],
            false,
            &[&show(&copy), "0 of its 5 runs"],
        );
        // Not a shard, not a campaign, not there.
        let whole = folder(root, "whole", CAMPAIGN, None, &[]);
        refused(
            &out,
            &[&s1, &whole],
            false,
            &[&show(&whole), "whole campaign", "--shard"],
        );
        let empty = root.join("empty");
        std::fs::create_dir(&empty).unwrap();
        refused(
            &out,
            &[&s1, &empty],
            false,
            &[&show(&empty), "not a campaign folder"],
        );
        refused(
            &out,
            &[&s1, &root.join("nowhere")],
            false,
            &["nowhere", "no such folder"],
        );
        std::fs::write(empty.join(CAMPAIGN_FILE), "runs = 0\n").unwrap();
        refused(
            &out,
            &[&s1, &empty],
            false,
            &[&show(&empty), "not a campaign", "runs = 0"],
        );
        // In use by a campaign.
        let held = folder::lock(&s3).unwrap();
        refused(
            &out,
            &[&s1, &s2, &s3],
            false,
            &[&show(&s3), "in use", &format!("pid {}", std::process::id())],
        );
        drop(held);
        // Missing shards, unless partial.
        refused(
            &out,
            &[&s3, &s1],
            false,
            &[
                "shard 2/3 of campaign m missing",
                "given: 1/3, 3/3",
                "--partial",
            ],
        );
        refused(
            &out,
            &[&s2],
            false,
            &["shards 1/3, 3/3 of campaign m missing"],
        );
        // OUT holding a campaign, or anything.
        refused(
            &s1,
            &[&s1, &s2, &s3],
            false,
            &[&show(&s1), "already holds a campaign"],
        );
        std::fs::create_dir(&out).unwrap();
        std::fs::write(out.join("notes"), "mine").unwrap();
        refused(&out, &[&s1, &s2, &s3], false, &[&show(&out), "not empty"]);
        assert_eq!(read(&out.join("notes")), "mine");
        std::fs::remove_file(out.join("notes")).unwrap();

        // Into the empty folder, partially: what there is, in table order.
        let merged = merge_into(&out, &[&s3, &s1], true).unwrap();
        assert_eq!(merged.missing, [shard(2, 3)]);
        assert_eq!((merged.runs, merged.total), (11, 16));
        let keys: Vec<(usize, u32)> = read(&out.join(RUNS_FILE))
            .lines()
            .map(|l| RunRecord::from_json_line(l).unwrap())
            .map(|r| (r.cell_index, r.run))
            .collect();
        let mut expected = [
            shard(1, 3).runs(&campaign(CAMPAIGN)),
            shard(3, 3).runs(&campaign(CAMPAIGN)),
        ]
        .concat();
        expected.sort();
        assert_eq!(keys, expected);
        assert!(
            !out.join(SHARD_FILE).exists(),
            "a partial merge is a whole campaign to finish"
        );
        // Its table says it is partial: what it counts, what is missing, how
        // to finish it.
        let table = read(&out.join(TABLE_MD_FILE));
        let note = format!(
            "Partial: this table counts 11 of the campaign's 16 runs; shard 2/3 is missing. \
             Finish it with `swarm campaign {} --out {} --resume`.",
            out.join(CAMPAIGN_FILE).display(),
            out.display()
        );
        assert!(table.contains(&note), "{table}");
        assert_eq!(merged.table_md, table);
    }

    #[test]
    fn out_must_hold_nothing_yet() {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("new");
        assert!(check_out(&out).is_ok());
        std::fs::create_dir(&out).unwrap();
        assert!(check_out(&out).is_ok(), "an empty folder");
        std::fs::write(out.join("notes.txt"), "").unwrap();
        let err = check_out(&out).unwrap_err().to_string();
        assert!(err.contains("not empty") && err.contains("new"), "{err}");
        std::fs::write(out.join(RUNS_FILE), "").unwrap();
        let err = check_out(&out).unwrap_err().to_string();
        assert!(err.contains("already holds a campaign"), "{err}");
        let file = dir.path().join("file");
        std::fs::write(&file, "").unwrap();
        let err = check_out(&file).unwrap_err().to_string();
        assert!(err.contains("not a folder"), "{err}");
    }
}

//! `swarm campaign`: runs every (cell, run) of a campaign on K jobs, each
//! job reusing one [`Pool`] of processes for as long as its runs have the
//! same N, records each finished run durably before counting it, and
//! writes the tables.

use std::collections::BTreeSet;
use std::io::{IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use crossbeam::channel;
use swarm_engine::scenario::Scenario;
use swarm_engine::{Pool, RunError, RunOptions};
use swarm_results::{
    CAMPAIGN_FILE, Fault, RUNS_FILE, ResultsError, RunOutcome, RunRecord, Summary, TABLE_CSV_FILE,
    TABLE_MD_FILE, TickSink, prepare_dir,
};

use crate::config::{self, Campaign, run_seed};
use crate::outputs::write_all_or_none;
use crate::shard::{SHARD_FILE, Shard};
use crate::{folder, resume, table};

/// What a campaign is asked to do.
#[derive(Debug, Clone)]
pub struct CampaignOptions {
    /// The campaign file (TOML).
    pub campaign: PathBuf,
    /// Runs per cell (J), overriding the file's `runs`.
    pub runs: Option<u32>,
    /// Runs at once, each in its own iceoryx2 domain (default: the cores).
    pub jobs: Option<usize>,
    /// Output folder (default: a new timestamped folder under results/).
    pub out: Option<PathBuf>,
    /// Finish the campaign recorded in `out`, skipping its finished runs.
    pub resume: bool,
    /// Record every run of these cells (indices in table order).
    pub record_cells: Vec<usize>,
    /// Start fresh processes for every run instead of reusing a job's.
    pub fresh_processes: bool,
    /// Run only this shard of the campaign's runs (`--shard I/K`).
    pub shard: Option<Shard>,
    /// Pin each job's processes to a core of its own when there are cores
    /// enough.
    pub pin_jobs: bool,
    /// The multi-call binary every process is started from.
    pub executable: PathBuf,
}

/// Records a run of a recorded cell (the binary gives the MCAP recorder:
/// the campaign knows no recording format).
pub trait Recorder: Sync {
    fn recorder(&self, path: &Path, scenario: &Scenario)
    -> Result<Box<dyn TickSink>, ResultsError>;
}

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

/// A campaign that ran to its end.
#[derive(Debug, Clone)]
pub struct Finished {
    pub dir: PathBuf,
    /// `table.md`'s text.
    pub table_md: String,
}

/// One run to do.
#[derive(Debug, Clone, Copy)]
struct Task {
    cell: usize,
    run: u32,
}

/// A finished task, as a worker reports it.
struct Done {
    task: Task,
    outcome: Result<Summary, (String, Fault)>,
    /// Seconds this run took in all (pool start, if any, included).
    elapsed_s: f64,
}

/// Everything a campaign is refused for is refused here, before any
/// process starts.
struct Prepared {
    /// Held until the campaign ends.
    _lock: folder::FolderLock,
    /// Whether to record the runs of each cell, by cell index.
    record: Vec<bool>,
    campaign: Campaign,
    dir: PathBuf,
    jobs: usize,
    tag: String,
    records: Vec<RunRecord>,
    /// What a resume dropped, changed or removed in the folder, to say.
    warnings: Vec<String>,
}

fn prepare(options: &CampaignOptions) -> Result<Prepared, CampaignError> {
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
    let mut warnings = Vec::new();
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
        warnings = resumed.warnings;
        warnings.extend(resume::remove_stale_temporaries(&dir));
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
        folder::clean_up_dead_campaign(&tag);
    }
    swarm_protocol::domain::remove_stale(None);
    if record.iter().any(|r| *r) {
        prepare_dir(&dir.join(folder::RECORDINGS_DIR)).map_err(CampaignError::Folder)?;
    }
    Ok(Prepared {
        _lock: lock,
        record,
        campaign,
        dir,
        jobs,
        tag,
        records,
        warnings,
    })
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

/// Runs the campaign `options` names to its end (or its interruption),
/// recording the runs of its recorded cells with `recorder`.
pub fn run(
    options: &CampaignOptions,
    recorder: Option<&dyn Recorder>,
    interrupted: &AtomicBool,
) -> Result<Finished, CampaignError> {
    let Prepared {
        _lock,
        record,
        campaign,
        dir,
        jobs,
        tag,
        mut records,
        warnings: resume_warnings,
    } = prepare(options)?;
    let done: BTreeSet<(usize, u32)> = records.iter().map(|r| (r.cell_index, r.run)).collect();
    // Cell by cell: a job's consecutive runs then mostly share N and reuse
    // the job's processes.
    let shard = options.shard;
    let tasks: Vec<Task> = (0..campaign.cells.len())
        .flat_map(|cell| (0..campaign.runs).map(move |run| Task { cell, run }))
        .filter(|t| shard.is_none_or(|s| s.holds(&campaign, t.cell, t.run)))
        .filter(|t| !done.contains(&(t.cell, t.run)))
        .collect();
    let total = tasks.len();
    let part = match shard {
        Some(shard) => format!(
            ", shard {shard}: {} of its {} runs",
            shard.runs(&campaign).len(),
            campaign.total_runs()
        ),
        None => String::new(),
    };
    eprintln!(
        "swarm campaign {}: {} cells × {} runs{part}, {} recorded, {total} to run on {jobs} jobs, into {} (domain tag {tag})",
        campaign.name,
        campaign.cells.len(),
        campaign.runs,
        records.len(),
        dir.display()
    );
    if let Some(shard) = shard
        && shard.runs(&campaign).is_empty()
    {
        eprintln!(
            "swarm campaign: warning: shard {shard} holds no run: the campaign has {} runs, fewer than {} shards",
            campaign.total_runs(),
            shard.count()
        );
    }
    let mut warned = BTreeSet::new();
    let scenario_warnings = campaign.cells.iter().flat_map(|c| c.scenario.warnings());
    for warning in resume_warnings.into_iter().chain(scenario_warnings) {
        if warned.insert(warning.clone()) {
            eprintln!("swarm campaign: warning: {warning}");
        }
    }
    let mut run_options = RunOptions::new(options.executable.clone());
    run_options.domain_tag = Some(tag);
    // The cores go to the jobs first: a radar thread per core left over.
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    run_options.radar_threads = (cores / jobs.max(1)).max(1);

    let jsonl_path = dir.join(RUNS_FILE);
    let records_err = |source| CampaignError::Records {
        path: jsonl_path.clone(),
        source,
    };
    let mut jsonl = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&jsonl_path)
        .map_err(|e| CampaignError::Folder(ResultsError::write(&jsonl_path, e)))?;
    // The length of the records written: a line that could not be written
    // whole is cut back to it.
    let mut recorded_len = jsonl
        .metadata()
        .map_err(|e| CampaignError::Folder(ResultsError::read(&jsonl_path, e)))?
        .len();

    let (task_tx, task_rx) = channel::unbounded::<Task>();
    for t in tasks {
        let _ = task_tx.send(t);
    }
    drop(task_tx);
    let (done_tx, done_rx) = channel::unbounded::<Done>();
    let started = Instant::now();
    let mut progress = Progress::new(total);
    let mut ticking_s = 0.0;
    let mut running_s = 0.0;
    let mut write_error = None;
    // With a core for each job, each job's processes stay on its core: a
    // wake-up across cores costs this VM ~45 µs against ~3 µs on one, and a
    // small run's tick is mostly wake-ups (BENCHMARKS.md).
    let jobs_run = jobs.min(total.max(1));
    let pinned = options.pin_jobs && jobs_run <= cores;
    let job_options: Vec<RunOptions> = (0..jobs_run)
        .map(|j| {
            let mut o = run_options.clone();
            if pinned {
                o.cpus = vec![j];
                o.radar_threads = 1;
            }
            o
        })
        .collect();
    std::thread::scope(|scope| {
        for job_options in &job_options {
            let (task_rx, done_tx) = (task_rx.clone(), done_tx.clone());
            let job = Job {
                campaign: &campaign,
                options: job_options,
                fresh_processes: options.fresh_processes,
                record: &record,
                recorder,
                recordings: dir.join(folder::RECORDINGS_DIR),
            };
            scope.spawn(move || worker(&job, &task_rx, &done_tx, interrupted));
        }
        drop(done_tx);
        for finished in done_rx.iter() {
            let cell = &campaign.cells[finished.task.cell];
            if let Ok(summary) = &finished.outcome {
                ticking_s += summary.wall_s;
            }
            running_s += finished.elapsed_s;
            let record = RunRecord {
                cell: cell.settings_json(),
                cell_index: cell.index,
                run: finished.task.run,
                outcome: match finished.outcome {
                    Ok(summary) => RunOutcome::Completed(Box::new(summary)),
                    Err((reason, fault)) => RunOutcome::Failed {
                        seed: run_seed(campaign.seed, finished.task.run),
                        reason,
                        fault: Some(fault),
                    },
                },
            };
            // Durable before it is counted: a kill after this loses nothing.
            let line = record.to_json_line() + "\n";
            if let Err(e) = jsonl
                .write_all(line.as_bytes())
                .and_then(|()| jsonl.sync_data())
            {
                // A full disk: runs.jsonl keeps whole records only.
                let _ = jsonl.set_len(recorded_len);
                write_error = Some(e);
                interrupted.store(true, Ordering::Relaxed);
                break;
            }
            recorded_len += line.len() as u64;
            records.push(record);
            progress.advance(started);
        }
    });
    progress.finish();
    if let Some(e) = write_error {
        return Err(records_err(e));
    }
    let elapsed = started.elapsed().as_secs_f64();
    let ran = records.len() - done.len();
    if interrupted.load(Ordering::Relaxed) {
        let mut resume = format!("swarm campaign {}", campaign.source.display());
        if let Some(runs) = options.runs {
            resume += &format!(" --runs {runs}");
        }
        if let Some(shard) = shard {
            resume += &format!(" --shard {shard}");
        }
        resume += &format!(" --out {} --resume", dir.display());
        return Err(CampaignError::Interrupted { ran, total, resume });
    }
    // Every run is recorded: the records go in table order, whatever order
    // the runs finished in, so that a campaign's runs.jsonl does not depend
    // on its jobs, its resumes or its shards.
    drop(jsonl);
    let in_order = folder::table_order(&jsonl_path).map_err(CampaignError::Tables)?;
    records.sort_by_key(|r| (r.cell_index, r.run));
    let tables = tables(&campaign, &records, shard).map_err(CampaignError::Tables)?;
    // The records in order and the tables, all or none.
    let mut files = tables.files(&dir).to_vec();
    if let Some(text) = &in_order {
        files.insert(0, (jsonl_path.clone(), text.as_bytes()));
    }
    write_all_or_none(&files).map_err(CampaignError::Tables)?;
    let table_md = tables.md;
    if ran > 0 {
        let outside_s = (running_s - ticking_s).max(0.0);
        eprintln!(
            "swarm campaign: {ran} runs in {elapsed:.1} s ({:.1} runs/s); outside ticks (start-up, configuration, shutdown): {:.1} ms per run, {:.0} % of run time",
            ran as f64 / elapsed,
            1e3 * outside_s / ran as f64,
            100.0 * outside_s / running_s.max(f64::MIN_POSITIVE),
        );
    }
    Ok(Finished { dir, table_md })
}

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

/// `table.md` and `table.csv` of `records` (sorted by cell and run). A
/// shard's tables count its runs only, and `table.md` says so under its
/// title.
pub(crate) fn tables(
    campaign: &Campaign,
    records: &[RunRecord],
    shard: Option<Shard>,
) -> Result<Tables, ResultsError> {
    let rows = table::cell_rows(campaign, records);
    let mut table_md = table::table_markdown(campaign, &rows);
    if let Some(shard) = shard {
        let title_end = table_md.find("\n\n").map_or(0, |i| i + 2);
        table_md.insert_str(
            title_end,
            &format!(
                "Shard {shard}: this table counts this shard's {} runs only, of the campaign's {}; \
                 `swarm campaign merge` joins the shards' folders into the campaign's.\n\n",
                shard.runs(campaign).len(),
                campaign.total_runs()
            ),
        );
    }
    let axes: Vec<String> = campaign.axes.iter().map(|(key, _)| key.clone()).collect();
    let mut csv = Vec::new();
    swarm_results::campaign::write_table(Path::new(TABLE_CSV_FILE), &mut csv, &axes, &rows)?;
    Ok(Tables { md: table_md, csv })
}

/// What a worker needs to know about its campaign.
struct Job<'a> {
    campaign: &'a Campaign,
    options: &'a RunOptions,
    fresh_processes: bool,
    record: &'a [bool],
    recorder: Option<&'a dyn Recorder>,
    recordings: PathBuf,
}

/// One job: takes tasks until none are left, reusing its processes while
/// the runs' N stays the same; a failed run's processes are replaced.
fn worker(
    job: &Job<'_>,
    tasks: &channel::Receiver<Task>,
    done: &channel::Sender<Done>,
    interrupted: &AtomicBool,
) {
    let Job {
        campaign,
        options,
        fresh_processes,
        ..
    } = *job;
    // A pinned job's own thread (it drains and scores the frames) stays on
    // its core too, out of the other job's way.
    if let Some(set) = swarm_engine::supervisor::cpu_set(&options.cpus) {
        let _ = rustix::thread::sched_setaffinity(None, &set);
    }
    let mut pool: Option<Pool> = None;
    for task in tasks.iter() {
        if interrupted.load(Ordering::Relaxed) {
            break;
        }
        let began = Instant::now();
        let cell = &campaign.cells[task.cell];
        let scenario = cell.scenario_for_run(run_seed(campaign.seed, task.run));
        if pool
            .as_ref()
            .is_some_and(|p| fresh_processes || !p.serves(&scenario))
            && let Some(old) = pool.take()
        {
            old.close();
        }
        let result = job.sinks(task, &scenario).and_then(|mut sinks| {
            let outcome = match pool.as_mut() {
                Some(p) => p.run(&scenario, options, interrupted, &mut sinks),
                None => Pool::start(scenario.robots, &scenario.agent, options, interrupted)
                    .and_then(|mut p| {
                        let r = p.run(&scenario, options, interrupted, &mut sinks);
                        pool = Some(p);
                        r
                    }),
            }?;
            for sink in sinks {
                sink.finish(&outcome.summary)?;
            }
            Ok(outcome.summary)
        });
        if matches!(result, Err(RunError::Interrupted { .. })) {
            break;
        }
        let finished = Done {
            task,
            outcome: result.map_err(|e| (e.to_string(), fault(&e))),
            elapsed_s: began.elapsed().as_secs_f64(),
        };
        if done.send(finished).is_err() {
            break;
        }
    }
    if let Some(p) = pool {
        p.close();
    }
}

impl Job<'_> {
    /// The outputs of one run: its recording, if its cell is recorded.
    fn sinks(&self, task: Task, scenario: &Scenario) -> Result<Vec<Box<dyn TickSink>>, RunError> {
        match self.recorder {
            Some(recorder) if self.record[task.cell] => {
                let file = self
                    .recordings
                    .join(format!("cell{}-run{}.mcap", task.cell, task.run));
                Ok(vec![recorder.recorder(&file, scenario)?])
            }
            _ => Ok(Vec::new()),
        }
    }
}

/// Whose fault a failed run was: a robot's own program's if it could not
/// start or ended before it was ready, else the infrastructure's (a robot
/// lost in a run does not fail the run: it dies in the model).
fn fault(error: &RunError) -> Fault {
    match error {
        RunError::AgentSpawn { .. }
        | RunError::FailedAtStart {
            command: Some(_), ..
        } => Fault::Robots,
        _ => Fault::Infrastructure,
    }
}

/// A bar with ETA and runs/s on a terminal; plain lines every few seconds
/// otherwise.
struct Progress {
    bar: Option<indicatif::ProgressBar>,
    total: usize,
    done: usize,
    last_line: Instant,
}

impl Progress {
    fn new(total: usize) -> Self {
        let bar = std::io::stderr().is_terminal().then(|| {
            let bar = indicatif::ProgressBar::new(total as u64);
            bar.set_style(
                indicatif::ProgressStyle::with_template(
                    "{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}",
                )
                .expect("valid template"),
            );
            bar
        });
        Self {
            bar,
            total,
            done: 0,
            last_line: Instant::now(),
        }
    }

    fn advance(&mut self, started: Instant) {
        self.done += 1;
        if let Some(bar) = &self.bar {
            bar.inc(1);
        } else if self.last_line.elapsed() >= Duration::from_secs(5) || self.done == self.total {
            self.last_line = Instant::now();
            let secs = started.elapsed().as_secs_f64();
            let rate = self.done as f64 / secs.max(1e-9);
            let eta = (self.total - self.done) as f64 / rate.max(1e-9);
            eprintln!(
                "swarm campaign: {}/{} runs, {rate:.1} runs/s, ETA {eta:.0} s",
                self.done, self.total
            );
        }
    }

    fn finish(&self) {
        if let Some(bar) = &self.bar {
            bar.finish_and_clear();
        }
    }
}

/// Whether a folder's recorded `campaign.toml` is the campaign resolved
/// now: the same text, or text an older binary wrote that resolves to the
/// same (the grid's place in the file changed when case axes came). If not,
/// why: it is no campaign (the error, with its line), or which of its
/// keys differ from those of `given` (the campaign file).
fn same_campaign(recorded: &str, resolved: &str, dir: &Path, given: &Path) -> Result<(), String> {
    if recorded == resolved {
        return Ok(());
    }
    let campaign = config::from_toml_str(recorded, &dir.join(CAMPAIGN_FILE), None)
        .map_err(|e| format!("its {CAMPAIGN_FILE} is not a campaign: {e}"))?;
    let recorded = campaign.resolved_toml();
    if recorded == resolved {
        return Ok(());
    }
    Err(format!(
        "it holds a different campaign than {} (its {CAMPAIGN_FILE} differs in: {})",
        given.display(),
        crate::merge::differing_keys(&recorded, resolved).join(", ")
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_failure_is_the_robots_only_when_an_agent_program_could_not_start() {
        use std::os::unix::process::ExitStatusExt;
        use swarm_engine::supervisor::{Death, Role};
        let death = |role: Role| Death {
            role,
            label: role.to_string(),
            pid: 7,
            status: std::process::ExitStatus::from_raw(256),
        };
        let agent = RunError::FailedAtStart {
            death: death(Role::Robot(2)),
            command: Some("./agent, run in /tmp".into()),
            output: String::new(),
            hint: String::new(),
        };
        assert_eq!(fault(&agent), Fault::Robots);
        let missing = RunError::AgentSpawn {
            id: 2,
            program: "./agent".into(),
            looked: String::new(),
            source: std::io::ErrorKind::NotFound.into(),
        };
        assert_eq!(fault(&missing), Fault::Robots);
        // The built-in robot-agent failing at start, the radar, a stall.
        let builtin = RunError::FailedAtStart {
            death: death(Role::Robot(2)),
            command: None,
            output: String::new(),
            hint: String::new(),
        };
        let radar = RunError::ProcessDied {
            death: death(Role::Radar),
            tick: 3,
            output: String::new(),
        };
        let stall = RunError::Stalled {
            tick: 3,
            seconds: 10.0,
            who: "the world".into(),
        };
        for error in [builtin, radar, stall] {
            assert_eq!(fault(&error), Fault::Infrastructure, "{error}");
        }
    }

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
        let other = older.replace("runs = 3", "runs = 4");
        let err = same_campaign(&other, &resolved, dir, given).unwrap_err();
        assert!(
            err.contains("different campaign than t.toml") && err.ends_with("differs in: runs)"),
            "{err}"
        );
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
}

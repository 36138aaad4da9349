//! `swarm campaign`: runs every (cell, run) a [`Prepared`] campaign has
//! left on K jobs, records each finished run durably before it is
//! counted, and writes the tables. It prints nothing: progress goes to the
//! caller's callback, and what it did comes back in [`Finished`].

use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crossbeam::channel;
use swarm_engine::RunOptions;
use swarm_engine::scenario::Scenario;
use swarm_results::{ResultsError, RunOutcome, RunRecord, TickSink};

use crate::config::run_seed;
use crate::error::CampaignError;
use crate::folder;
use crate::jobs::{Done, Job, Task, job_options, worker};
use crate::outputs::write_all_or_none;
use crate::prepare::Prepared;
use crate::records_log::RecordsLog;
use crate::tables::{shard_part, tables};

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
    /// Keep every run's agent values in `agent-values/cellC-runJ.csv`.
    pub keep_agent_values: bool,
    /// Start fresh processes for every run instead of reusing a job's.
    pub fresh_processes: bool,
    /// Run only this shard of the campaign's runs (`--shard I/K`).
    pub shard: Option<crate::Shard>,
    /// Pin each job's processes to a core of its own when there are cores
    /// enough.
    pub pin_jobs: bool,
    /// The multi-call binary every process is started from.
    pub executable: PathBuf,
    /// How a campaign whose scenario has `[[host]]`s reaches them.
    pub transport: Option<swarm_engine::remote::SharedTransport>,
}

/// Records a run of a recorded cell (the binary gives the MCAP recorder:
/// the campaign knows no recording format).
pub trait Recorder: Sync {
    fn recorder(&self, path: &Path, scenario: &Scenario)
    -> Result<Box<dyn TickSink>, ResultsError>;
}

/// A campaign that ran to its end.
#[derive(Debug, Clone)]
pub struct Finished {
    pub dir: PathBuf,
    /// `table.md`'s text.
    pub table_md: String,
    /// How the runs of this invocation went (none if all were recorded
    /// already).
    pub throughput: Option<Throughput>,
    /// The campaign's (or shard's) failed runs, by fault.
    pub failures: swarm_results::Failures,
    /// The command that runs its failed runs again.
    pub resume: String,
}

/// The runs this invocation made, and where their time went.
#[derive(Debug, Clone, Copy)]
pub struct Throughput {
    pub runs: usize,
    /// Wall time from the first run's start to the last one's record.
    pub elapsed_s: f64,
    /// The runs' own times, summed: in all, and ticking.
    pub running_s: f64,
    pub ticking_s: f64,
}

/// Runs the campaign `prepared` holds (prepared from `options`) to its end
/// (or its interruption), recording the runs of its recorded cells with
/// `recorder`; `recorded(done)` is called as each run is recorded, `done`
/// counting from 1 to [`Prepared::to_run`].
pub fn run(
    prepared: Prepared,
    options: &CampaignOptions,
    recorder: Option<&dyn Recorder>,
    interrupted: &AtomicBool,
    recorded: &mut dyn FnMut(usize),
) -> Result<Finished, CampaignError> {
    let Prepared {
        _lock,
        record,
        campaign,
        dir,
        jobs,
        tag,
        shard,
        mut records,
        tasks,
        ..
    } = prepared;
    let total = tasks.len();
    let before = records.len();
    let mut run_options = RunOptions::new(options.executable.clone());
    run_options.domain_tag = Some(tag);
    run_options.transport = options.transport.clone();
    // The cores go to the jobs first: a radar thread per core left over.
    let cores = std::thread::available_parallelism().map_or(1, usize::from);
    run_options.radar_threads = (cores / jobs.max(1)).max(1);
    let job_options = job_options(
        &run_options,
        jobs.min(total.max(1)),
        options.pin_jobs,
        &swarm_engine::supervisor::allowed_cpus(),
    );

    let mut log =
        RecordsLog::open(&dir.join(swarm_results::RUNS_FILE)).map_err(CampaignError::Folder)?;
    let (task_tx, task_rx) = channel::unbounded::<Task>();
    for t in tasks {
        let _ = task_tx.send(t);
    }
    drop(task_tx);
    let (done_tx, done_rx) = channel::unbounded::<Done>();
    let started = Instant::now();
    let mut ticking_s = 0.0;
    let mut running_s = 0.0;
    let mut write_error = None;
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
                agent_values: options
                    .keep_agent_values
                    .then(|| dir.join(folder::AGENT_VALUES_DIR)),
                scored_runs: dir.join(folder::SCORED_RUNS_DIR),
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
            if let Err(e) = log.append(&record) {
                write_error = Some(e);
                interrupted.store(true, Ordering::Relaxed);
                break;
            }
            records.push(record);
            recorded(records.len() - before);
        }
    });
    let jsonl_path = log.path().to_owned();
    if let Some(source) = write_error {
        return Err(CampaignError::Records {
            path: jsonl_path,
            source,
        });
    }
    let elapsed_s = started.elapsed().as_secs_f64();
    let ran = records.len() - before;
    // The command that finishes the campaign (or runs its failed runs again).
    let mut resume = format!("swarm campaign {}", campaign.source.display());
    if let Some(runs) = options.runs {
        resume += &format!(" --runs {runs}");
    }
    if let Some(jobs) = options.jobs {
        resume += &format!(" --jobs {jobs}");
    }
    if let Some(shard) = shard {
        resume += &format!(" --shard {shard}");
    }
    resume += &format!(" --out {} --resume", dir.display());
    if interrupted.load(Ordering::Relaxed) {
        return Err(CampaignError::Interrupted { ran, total, resume });
    }
    // Every run is recorded: the records go in table order, whatever order
    // the runs finished in, so that a campaign's runs.jsonl does not depend
    // on its jobs, its resumes or its shards.
    drop(log);
    let in_order = folder::table_order(&jsonl_path).map_err(CampaignError::Tables)?;
    records.sort_by_key(|r| (r.cell_index, r.run));
    let part = shard.map(|shard| shard_part(&campaign, shard));
    let tables = tables(&campaign, &records, part.as_deref()).map_err(CampaignError::Tables)?;
    // The records in order and the tables, all or none.
    let mut files = tables.files(&dir).to_vec();
    if let Some(text) = &in_order {
        files.insert(0, (jsonl_path.clone(), text.as_bytes()));
    }
    write_all_or_none(&files).map_err(CampaignError::Tables)?;
    // Left only if a score failed.
    let _ = std::fs::remove_dir(dir.join(folder::SCORED_RUNS_DIR));
    Ok(Finished {
        dir,
        table_md: tables.md,
        failures: swarm_results::Failures::of(&records),
        resume,
        throughput: (ran > 0).then_some(Throughput {
            runs: ran,
            elapsed_s,
            running_s,
            ticking_s,
        }),
    })
}

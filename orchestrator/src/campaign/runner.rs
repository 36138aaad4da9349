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

use super::config::{self, Campaign, run_seed};
use super::record::RunRecord;
use super::table;
use crate::exit_codes;
use crate::output;
use crate::run::{Pool, RunError, RunOptions};

/// What a user asked for on the command line.
#[derive(Debug, Clone, clap::Args)]
pub struct CampaignArgs {
    /// The campaign file (TOML).
    pub campaign: PathBuf,
    /// Runs per cell (J), overriding the file's `runs`.
    #[arg(long)]
    pub runs: Option<u32>,
    /// Runs at once, each in its own iceoryx2 domain (default: the cores).
    #[arg(long)]
    pub jobs: Option<usize>,
    /// Output folder (default: a new timestamped folder under results/).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Finish the campaign recorded in --out DIR, skipping its finished runs.
    #[arg(long, requires = "out")]
    pub resume: bool,
    /// Record every run of these cells (indices in table order, from 0) as
    /// MCAP files in DIR/recordings/.
    #[arg(long, value_delimiter = ',', value_name = "CELL")]
    pub record_cells: Vec<usize>,
    /// Start fresh processes for every run instead of reusing a job's
    /// processes across its runs of the same N (slower; for comparison).
    #[arg(long)]
    pub fresh_processes: bool,
}

/// A bad campaign invocation: exit 2, nothing started.
#[derive(Debug, thiserror::Error)]
pub enum CampaignStartError {
    #[error(transparent)]
    Config(#[from] config::CampaignError),
    #[error("{0}")]
    Output(#[from] output::OutputError),
    #[error("--jobs must be at least 1")]
    NoJobs,
    #[error("--record-cells {cell}: the campaign has cells 0..{cells}")]
    NoSuchCell { cell: usize, cells: usize },
    #[error(
        "{dir} already holds a campaign (runs.jsonl); pass --resume to finish it, or choose another --out"
    )]
    Exists { dir: PathBuf },
    #[error("cannot --resume {dir}: {why}")]
    Resume { dir: PathBuf, why: String },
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
    outcome: Result<crate::score::Summary, String>,
    /// Seconds this run took in all (pool start, if any, included).
    elapsed_s: f64,
}

pub fn main(args: &CampaignArgs) -> u8 {
    let interrupted = crate::cli::interrupt_flag();
    match start(args) {
        Ok(prepared) => run_campaign(prepared, &interrupted),
        Err(e) => {
            eprintln!("swarm campaign: {e}");
            exit_codes::BAD_INPUT
        }
    }
}

struct Prepared {
    fresh_processes: bool,
    /// Where to record runs of the chosen cells, by cell index.
    record: Vec<bool>,
    campaign: Campaign,
    dir: PathBuf,
    jobs: usize,
    tag: String,
    records: Vec<RunRecord>,
    executable: PathBuf,
}

/// Everything that can be refused is refused here, before any process starts.
fn start(args: &CampaignArgs) -> Result<Prepared, CampaignStartError> {
    let campaign = config::load(&args.campaign, args.runs)?;
    let mut record = vec![false; campaign.cells.len()];
    for &cell in &args.record_cells {
        match record.get_mut(cell) {
            Some(r) => *r = true,
            None => {
                return Err(CampaignStartError::NoSuchCell {
                    cell,
                    cells: campaign.cells.len(),
                });
            }
        }
    }
    let jobs = match args.jobs {
        Some(0) => return Err(CampaignStartError::NoJobs),
        Some(j) => j,
        None => std::thread::available_parallelism().map_or(1, |n| n.get()),
    };
    let dir = args
        .out
        .clone()
        .unwrap_or_else(|| default_dir(&campaign.name));
    let resolved = campaign.resolved_toml();
    let records = if args.resume {
        let resume_err = |why: String| CampaignStartError::Resume {
            dir: dir.clone(),
            why,
        };
        let recorded = std::fs::read_to_string(dir.join("campaign.toml"))
            .map_err(|e| resume_err(format!("cannot read its campaign.toml: {e}")))?;
        if recorded != resolved {
            return Err(resume_err(format!(
                "it holds a different campaign than {} (its campaign.toml differs: name, runs, seed, base, grid or paper values)",
                args.campaign.display()
            )));
        }
        check_not_running(&dir).map_err(resume_err)?;
        read_records(&dir.join("runs.jsonl"), &campaign).map_err(resume_err)?
    } else {
        if dir.join("runs.jsonl").exists() {
            return Err(CampaignStartError::Exists { dir });
        }
        output::prepare_dir(&dir)?;
        output::write_file(&dir, "campaign.toml", &resolved)?;
        Vec::new()
    };
    output::prepare_dir(&dir)?;
    output::write_file(&dir, ".lock", &std::process::id().to_string())?;
    let executable = std::env::current_exe().map_err(|source| output::OutputError {
        path: PathBuf::from("/proc/self/exe"),
        source,
    })?;
    let tag = campaign_tag(&resolved, &dir);
    if args.resume {
        clean_up_dead_campaign(&tag);
    }
    swarm_protocol::domain::remove_stale(None);
    if record.iter().any(|r| *r) {
        output::prepare_dir(&dir.join("recordings"))?;
    }
    Ok(Prepared {
        fresh_processes: args.fresh_processes,
        record,
        campaign,
        dir,
        jobs,
        tag,
        records,
        executable,
    })
}

fn default_dir(name: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("results").join(format!("{name}-{}", utc_stamp(secs)))
}

/// `YYYYmmdd-HHMMSS` in UTC, from seconds since the epoch.
fn utc_stamp(secs: u64) -> String {
    let days = (secs / 86_400) as i64;
    let rem = secs % 86_400;
    // Civil from days (Howard Hinnant's algorithm).
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let day = doy - (153 * mp + 2) / 5 + 1;
    let month = if mp < 10 { mp + 3 } else { mp - 9 };
    let year = yoe + era * 400 + i64::from(month <= 2);
    format!(
        "{year:04}{month:02}{day:02}-{:02}{:02}{:02}",
        rem / 3600,
        rem % 3600 / 60,
        rem % 60
    )
}

/// The domain tag of this campaign in this folder: a resume finds what the
/// dead campaign left by it.
fn campaign_tag(resolved: &str, dir: &Path) -> String {
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    // FNV-1a: stable across builds, unlike std's hasher.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in resolved.bytes().chain(dir.to_string_lossy().bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("c{:08x}", h as u32)
}

/// Refuses to resume a campaign whose orchestrator is still alive.
fn check_not_running(dir: &Path) -> Result<(), String> {
    let Ok(pid) = std::fs::read_to_string(dir.join(".lock")) else {
        return Ok(());
    };
    let pid = pid.trim();
    let alive = std::fs::read(format!("/proc/{pid}/cmdline"))
        .map(|c| String::from_utf8_lossy(&c).contains("campaign"))
        .unwrap_or(false);
    if alive && pid != std::process::id().to_string() {
        return Err(format!("its campaign is still running (pid {pid})"));
    }
    Ok(())
}

/// Kills any process of the dead campaign's domains and removes the
/// domains' files (the parent-death signal normally killed the processes
/// already).
fn clean_up_dead_campaign(tag: &str) {
    use swarm_protocol::domain::{PREFIX_STEM, has_tag, shm_entries_with_prefix};
    for p in crate::procs::in_domains(tag) {
        if let Some(pid) = rustix::process::Pid::from_raw(p.pid as i32) {
            let _ = rustix::process::kill_process(pid, rustix::process::Signal::KILL);
        }
    }
    for path in shm_entries_with_prefix(PREFIX_STEM) {
        if path
            .file_name()
            .is_some_and(|n| has_tag(&n.to_string_lossy(), tag))
        {
            let _ = std::fs::remove_file(path);
        }
    }
    let roots = std::env::temp_dir().join("swarm");
    if let Ok(entries) = std::fs::read_dir(&roots) {
        for e in entries.filter_map(Result::ok) {
            if has_tag(&e.file_name().to_string_lossy(), tag) {
                let _ = std::fs::remove_dir_all(e.path());
            }
        }
    }
}

/// Reads runs.jsonl; a torn last line (the campaign died while writing it)
/// is cut off, any other bad line refuses the resume.
fn read_records(path: &Path, campaign: &Campaign) -> Result<Vec<RunRecord>, String> {
    let text = match std::fs::read_to_string(path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(Vec::new()),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let mut records = Vec::new();
    let mut good_len = 0;
    let lines: Vec<&str> = text.split_inclusive('\n').collect();
    for (i, line) in lines.iter().enumerate() {
        let complete = line.ends_with('\n');
        match RunRecord::from_json_line(line.trim_end()) {
            Ok(r) if complete => {
                if r.cell_index >= campaign.cells.len() || r.run >= campaign.runs {
                    return Err(format!(
                        "{} line {}: cell {} run {} is not in this campaign",
                        path.display(),
                        i + 1,
                        r.cell_index,
                        r.run
                    ));
                }
                records.push(r);
                good_len += line.len();
            }
            _ if i + 1 == lines.len() => break,
            Err(e) => return Err(format!("{} line {}: {e}", path.display(), i + 1)),
            Ok(_) => unreachable!("only the last line can lack its newline"),
        }
    }
    if good_len < text.len() {
        let f = std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .map_err(|e| format!("cannot repair {}: {e}", path.display()))?;
        f.set_len(good_len as u64)
            .map_err(|e| format!("cannot repair {}: {e}", path.display()))?;
    }
    Ok(records)
}

fn run_campaign(prepared: Prepared, interrupted: &AtomicBool) -> u8 {
    let Prepared {
        fresh_processes,
        record,
        campaign,
        dir,
        jobs,
        tag,
        mut records,
        executable,
    } = prepared;
    let done: BTreeSet<(usize, u32)> = records.iter().map(|r| (r.cell_index, r.run)).collect();
    // Cell by cell: a job's consecutive runs then mostly share N and reuse
    // the job's processes.
    let tasks: Vec<Task> = (0..campaign.cells.len())
        .flat_map(|cell| (0..campaign.runs).map(move |run| Task { cell, run }))
        .filter(|t| !done.contains(&(t.cell, t.run)))
        .collect();
    let total = tasks.len();
    eprintln!(
        "swarm campaign {}: {} cells × {} runs, {} recorded, {total} to run on {jobs} jobs, into {} (domain tag {tag})",
        campaign.name,
        campaign.cells.len(),
        campaign.runs,
        records.len(),
        dir.display()
    );
    let mut options = RunOptions::new(executable);
    options.domain_tag = Some(tag);

    let jsonl_path = dir.join("runs.jsonl");
    let mut jsonl = match std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(&jsonl_path)
    {
        Ok(f) => f,
        Err(e) => {
            eprintln!("swarm campaign: cannot open {}: {e}", jsonl_path.display());
            return exit_codes::BAD_INPUT;
        }
    };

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
    std::thread::scope(|scope| {
        for _ in 0..jobs.min(total.max(1)) {
            let (task_rx, done_tx) = (task_rx.clone(), done_tx.clone());
            let job = Job {
                campaign: &campaign,
                options: &options,
                fresh_processes,
                record: &record,
                recordings: dir.join("recordings"),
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
                seed: run_seed(campaign.seed, finished.task.run),
                outcome: finished.outcome,
            };
            // Durable before it is counted: a kill after this loses nothing.
            let line = record.to_json_line() + "\n";
            if let Err(e) = jsonl
                .write_all(line.as_bytes())
                .and_then(|()| jsonl.sync_data())
            {
                write_error = Some(e);
                interrupted.store(true, Ordering::Relaxed);
                break;
            }
            records.push(record);
            progress.advance(started);
        }
    });
    progress.finish();
    if let Some(e) = write_error {
        eprintln!(
            "swarm campaign: cannot append to {}: {e}",
            jsonl_path.display()
        );
        return exit_codes::RUN_FAILED;
    }
    let elapsed = started.elapsed().as_secs_f64();
    let ran = records.len() - done.len();
    if interrupted.load(Ordering::Relaxed) {
        eprintln!(
            "swarm campaign: interrupted after {ran} of {total} runs; finish with: swarm campaign {} --out {} --resume",
            campaign.source.display(),
            dir.display()
        );
        return exit_codes::INTERRUPTED;
    }
    records.sort_by_key(|r| (r.cell_index, r.run));
    let stats = table::cell_stats(&campaign, &records);
    let md = table::table_markdown(&campaign, &stats);
    let written = output::write_file(&dir, "table.md", &md)
        .and_then(|_| output::write_file(&dir, "table.csv", &table::table_csv(&stats)));
    if let Err(e) = written {
        eprintln!("swarm campaign: {e}");
        return exit_codes::RUN_FAILED;
    }
    let _ = std::fs::remove_file(dir.join(".lock"));
    print!("{md}");
    if ran > 0 {
        let outside_s = (running_s - ticking_s).max(0.0);
        eprintln!(
            "swarm campaign: {ran} runs in {elapsed:.1} s ({:.1} runs/s); outside ticks (start-up, configuration, shutdown): {:.1} ms per run, {:.0} % of run time",
            ran as f64 / elapsed,
            1e3 * outside_s / ran as f64,
            100.0 * outside_s / running_s.max(f64::MIN_POSITIVE),
        );
    }
    exit_codes::OK
}

/// One job: takes tasks until none are left, reusing its processes while
/// the runs' N stays the same; a failed run's processes are replaced.
/// What a worker needs to know about its campaign.
struct Job<'a> {
    campaign: &'a Campaign,
    options: &'a RunOptions,
    fresh_processes: bool,
    record: &'a [bool],
    recordings: PathBuf,
}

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
        let result = match pool.as_mut() {
            Some(p) => p.run(&scenario, options, interrupted),
            None => Pool::start(scenario.robots, &scenario.agent, options, interrupted).and_then(
                |mut p| {
                    let r = p.run(&scenario, options, interrupted);
                    pool = Some(p);
                    r
                },
            ),
        };
        if matches!(result, Err(RunError::Interrupted { .. })) {
            break;
        }
        let outcome = result.map_err(|e| e.to_string()).and_then(|o| {
            if job.record[task.cell] {
                let file = job
                    .recordings
                    .join(format!("cell{}-run{}.mcap", task.cell, task.run));
                crate::recording::write(&file, &scenario, &o.summary, &o.frames)
                    .map_err(|e| e.to_string())?;
            }
            Ok(o.summary)
        });
        let finished = Done {
            task,
            outcome,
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn utc_stamps() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-13 19:32:59 UTC
        assert_eq!(utc_stamp(1_797_190_379), "20261213-193259");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }
}

//! What each command of `swarm` does: parse what it was given, refuse bad
//! input before anything starts, call the engine, the campaign runner or
//! the reports, and print.

use std::path::{Path, PathBuf};

use swarm_campaign::{CampaignOptions, MergeOptions};
use swarm_engine::RunError;
use swarm_engine::scenario;
use swarm_engine::scenario::ScenarioError;
use swarm_engine::signals::interrupt_flag;
use swarm_engine::{RunOptions, run};
use swarm_reports::live::{self, LiveServer};
use swarm_reports::recording;
use swarm_results::run_folder::RUN_FILES;
use swarm_results::{
    AtomicFile, CAMPAIGN_FILE, CsvRow, RUNS_FILE, RowWriter, RunFolder, Summary, TABLE_CSV_FILE,
    TABLE_MD_FILE, TickSink, TrajectoryRow, check_outputs, output_target, prepare_dir,
    write_atomic,
};

use crate::campaign_progress::CampaignProgress;
use crate::cli::{
    CampaignArgs, CampaignCommand, Cli, Commands, HostArgs, MergeArgs, PlotArgs, ProtocolArgs,
    ReplayArgs, RunArgs,
};
use crate::error::CliError;
use crate::progress::{Progress, TickProgress};
use crate::recorder::{McapRecorder, recorder_for, run_info};
use crate::summary_text::readable;

/// Runs the command `cli` names; returns the name its messages go under
/// (`swarm`, `swarm campaign`, ...) and how it ended.
pub fn dispatch(cli: Cli) -> (&'static str, Result<(), CliError>) {
    match cli.command {
        None => ("swarm", run_command(&cli.run)),
        Some(Commands::Run(args)) => ("swarm", run_command(&args)),
        Some(Commands::Campaign(CampaignArgs {
            command: Some(CampaignCommand::Merge(args)),
            ..
        })) => ("swarm campaign merge", merge_command(&args)),
        Some(Commands::Campaign(args)) => ("swarm campaign", campaign_command(&args)),
        Some(Commands::Replay(args)) => ("swarm replay", replay_command(&args)),
        Some(Commands::Plot(args)) => ("swarm plot", plot_command(&args)),
        Some(Commands::Bench(args)) => ("swarm bench", crate::bench::main(&args)),
        Some(Commands::Protocol(args)) => ("swarm protocol", protocol_command(&args)),
        Some(Commands::Host(args)) => ("swarm host", host_command(&args)),
        Some(Commands::Control(args)) => ("swarm control", crate::control::control_command(&args)),
    }
}

/// The transport to other hosts every run is given (used only by a
/// scenario with `[[host]]`s).
fn transport() -> Option<swarm_engine::remote::SharedTransport> {
    Some(std::sync::Arc::new(swarm_hosts::ZenohTransport))
}

/// `swarm host`: lends this machine's robots until SIGINT or SIGTERM.
fn host_command(args: &HostArgs) -> Result<(), CliError> {
    let options = swarm_hosts::HostOptions {
        listen: args.listen.clone(),
        token_file: args.token_file.clone(),
        allow: args.allow.clone(),
        domain_tag: args.domain_tag.clone(),
        // Measured here, as `swarm run` measures its machine.
        pin_small_runs: crate::placement::calibration(&executable()?).is_some_and(|c| c.pin()),
    };
    let unspecified = args
        .listen
        .parse::<std::net::SocketAddr>()
        .is_ok_and(|a| a.ip().is_unspecified());
    if unspecified {
        eprintln!(
            "{}",
            every_interface("swarm host", "--listen", &args.listen)
        );
    }
    let said = |line: &str| eprintln!("swarm host: {line}");
    swarm_hosts::serve(&options, interrupt_flag(), &said).map_err(CliError::Host)
}

/// The warning for an address that binds every interface of the machine.
fn every_interface(command: &str, option: &str, address: &str) -> String {
    format!(
        "{command}: warning: {option} {address} accepts connections on every network interface of this machine; give the address of the one interface that should reach it"
    )
}

fn executable() -> Result<PathBuf, CliError> {
    std::env::current_exe().map_err(CliError::Executable)
}

/// The folder a file goes into (`.` for a bare name).
fn parent_of(file: &Path) -> &Path {
    file.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// Refuses, before anything starts, an output file `option` names whose
/// folder cannot be written or whose path holds anything but a regular
/// file (a device, a fifo, a folder...).
fn check_output_file(option: &'static str, file: &Path) -> Result<(), CliError> {
    let bad = |source| CliError::Option { option, source };
    prepare_dir(parent_of(file)).map_err(bad)?;
    output_target(file).map_err(bad)?;
    Ok(())
}

/// The live view's server on `addr` (`--live`), with the SDK's warnings
/// (a viewer refused) on stderr, and with `control` its service
/// `/control`.
fn start_live(
    addr: &str,
    name: &str,
    control: Option<(live::ControlHandler, String)>,
) -> Result<LiveServer, CliError> {
    let addr = live::parse_addr(addr)?;
    if addr.ip().is_unspecified() {
        eprintln!("{}", every_interface(name, "--live", &addr.to_string()));
    }
    crate::sdk_log::install();
    Ok(LiveServer::start(addr, name, control)?)
}

/// The live view's `/control` for a steered run: each request asked on
/// the run's channel, its answer awaited (30 s at most), and a fresh
/// token a request must carry.
fn live_control(control: &swarm_engine::steering::Control) -> (live::ControlHandler, String) {
    let ask = control.ask.clone();
    let handler: live::ControlHandler = std::sync::Arc::new(move |command: &str, by: &str| {
        let answer = swarm_engine::steering::ask_run(&ask, command, by.to_string());
        serde_json::to_value(answer).unwrap_or_else(
            |e| serde_json::json!({ "ok": false, "message": format!("the answer: {e}") }),
        )
    });
    (handler, control_token())
}

/// 16 random lowercase hex digits (the system's random source).
fn control_token() -> String {
    use std::io::Read;
    let mut bytes = [0u8; 8];
    let from_system = std::fs::File::open("/dev/urandom")
        .and_then(|mut f| f.read_exact(&mut bytes))
        .is_ok();
    if !from_system {
        // std's hasher keys come from the system's random source too.
        use std::hash::{BuildHasher, Hasher};
        let mut hasher = std::collections::hash_map::RandomState::new().build_hasher();
        hasher.write_u128(
            std::time::SystemTime::now()
                .duration_since(std::time::UNIX_EPOCH)
                .map_or(0, |d| d.as_nanos()),
        );
        hasher.write_u32(std::process::id());
        bytes = hasher.finish().to_le_bytes();
    }
    bytes.iter().map(|b| format!("{b:02x}")).collect()
}

/// Ticks per second a lockstep run streams with `--live` by default.
const DEFAULT_LIVE_RATE: f64 = 10.0;

fn run_command(args: &RunArgs) -> Result<(), CliError> {
    let mut scenario = scenario::load(args.scenario.as_deref(), &args.sets, args.seed)?;
    for arg in &args.hosts {
        let (name, address) = arg
            .split_once('=')
            .ok_or_else(|| ScenarioError::HostOverride {
                arg: arg.clone(),
                reason: "give NAME=HOST:PORT".into(),
            })?;
        scenario.set_host_address(name, address)?;
    }
    for warning in scenario.warnings() {
        eprintln!("swarm: warning: {warning}");
    }
    if let Some(dir) = &args.out {
        let option = |source| CliError::Option {
            option: "--out",
            source,
        };
        prepare_dir(dir).map_err(option)?;
        check_outputs(dir, &RUN_FILES).map_err(option)?;
        if !scenario.agent.is_empty() {
            let logs = dir.join("agents");
            prepare_dir(&logs).map_err(option)?;
            let names: Vec<String> = scenario
                .agent
                .iter()
                .flat_map(|a| a.robot_ids())
                .map(|id| format!("{id}.log"))
                .collect();
            check_outputs(&logs, &names.iter().map(String::as_str).collect::<Vec<_>>())
                .map_err(option)?;
        }
    }
    if let Some(file) = &args.record {
        check_output_file("--record", file)?;
    }
    if let Some(tag) = &args.domain_tag
        && !swarm_protocol::domain::valid_tag(tag)
    {
        return Err(CliError::DomainTag(tag.clone()));
    }
    let mut options = RunOptions::new(executable()?);
    options.transport = transport();
    // Every run has a tag, so that `swarm control TAG` finds it.
    let tag = args
        .domain_tag
        .clone()
        .unwrap_or_else(|| format!("r{}", std::process::id()));
    options.domain_tag = Some(tag.clone());
    // Paced in the world, so that what a viewer sees is what it steers.
    let pace_hz = match (&args.live, scenario.clock.mode) {
        (Some(_), swarm_engine::scenario::ClockMode::Lockstep) => {
            args.live_rate.unwrap_or(DEFAULT_LIVE_RATE)
        }
        _ => 0.0,
    };
    options.steering = Some(swarm_engine::steering::Control::new(pace_hz));
    if std::io::IsTerminal::is_terminal(&std::io::stderr()) || args.live.is_some() {
        eprintln!(
            "swarm: steer this run with `swarm control {tag} REQUEST` (pause, step, kill, jam, stop: README \"Steering\")"
        );
    }
    options.radar_threads = args.radar_threads;
    // Each `[[agent]]`'s whole output, as it comes (kept if the run fails).
    options.agent_logs = args.out.as_ref().map(|dir| dir.join("agents"));
    // A CPU of the machine may still be outside what this process was
    // given (a Slurm task's, a container's cpuset): pinning there fails.
    let allowed = swarm_engine::supervisor::allowed_cpus();
    if let Some(cpu) = args.cpus.iter().find(|c| !allowed.contains(c)) {
        return Err(CliError::Cpus {
            cpu: *cpu,
            allowed: cpu_list(&allowed),
        });
    }
    options.cpus = if !args.cpus.is_empty() {
        args.cpus.clone()
    } else if !args.no_pin
        && scenario.robots <= swarm_engine::pool::PIN_UP_TO
        && scenario.clock.mode == swarm_engine::scenario::ClockMode::Lockstep
        && crate::placement::calibration(&options.executable).is_some_and(|c| c.pin())
    {
        // SAFETY: a plain query of the calling thread's CPU.
        let cpu = unsafe { libc::sched_getcpu() };
        usize::try_from(cpu).map(|c| vec![c]).unwrap_or_default()
    } else {
        Vec::new()
    };
    if let Some(rate) = args.live_rate
        && !(rate.is_finite() && rate >= 0.0)
    {
        return Err(CliError::Rate {
            option: "--live-rate",
            value: rate,
            zero: ", or 0 (as fast as the run)",
        });
    }
    // Bound before anything starts: a port in use is bad input. A steered
    // run's view offers `/control` too.
    let control = options.steering.as_ref().map(live_control);
    let token = control.as_ref().map(|(_, token)| token.clone());
    let live = match &args.live {
        Some(addr) => Some(start_live(addr, "swarm run", control)?),
        None => None,
    };
    swarm_protocol::domain::remove_stale(None);
    let interrupted = interrupt_flag();

    // A score command reads the run's folder: without --out, one made for
    // it and removed after.
    let scored = !scenario.task_section.score.is_empty();
    let scratch = match (scored, &args.out) {
        (true, None) => Some(scratch_run_folder()?),
        _ => None,
    };
    let run_dir = args
        .out
        .clone()
        .or_else(|| scratch.as_ref().map(|d| d.path().to_path_buf()));
    let mut sinks: Vec<Box<dyn TickSink>> = Vec::new();
    if let Some(dir) = &run_dir {
        let folder = RunFolder::create(dir, &scenario.to_resolved_toml());
        // A steered run keeps the scenario that gives it again.
        let steered = scenario.clone();
        let mut folder = folder
            .map_err(CliError::Output)?
            .with_replay(Box::new(move |summary| {
                swarm_engine::steering::replay(&steered, &summary.interventions).to_resolved_toml()
            }));
        if !scenario.task().is_default() {
            folder = folder
                .with_task(scenario.task().metric_names())
                .map_err(CliError::Output)?;
        }
        if scenario.radio.is_some() {
            folder = folder.with_radio().map_err(CliError::Output)?;
        }
        sinks.push(Box::new(folder));
    }
    if let Some(file) = &args.record {
        sinks.push(recorder_for(file, &scenario).map_err(CliError::Output)?);
    }
    if let Some(server) = live {
        let control = token
            .map(|t| format!("; control token {t} for /control"))
            .unwrap_or_default();
        eprintln!(
            "swarm: live on ws://{} (Foxglove: Open connection, Foxglove WebSocket){control}",
            server.addr()
        );
        if args.live_wait {
            eprintln!("swarm: waiting for a viewer to connect");
            if !server.wait_for_viewer(&interrupted) {
                return Err(RunError::Interrupted {
                    tick: 0,
                    summary: None,
                }
                .into());
            }
        }
        // The world paces the run (`pace_hz`), not the view.
        let view = server
            .view(&run_info(&scenario), None)
            .map_err(CliError::Live)?;
        sinks.push(Box::new(view));
    }
    let progress = Progress::on_terminal(&scenario);
    if let Some(progress) = &progress {
        options.startup_progress = Some(progress.clone());
        sinks.push(Box::new(TickProgress(progress.clone())));
    }
    let outcome = run(&scenario, &options, &interrupted, &mut sinks);
    // Gone before the summary, an error or an interruption is printed.
    if let Some(progress) = &progress {
        progress.clear();
    }
    let outcome = match outcome {
        Ok(outcome) => outcome,
        Err(RunError::Interrupted {
            tick,
            summary: Some(summary),
        }) => return Err(keep_interrupted(sinks, tick, &summary, args)),
        Err(e) => return Err(e.into()),
    };
    let mut summary = outcome.summary;
    let mut sinks = sinks.into_iter();
    let mut score_error = None;
    if let Some(dir) = run_dir.as_deref().filter(|_| scored) {
        // The run's files first, then its score, which every other output
        // and summary.json then hold.
        let folder = sinks.next().expect("the run folder is the first output");
        folder.finish(&summary).map_err(CliError::Output)?;
        let section = &scenario.task_section;
        score_error = swarm_engine::score_command::score_into(section, dir, &mut summary).err();
        let path = dir.join(swarm_results::SUMMARY_FILE);
        write_atomic(&path, summary.to_json_pretty().as_bytes()).map_err(CliError::Output)?;
    }
    for sink in sinks {
        sink.finish(&summary).map_err(CliError::Output)?;
    }
    print_summary(&summary, args.json);
    match score_error {
        Some(error) => Err(CliError::Score {
            error,
            kept: args.out.clone(),
        }),
        None => Ok(()),
    }
}

/// A private folder for the files a score command reads, when the run
/// keeps none (no `--out`): removed when dropped.
fn scratch_run_folder() -> Result<tempfile::TempDir, CliError> {
    tempfile::Builder::new()
        .prefix("swarm-score-")
        .tempdir()
        .map_err(|e| CliError::Output(swarm_results::ResultsError::write(std::env::temp_dir(), e)))
}

/// Finishes an interrupted run's outputs with the summary of the ticks it
/// had, as a completed run's are (a signal meanwhile only sets the flag
/// again): the error that says so, or the one that says why they could
/// not be written.
fn keep_interrupted(
    sinks: Vec<Box<dyn TickSink>>,
    tick: u64,
    summary: &Summary,
    args: &RunArgs,
) -> CliError {
    for sink in sinks {
        if let Err(e) = sink.finish(summary) {
            return CliError::Output(e);
        }
    }
    let kept = args.out.iter().chain(&args.record).cloned().collect();
    CliError::Interrupted { tick, kept }
}

fn print_summary(summary: &Summary, json: bool) {
    if json {
        println!("{}", summary.to_json_line());
    } else {
        print!("{}", readable(summary));
    }
}

fn campaign_command(args: &CampaignArgs) -> Result<(), CliError> {
    if let Some(dir) = args.out.as_deref().filter(|d| d.exists()) {
        let files = [CAMPAIGN_FILE, RUNS_FILE, TABLE_CSV_FILE, TABLE_MD_FILE];
        check_outputs(dir, &files).map_err(|source| CliError::Option {
            option: "--out",
            source,
        })?;
    }
    let options = CampaignOptions {
        campaign: args
            .campaign
            .clone()
            .expect("clap requires the campaign file"),
        runs: args.runs,
        jobs: args.jobs,
        out: args.out.clone(),
        // What a campaign writes first: its folder holds one once it exists.
        resume: args.resume
            || (args.resume_or_start
                && args
                    .out
                    .as_ref()
                    .is_some_and(|dir| dir.join(CAMPAIGN_FILE).exists())),
        record_cells: args.record_cells.clone(),
        keep_agent_values: args.keep_agent_values,
        fresh_processes: args.fresh_processes,
        shard: args.shard,
        // A job on a core of its own is a pinned run: only where this
        // machine measured that faster.
        pin_jobs: !args.no_pin
            && crate::placement::calibration(&executable()?).is_some_and(|c| c.pin()),
        executable: executable()?,
        transport: transport(),
    };
    let interrupted = interrupt_flag();
    let prepared = swarm_campaign::prepare(&options)?;
    eprintln!("swarm campaign {}", prepared.plan());
    for warning in prepared.warnings() {
        eprintln!("swarm campaign: warning: {warning}");
    }
    let mut progress = CampaignProgress::new(prepared.to_run());
    let finished = swarm_campaign::run(
        prepared,
        &options,
        Some(&McapRecorder),
        &interrupted,
        &mut |done| progress.advance(done),
    );
    progress.finish();
    let finished = finished?;
    if let Some(t) = finished.throughput {
        let outside_s = (t.running_s - t.ticking_s).max(0.0);
        eprintln!(
            "swarm campaign: {} runs in {:.1} s ({:.1} runs/s); outside ticks (start-up, configuration, shutdown): {:.1} ms per run, {:.0} % of run time",
            t.runs,
            t.elapsed_s,
            t.runs as f64 / t.elapsed_s,
            1e3 * outside_s / t.runs as f64,
            100.0 * outside_s / t.running_s.max(f64::MIN_POSITIVE),
        );
    }
    print!("{}", finished.table_md);
    failed_runs(
        "swarm campaign",
        &finished.failures,
        format!(
            "its tables are written; run them again with: {}",
            finished.resume
        ),
    )
}

/// Exit 3 when runs failed outside the robots, so that a scheduler sees it
/// (its tables are written all the same); a warning when only the robots'
/// own programs failed, which is a result, not a fault.
fn failed_runs(
    what: &'static str,
    failures: &swarm_results::Failures,
    hint: String,
) -> Result<(), CliError> {
    let Some(failed) = failures.describe() else {
        return Ok(());
    };
    match failures.infrastructure {
        0 => {
            eprintln!("{what}: warning: {failed}");
            Ok(())
        }
        _ => Err(CliError::FailedRuns { failed, hint }),
    }
}

fn merge_command(args: &MergeArgs) -> Result<(), CliError> {
    let merged = swarm_campaign::merge(&MergeOptions {
        out: args.out.clone(),
        shards: args.shards.clone(),
        partial: args.partial,
    })?;
    eprintln!(
        "swarm campaign merge: shards {} of {} ({} runs) into {}",
        swarm_campaign::shard::list(&merged.shards),
        merged.name,
        merged.runs,
        merged.dir.display()
    );
    if !merged.missing.is_empty() {
        eprintln!(
            "swarm campaign merge: partial: shard{} {} missing, {} of the campaign's {} runs merged; finish with: swarm campaign {} --out {} --resume",
            if merged.missing.len() == 1 { "" } else { "s" },
            swarm_campaign::shard::list(&merged.missing),
            merged.runs,
            merged.total,
            merged.dir.join(swarm_results::CAMPAIGN_FILE).display(),
            merged.dir.display()
        );
    }
    print!("{}", merged.table_md);
    failed_runs(
        "swarm campaign merge",
        &merged.failures,
        "the merged tables are written; run the failed runs again with --resume in the shards they came from, then merge again".into(),
    )
}

fn plot_command(args: &PlotArgs) -> Result<(), CliError> {
    let files = if args.campaign {
        swarm_reports::plot::plot_campaign(&args.dir, args.out.as_deref())?
    } else {
        swarm_reports::plot::plot_run(&args.dir, args.out.as_deref())?
    };
    for f in files {
        println!("{}", f.display());
    }
    Ok(())
}

fn replay_command(args: &ReplayArgs) -> Result<(), CliError> {
    let files = [
        ("--trajectory", &args.trajectory),
        ("--velocity", &args.velocity),
        ("--agent-values", &args.agent_values),
    ];
    for (option, path) in files {
        if let Some(path) = path {
            check_output_file(option, path)?;
        }
    }
    let recording = recording::read(&args.recording)?;
    if let Some(addr) = &args.live {
        if !(args.speed.is_finite() && args.speed > 0.0) {
            return Err(CliError::Rate {
                option: "--speed",
                value: args.speed,
                zero: "",
            });
        }
        let server = start_live(addr, "swarm replay", None)?;
        eprintln!(
            "swarm: serving {} on ws://{} (Foxglove: Open connection, Foxglove WebSocket)",
            args.recording.display(),
            server.addr()
        );
        let interrupted = interrupt_flag();
        if args.live_wait {
            eprintln!("swarm: waiting for a viewer to connect");
            if !server.wait_for_viewer(&interrupted) {
                return Err(RunError::Interrupted {
                    tick: 0,
                    summary: None,
                }
                .into());
            }
        }
        live::serve_recording(&args.recording, &server, args.speed, &interrupted)?;
        if interrupted.load(std::sync::atomic::Ordering::Relaxed) {
            return Err(RunError::Interrupted {
                tick: 0,
                summary: None,
            }
            .into());
        }
    }
    if let Some(path) = &args.trajectory {
        let rows = recording.frames.iter().flat_map(|f| f.rows());
        write_rows::<TrajectoryRow>("--trajectory", path, rows)?;
    }
    if let Some(path) = &args.velocity {
        write_rows("--velocity", path, recording.velocities.iter().copied())?;
    }
    if let Some(path) = &args.agent_values {
        write_rows(
            "--agent-values",
            path,
            recording.agent_values.iter().cloned(),
        )?;
    }
    print_summary(&recording.summary, args.json);
    Ok(())
}

/// Writes `rows` as the CSV file `path` that `option` names, atomically.
fn write_rows<R: CsvRow>(
    option: &'static str,
    path: &Path,
    rows: impl Iterator<Item = R>,
) -> Result<(), CliError> {
    let option = |source| CliError::Option { option, source };
    prepare_dir(parent_of(path)).map_err(option)?;
    let mut out =
        RowWriter::<R, _>::new(path, AtomicFile::create(path).map_err(option)?).map_err(option)?;
    for row in rows {
        out.write(&row).map_err(option)?;
    }
    out.into_inner()
        .and_then(AtomicFile::commit)
        .map_err(option)?;
    Ok(())
}

/// The wire protocol of this binary, from its own definitions.
fn protocol_command(args: &ProtocolArgs) -> Result<(), CliError> {
    let description = swarm_protocol::describe::describe(args.robots);
    if args.json {
        println!(
            "{}",
            serde_json::to_string_pretty(&description).expect("a description serialises")
        );
    } else {
        print!("{}", description.text());
    }
    Ok(())
}

/// CPUs as `taskset` lists them: `0-3,6`.
fn cpu_list(cpus: &[usize]) -> String {
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    for &cpu in cpus {
        match ranges.last_mut() {
            Some((_, end)) if *end + 1 == cpu => *end = cpu,
            _ => ranges.push((cpu, cpu)),
        }
    }
    ranges
        .iter()
        .map(|&(a, b)| match a == b {
            true => a.to_string(),
            false => format!("{a}-{b}"),
        })
        .collect::<Vec<_>>()
        .join(",")
}

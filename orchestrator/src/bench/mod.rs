//! `swarm bench`: what a lockstep tick costs, how long a run takes to
//! start, how much memory one robot process holds, and what a recording
//! costs per tick, each tick read against its two floors, measured in the
//! same invocation: the IPC floor (one hop between two processes,
//! [`floor`]) and the compute floor (the same ticks in one process with no
//! IPC, [`compute`]). Figures, not assertions: BENCHMARKS.md records them
//! with the machine they came from.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use clap::Args;
use swarm_engine::scenario::Scenario;
use swarm_engine::signals::interrupt_flag;
use swarm_engine::{RunOptions, run};
use swarm_results::{ResultsError, Summary, Tick, TickSink};

use crate::error::CliError;
use compute::ComputeFloor;
use floor::{FloorOptions, Placement, Receive};
use stats::{median, quantile};

pub mod compute;
pub mod floor;
mod live;
mod realtime;
pub mod stats;

#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Robot counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 100])]
    pub robots: Vec<u32>,
    /// Ticks per run (lockstep and in-process).
    #[arg(long, default_value_t = 2000)]
    pub ticks: u32,
    /// Runs per robot count (medians are taken over all ticks of all runs,
    /// start-up over runs).
    #[arg(long, default_value_t = 3)]
    pub repeats: u32,
    /// Measure realtime runs instead: at each of these rates (ticks per
    /// wall-clock second), for each robot count, the world's tick jitter,
    /// the deadline misses, the achieved time scale and the CPU used.
    #[arg(long, value_delimiter = ',', num_args = 0.., default_missing_value = "10,100,1000")]
    pub realtime: Option<Vec<f64>>,
    /// With --realtime: wall-clock seconds per run.
    #[arg(long, default_value_t = 10.0)]
    pub seconds: f64,
    /// Ticks of the run that times a recording, at most --ticks (0: no
    /// recording column). A recording costs about N² per tick (every
    /// detection link is drawn): lower it for N in the hundreds.
    #[arg(long, default_value_t = 200)]
    pub record_ticks: u32,
    /// Measure only what the live view costs (`swarm run --live`): each N
    /// run without a viewer and with one subscribed to every topic.
    #[arg(long, conflicts_with_all = ["realtime", "floor", "in_process"])]
    pub live_view: bool,
    /// Measure only the IPC floor: one hop between two processes (a sample
    /// published, its reader woken), and the same hop without the wake-up.
    #[arg(long, conflicts_with = "realtime")]
    pub floor: bool,
    /// Measure only the compute floor: the same ticks in this one process
    /// with no IPC, timed by part.
    #[arg(long, conflicts_with = "realtime")]
    pub in_process: bool,
    /// Detections in each sample of the IPC floor's hop (24 bytes each).
    #[arg(long, default_value_t = 1, value_parser = clap::value_parser!(u32).range(0..=999))]
    pub floor_detections: u32,
    /// The IPC floor's timed round trips (after --warm-up untimed ones).
    #[arg(long, default_value_t = 20_000, hide = true)]
    pub round_trips: u32,
    #[arg(long, default_value_t = 1_000, hide = true)]
    pub warm_up: u32,
    /// Tag of the IPC floor's domains, to find their files from outside.
    #[arg(long, hide = true)]
    pub domain_tag: Option<String>,
    /// Pin each lockstep run's processes to these CPUs (e.g. `--cpus 0`, as
    /// `swarm run` does by default for N <= 100); not pinned by default.
    #[arg(long, value_delimiter = ',', value_name = "CPU,...")]
    pub cpus: Vec<usize>,
}

/// The paper's scenario, [P], with a rendezvous threshold no run can meet,
/// so that every run lasts exactly `ticks` ticks.
fn bench_scenario(robots: u32, ticks: u32, seed: u64) -> Scenario {
    let defaults = Scenario::default();
    Scenario {
        robots,
        seed,
        max_time_s: f64::from(ticks) * defaults.dt_s,
        rendezvous_km: 1e-9,
        ..defaults
    }
}

/// kB fields of /proc/PID/status and smaps_rollup.
fn memory_kb(pid: u32) -> Option<(u64, u64)> {
    let field = |text: &str, name: &str| -> Option<u64> {
        text.lines()
            .find(|l| l.starts_with(name))?
            .split_whitespace()
            .nth(1)?
            .parse()
            .ok()
    };
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let rollup = std::fs::read_to_string(format!("/proc/{pid}/smaps_rollup")).ok()?;
    Some((field(&status, "VmRSS:")?, field(&rollup, "Pss:")?))
}

/// Watches the tagged run's robot 2 and keeps the largest RSS/PSS seen.
fn watch_robot_memory(tag: String, stop: Arc<AtomicBool>, peak: Arc<Mutex<(u64, u64)>>) {
    while !stop.load(Ordering::Relaxed) {
        for p in swarm_engine::procs::in_domains(&tag) {
            if p.cmdline.starts_with("robot-agent ")
                && p.cmdline.contains(" --id 2 ")
                && let Some((rss, pss)) = memory_kb(p.pid)
            {
                let mut peak = peak.lock().unwrap();
                peak.0 = peak.0.max(rss);
                peak.1 = peak.1.max(pss);
            }
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// Keeps the interval between consecutive frames, as the world stamped
/// them: the whole cycle of a tick.
#[derive(Default)]
struct TickTimes {
    last_ns: Option<u64>,
    intervals_us: Arc<Mutex<Vec<f64>>>,
}

impl TickSink for TickTimes {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        if let Some(last) = self.last_ns.replace(tick.published_ns) {
            let us = tick.published_ns.saturating_sub(last) as f64 / 1e3;
            self.intervals_us.lock().unwrap().push(us);
        }
        Ok(())
    }

    fn finish(self: Box<Self>, _: &Summary) -> Result<(), ResultsError> {
        Ok(())
    }
}

/// Times another sink's work per tick.
struct Timed {
    inner: Box<dyn TickSink>,
    spent: Arc<Mutex<(Duration, u64)>>,
}

impl TickSink for Timed {
    fn tick(&mut self, tick: &Tick) -> Result<(), ResultsError> {
        let began = Instant::now();
        let result = self.inner.tick(tick);
        let mut spent = self.spent.lock().unwrap();
        spent.0 += began.elapsed();
        spent.1 += 1;
        result
    }

    fn finish(self: Box<Self>, summary: &Summary) -> Result<(), ResultsError> {
        let began = Instant::now();
        let result = self.inner.finish(summary);
        self.spent.lock().unwrap().0 += began.elapsed();
        result
    }
}

fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

pub fn main(args: &BenchArgs) -> Result<(), CliError> {
    let executable = std::env::current_exe().map_err(CliError::Executable)?;
    let interrupted = interrupt_flag();
    if let Some(tag) = &args.domain_tag
        && !swarm_protocol::domain::valid_tag(tag)
    {
        return Err(CliError::DomainTag(tag.clone()));
    }
    if args.realtime.is_none() && (args.in_process || !args.floor) {
        // Refused before anything starts: a bad N is bad input.
        for &robots in &args.robots {
            bench_scenario(robots, args.ticks, 1).validate()?;
        }
    }
    if let Some(rates) = &args.realtime {
        return realtime::realtime(args, rates, &executable, &interrupted);
    }
    if args.live_view {
        return live::live_view(args, &executable, &interrupted);
    }
    if args.floor || args.in_process {
        if args.floor {
            ipc_floor(args, &executable, &interrupted)?;
        }
        if args.in_process {
            compute_floor(args);
        }
        return Ok(());
    }
    let hop_us = ipc_floor(args, &executable, &interrupted)?;
    println!();
    let compute = compute_floor(args);
    println!();
    lockstep(args, &executable, &interrupted, hop_us, &compute)
}

/// Prints the IPC floor's section; returns the floor, µs per hop.
fn ipc_floor(
    args: &BenchArgs,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<f64, CliError> {
    let options = FloorOptions {
        round_trips: args.round_trips.max(1),
        warm_up: args.warm_up,
        detections: args.floor_detections as usize,
        domain_tag: args.domain_tag.clone(),
    };
    let out_bytes = size_of::<swarm_protocol::DetectionHeader>()
        + options.detections * size_of::<swarm_protocol::Detection>();
    println!(
        "swarm bench --floor: IPC floor, orchestrator <-> a child process over a robot's services: \
         {} detection(s) out ({out_bytes} B with header), a {} B command back; \
         a hop is half a round trip; {} round trips after {} warm-up, {} cores",
        options.detections,
        size_of::<swarm_protocol::Command>(),
        options.round_trips,
        options.warm_up,
        cores()
    );
    println!("| receive | placement | median hop µs | p99 hop µs | lost wake-ups |");
    println!("|---|---|---:|---:|---:|");
    let mut measured = Vec::new();
    for (receive, placement) in floor::CASES {
        if !placement.possible() {
            continue;
        }
        let hops = floor::measure(executable, &options, receive, placement, interrupted)?;
        let lost = match receive {
            Receive::Wake => hops.lost_wakeups.to_string(),
            Receive::Timed | Receive::Spin => "–".into(),
        };
        println!(
            "| {} | {} | {:.2} | {:.2} | {lost} |",
            receive.label(),
            placement.label(),
            hops.median_us,
            hops.p99_us
        );
        measured.push((receive, placement, hops.median_us));
    }
    let median_of = |receive, placement| {
        measured
            .iter()
            .find(|&&(r, p, _)| (r, p) == (receive, placement))
            .map(|&(.., us)| us)
    };
    if let (Some(woken), Some(spun)) = (
        median_of(Receive::Wake, Placement::TwoCores),
        median_of(Receive::Spin, Placement::TwoCores),
    ) {
        println!(
            "The wake-up's own cost across cores: {:.1} µs per hop (medians, event wake − busy poll).",
            woken - spun
        );
    }
    // The floor is the cheapest woken hop, wherever the processes ran.
    let floor_us = measured
        .iter()
        .filter(|(receive, ..)| receive.notifies())
        .map(|&(.., us)| us)
        .fold(f64::INFINITY, f64::min);
    println!("IPC floor: {floor_us:.2} µs per hop (the lowest median of a woken hop above).");
    Ok(floor_us)
}

/// Prints the compute floor's section; returns each N's.
fn compute_floor(args: &BenchArgs) -> Vec<(u32, ComputeFloor)> {
    let threads = cores();
    println!(
        "swarm bench --in-process: compute floor, [P] in one process with no IPC, \
         {} ticks per run, {} runs per N; detections as the radar computes them \
         (a grid swept on {threads} threads from N = {}); parts are medians per tick",
        args.ticks,
        args.repeats,
        radar_emulator::sweep::PARALLEL_FROM
    );
    println!(
        "| N | median tick µs | p99 tick µs | radar µs | controllers µs | world µs | detections per robot |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    let mut floors = Vec::new();
    for &robots in &args.robots {
        let f = compute::measure(robots, args.ticks, args.repeats, threads);
        println!(
            "| {robots} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} | {:.1} |",
            f.median_us, f.p99_us, f.radar_us, f.controllers_us, f.world_us, f.detections_per_robot
        );
        floors.push((robots, f));
    }
    floors
}

/// The lockstep table, each N's median tick also against the floors.
fn lockstep(
    args: &BenchArgs,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
    hop_us: f64,
    compute: &[(u32, ComputeFloor)],
) -> Result<(), CliError> {
    println!(
        "swarm bench: lockstep, [P], {} ticks per run, {} runs per N, {} cores",
        args.ticks,
        args.repeats,
        cores()
    );
    println!(
        "| N | median tick µs | p90 tick µs | × IPC floor | × compute floor | median start-up ms | robot VmRSS MiB | robot PSS MiB | recording µs/tick |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for &robots in &args.robots {
        let ticks_us = Arc::new(Mutex::new(Vec::new()));
        let mut startup_ms = Vec::new();
        let peak = Arc::new(Mutex::new((0, 0)));
        for repeat in 0..args.repeats {
            let tag = format!("b{robots}r{repeat}");
            let mut options = RunOptions::new(executable.to_path_buf());
            options.domain_tag = Some(tag.clone());
            options.cpus = args.cpus.clone();
            let stop = Arc::new(AtomicBool::new(false));
            let watcher = {
                let (tag, stop, peak) = (tag.clone(), Arc::clone(&stop), Arc::clone(&peak));
                std::thread::spawn(move || watch_robot_memory(tag, stop, peak))
            };
            let scenario = bench_scenario(robots, args.ticks, u64::from(repeat) + 1);
            let times = TickTimes {
                last_ns: None,
                intervals_us: Arc::clone(&ticks_us),
            };
            let mut sinks: Vec<Box<dyn TickSink>> = vec![Box::new(times)];
            let result = run(&scenario, &options, interrupted, &mut sinks);
            stop.store(true, Ordering::Relaxed);
            let _ = watcher.join();
            startup_ms.push(result?.summary.startup_s * 1e3);
        }
        let record_ticks = args.record_ticks.min(args.ticks);
        let record_us = match record_ticks {
            0 => "–".to_string(),
            ticks => format!(
                "{:.0}",
                recording_cost(robots, ticks, executable, interrupted)?
            ),
        };
        let mut ticks_us = ticks_us.lock().unwrap();
        let p90 = quantile(&mut ticks_us, 0.9);
        let tick = median(&mut ticks_us);
        let compute_us = compute
            .iter()
            .find(|(n, _)| *n == robots)
            .map_or(f64::NAN, |(_, f)| f.median_us);
        let (rss, pss) = *peak.lock().unwrap();
        println!(
            "| {robots} | {tick:.0} | {p90:.0} | {:.1} | {:.1} | {:.0} | {:.1} | {:.1} | {record_us} |",
            tick / hop_us,
            tick / compute_us,
            median(&mut startup_ms),
            rss as f64 / 1024.0,
            pss as f64 / 1024.0,
        );
    }
    Ok(())
}

/// A recording's cost per tick: the recorder's own time, in a run of
/// `ticks` ticks (it works in the orchestrator, beside the tick's path).
fn recording_cost(
    robots: u32,
    ticks: u32,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<f64, CliError> {
    let dir = std::env::temp_dir().join(format!("swarm-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Output(ResultsError::write(&dir, e)))?;
    let file = dir.join(format!("n{robots}.mcap"));
    let scenario = bench_scenario(robots, ticks, 1);
    let spent = Arc::new(Mutex::new((Duration::ZERO, 0)));
    let recorder = crate::recorder::recorder_for(&file, &scenario).map_err(CliError::Output)?;
    let mut sinks: Vec<Box<dyn TickSink>> = vec![Box::new(Timed {
        inner: recorder,
        spent: Arc::clone(&spent),
    })];
    let mut options = RunOptions::new(executable.to_path_buf());
    options.domain_tag = Some(format!("b{robots}rec"));
    let result = run(&scenario, &options, interrupted, &mut sinks).map_err(CliError::from);
    let finished = result.and_then(|outcome| {
        for sink in sinks {
            sink.finish(&outcome.summary).map_err(CliError::Output)?;
        }
        Ok(())
    });
    let _ = std::fs::remove_dir_all(&dir);
    finished?;
    let (time, ticks) = *spent.lock().unwrap();
    Ok(time.as_secs_f64() * 1e6 / ticks.max(1) as f64)
}

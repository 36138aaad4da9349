//! `swarm bench`: what a lockstep tick costs, how long a run takes to
//! start, how much memory one robot process holds, and what a recording
//! costs per tick. Figures, not assertions: BENCHMARKS.md records them with
//! the machine they came from.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use clap::Args;
use swarm_engine::scenario::Scenario;
use swarm_engine::signals::interrupt_flag;
use swarm_engine::{RunOptions, run};
use swarm_results::{ResultsError, Summary, Tick, TickSink};

use crate::error::CliError;
use stats::{median, quantile};

mod realtime;
pub mod stats;

#[derive(Debug, Clone, Args)]
pub struct BenchArgs {
    /// Robot counts to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_values_t = [5u32, 10, 20, 100])]
    pub robots: Vec<u32>,
    /// Lockstep ticks per run.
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
}

/// Ticks of the run that times a recording (a recording of a dense N = 100
/// run is large, and 200 ticks time it well).
const RECORDED_TICKS: u32 = 200;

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

pub fn main(args: &BenchArgs) -> Result<(), CliError> {
    let executable = std::env::current_exe().map_err(CliError::Executable)?;
    let interrupted = interrupt_flag();
    if let Some(rates) = &args.realtime {
        return realtime::realtime(args, rates, &executable, &interrupted);
    }
    println!(
        "swarm bench: lockstep, [P], {} ticks per run, {} runs per N, {} cores",
        args.ticks,
        args.repeats,
        std::thread::available_parallelism().map_or(0, |n| n.get())
    );
    println!(
        "| N | median tick µs | p90 tick µs | median start-up ms | robot VmRSS MiB | robot PSS MiB | recording µs/tick |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|");
    for &robots in &args.robots {
        let ticks_us = Arc::new(Mutex::new(Vec::new()));
        let mut startup_ms = Vec::new();
        let peak = Arc::new(Mutex::new((0, 0)));
        for repeat in 0..args.repeats {
            let tag = format!("b{robots}r{repeat}");
            let mut options = RunOptions::new(executable.clone());
            options.domain_tag = Some(tag.clone());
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
            let result = run(&scenario, &options, &interrupted, &mut sinks);
            stop.store(true, Ordering::Relaxed);
            let _ = watcher.join();
            startup_ms.push(result?.summary.startup_s * 1e3);
        }
        let record_us = recording_cost(robots, &executable, &interrupted)?;
        let mut ticks_us = ticks_us.lock().unwrap();
        let p90 = quantile(&mut ticks_us, 0.9);
        let (rss, pss) = *peak.lock().unwrap();
        println!(
            "| {robots} | {:.0} | {p90:.0} | {:.0} | {:.1} | {:.1} | {record_us:.0} |",
            median(&mut ticks_us),
            median(&mut startup_ms),
            rss as f64 / 1024.0,
            pss as f64 / 1024.0,
        );
    }
    Ok(())
}

/// A recording's cost per tick: the recorder's own time, in a run of
/// [`RECORDED_TICKS`] ticks (it works in the orchestrator, beside the
/// tick's path).
fn recording_cost(
    robots: u32,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<f64, CliError> {
    let dir = std::env::temp_dir().join(format!("swarm-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| CliError::Output(ResultsError::write(&dir, e)))?;
    let file = dir.join(format!("n{robots}.mcap"));
    let scenario = bench_scenario(robots, RECORDED_TICKS, 1);
    let spent = Arc::new(Mutex::new((Duration::ZERO, 0)));
    let recorder = crate::commands::recorder_for(&file, &scenario).map_err(CliError::Output)?;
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

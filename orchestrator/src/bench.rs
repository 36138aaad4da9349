//! `swarm bench`: what a lockstep tick costs, how long a run takes to
//! start, and how much memory one robot process holds. Figures, not
//! assertions: BENCHMARKS.md records them with the machine they came from.

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use clap::Args;

use crate::exit_codes;
use crate::run::{RunOptions, run};
use crate::scenario::Scenario;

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

pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    values.sort_by(f64::total_cmp);
    let mid = values.len() / 2;
    if values.len() % 2 == 1 {
        values[mid]
    } else {
        0.5 * (values[mid - 1] + values[mid])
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
        for p in crate::procs::in_domains(&tag) {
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

pub fn main(args: &BenchArgs) -> u8 {
    let executable = match std::env::current_exe() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("swarm bench: cannot find its own executable: {e}");
            return exit_codes::INTERNAL;
        }
    };
    let interrupted = crate::cli::interrupt_flag();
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
        let mut ticks_us = Vec::new();
        let mut startup_ms = Vec::new();
        let mut record_us = Vec::new();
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
            let result = run(&scenario, &options, &interrupted);
            stop.store(true, Ordering::Relaxed);
            let _ = watcher.join();
            let outcome = match result {
                Ok(o) => o,
                Err(e) => {
                    eprintln!("swarm bench: N = {robots}: {e}");
                    return e.exit_code();
                }
            };
            startup_ms.push(outcome.summary.startup_s * 1e3);
            // Recording is written from the frames after the run, so it
            // costs the run nothing while it ticks; this is its cost per tick.
            let file = std::env::temp_dir()
                .join(format!("swarm-bench-{}-{robots}.mcap", std::process::id()));
            let began = std::time::Instant::now();
            // The first 200 ticks are enough to time it (a recording of a
            // dense N = 100 run is large).
            let frames = &outcome.frames[..outcome.frames.len().min(201)];
            if crate::recording::write(&file, &scenario, &outcome.summary, frames).is_ok() {
                record_us.push(began.elapsed().as_secs_f64() * 1e6 / frames.len() as f64);
            }
            let _ = std::fs::remove_file(&file);
            ticks_us.extend(
                outcome
                    .frames
                    .windows(2)
                    .map(|w| (w[1].published_ns.saturating_sub(w[0].published_ns)) as f64 / 1e3),
            );
        }
        let p90 = {
            let mut t = ticks_us.clone();
            t.sort_by(f64::total_cmp);
            t.get(t.len() * 9 / 10).copied().unwrap_or(f64::NAN)
        };
        let (rss, pss) = *peak.lock().unwrap();
        println!(
            "| {robots} | {:.0} | {p90:.0} | {:.0} | {:.1} | {:.1} | {:.0} |",
            median(&mut ticks_us),
            median(&mut startup_ms),
            rss as f64 / 1024.0,
            pss as f64 / 1024.0,
            median(&mut record_us),
        );
    }
    exit_codes::OK
}

#[cfg(test)]
mod tests {
    use super::median;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&mut []).is_nan());
    }
}

//! `swarm bench --realtime`: realtime runs at given rates, the world's
//! jitter, the deadline misses, the achieved time scale and the CPU used.

use std::sync::atomic::AtomicBool;
use std::time::Instant;

use swarm_engine::{RunOptions, run};

use super::stats::median;
use super::{BenchArgs, bench_scenario};
use crate::error::CliError;

/// CPU seconds used so far by this process and its reaped children.
fn cpu_seconds() -> f64 {
    let seconds = |who| {
        // SAFETY: getrusage fills the zeroed struct it is given.
        let u = unsafe {
            let mut u: libc::rusage = std::mem::zeroed();
            libc::getrusage(who, &mut u);
            u
        };
        let t = |tv: libc::timeval| tv.tv_sec as f64 + tv.tv_usec as f64 / 1e6;
        t(u.ru_utime) + t(u.ru_stime)
    };
    seconds(libc::RUSAGE_SELF) + seconds(libc::RUSAGE_CHILDREN)
}

/// What one realtime run of the benchmark measured.
struct RealtimeFigures {
    jitter: swarm_results::Quantiles,
    overruns: u64,
    misses_per_10k: f64,
    achieved_scale_ratio: f64,
    cpu_cores: f64,
    lost_wakeups: u64,
    fifo: bool,
}

/// One realtime run of `ticks` ticks at `rate` ticks per wall second.
fn realtime_run(
    robots: u32,
    rate: f64,
    ticks: u32,
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<RealtimeFigures, CliError> {
    let mut scenario = bench_scenario(robots, ticks, 1);
    scenario.clock.mode = swarm_engine::scenario::ClockMode::Realtime;
    scenario.clock.time_scale = rate * scenario.dt_s;
    let mut options = RunOptions::new(executable.to_path_buf());
    options.domain_tag = Some(format!("rt{robots}"));
    let cpu_before = cpu_seconds();
    let began = Instant::now();
    let outcome = run(&scenario, &options, interrupted, &mut [])?;
    let wall = began.elapsed().as_secs_f64();
    let timing = outcome.summary.timing.unwrap_or_default();
    Ok(RealtimeFigures {
        jitter: timing.tick_start_late_us.unwrap_or_default(),
        overruns: timing.overruns,
        misses_per_10k: timing.missed as f64 * 1e4 / (f64::from(robots) * f64::from(ticks)),
        achieved_scale_ratio: timing.achieved_time_scale.unwrap_or(f64::NAN)
            / scenario.clock.time_scale,
        cpu_cores: (cpu_seconds() - cpu_before) / wall,
        lost_wakeups: timing.lost_wakeups,
        fifo: timing.realtime_priority,
    })
}

/// `swarm bench --realtime`: for each rate and N, `repeats` runs of
/// `seconds` of wall time; every column is the median over the runs, and
/// the misses of each run are listed too (they come in bursts).
pub fn realtime(
    args: &BenchArgs,
    rates: &[f64],
    executable: &std::path::Path,
    interrupted: &AtomicBool,
) -> Result<(), CliError> {
    let cores = std::thread::available_parallelism().map_or(0, |n| n.get());
    println!(
        "swarm bench --realtime: [P], no injected delay, {} s of wall time per run, \
         medians of {} runs, {cores} cores",
        args.seconds, args.repeats
    );
    println!(
        "| N | ticks/s | ticks | jitter p50 µs | p99 µs | max µs | overruns | misses per 10k robot-ticks | each run | achieved time scale | CPU (cores) | lost wake-ups | SCHED_FIFO |"
    );
    println!("|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|:---:|");
    for &robots in &args.robots {
        for &rate in rates {
            let ticks = (rate * args.seconds).round().max(10.0) as u32;
            let mut runs = Vec::new();
            for _ in 0..args.repeats.max(1) {
                runs.push(realtime_run(robots, rate, ticks, executable, interrupted)?);
            }
            let med = |f: &dyn Fn(&RealtimeFigures) -> f64| {
                median(&mut runs.iter().map(f).collect::<Vec<_>>())
            };
            let each: Vec<String> = runs
                .iter()
                .map(|r| format!("{:.1}", r.misses_per_10k))
                .collect();
            println!(
                "| {robots} | {rate} | {ticks} | {:.0} | {:.0} | {:.0} | {:.0} | {:.1} | {} | {:.3} | {:.2} | {:.0} | {} |",
                med(&|r| r.jitter.p50 as f64),
                med(&|r| r.jitter.p99 as f64),
                med(&|r| r.jitter.max as f64),
                med(&|r| r.overruns as f64),
                med(&|r| r.misses_per_10k),
                each.join(" "),
                med(&|r| r.achieved_scale_ratio),
                med(&|r| r.cpu_cores),
                med(&|r| r.lost_wakeups as f64),
                if runs.iter().all(|r| r.fifo) {
                    "yes"
                } else {
                    "no"
                },
            );
        }
    }
    Ok(())
}

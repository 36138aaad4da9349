//! Whether a small lockstep run goes faster on one core: decided by
//! measuring this machine, not by a rule tuned on another. A cross-core
//! wake-up cost 45 µs on one VM (pinned was 2x faster) and 8-9 µs on the
//! next (pinned was 1.4-1.6x slower), so the first run that needs the
//! answer times a short run of 20 robots pinned and spread, alternately,
//! and keeps the answer for the machine's boot in the user's own folder.

use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicBool;

use serde::{Deserialize, Serialize};
use swarm_engine::scenario::{ControllerKind, Scenario};
use swarm_engine::{RunOptions, run};

/// The robots and ticks of the calibration run.
const ROBOTS: u32 = 20;
const TICKS: f64 = 150.0;
/// Each placement's runs; the medians are compared.
const ROUNDS: usize = 3;

/// What the calibration found.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Calibration {
    pub pinned_tick_us: f64,
    pub spread_tick_us: f64,
}

impl Calibration {
    /// Pin when one core measured faster.
    pub fn pin(&self) -> bool {
        self.pinned_tick_us < self.spread_tick_us
    }
}

/// This boot's answer: read back, or measured now (about a second) and
/// kept. `None` when it cannot be measured (one core only, a failed run):
/// then nothing is pinned.
pub fn calibration(executable: &Path) -> Option<Calibration> {
    let cache = cache_file()?;
    if let Some(known) = std::fs::read_to_string(&cache)
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok())
    {
        return Some(known);
    }
    let found = measure(executable)?;
    // Best effort: a cache that cannot be written is measured again. The
    // folder is made again: the last run in it removed it.
    let folder = cache.parent().expect("a file in a folder");
    if let (Ok(text), Ok(())) = (
        serde_json::to_string(&found),
        swarm_protocol::domain::ensure_private_dir(folder),
    ) {
        let temporary = cache.with_extension(format!("{}.tmp", std::process::id()));
        if std::fs::write(&temporary, text).is_ok() {
            let _ = std::fs::rename(&temporary, &cache);
        }
    }
    Some(found)
}

/// `/dev/shm/swarm-UID/placement-BOOT.json`: the user's own folder (made
/// 0700 and checked by the domain's code), one file per boot.
fn cache_file() -> Option<PathBuf> {
    let boot = std::fs::read_to_string("/proc/sys/kernel/random/boot_id").ok()?;
    let dir = swarm_protocol::domain::roots_dir(None);
    Some(dir.join(format!("placement-{}.json", boot.trim())))
}

fn measure(executable: &Path) -> Option<Calibration> {
    // SAFETY: a plain query of the calling thread's CPU.
    let cpu = usize::try_from(unsafe { libc::sched_getcpu() }).ok()?;
    if std::thread::available_parallelism().map_or(1, usize::from) < 2 {
        return None;
    }
    let scenario = Scenario {
        robots: ROBOTS,
        max_time_s: TICKS,
        controller: swarm_engine::scenario::Controller {
            kind: ControllerKind::Static,
            ..Default::default()
        },
        ..Scenario::default()
    };
    let tick_us = |cpus: Vec<usize>| -> Option<f64> {
        let mut options = RunOptions::new(executable.to_path_buf());
        options.cpus = cpus;
        options.domain_tag = Some("placement".into());
        let outcome = run(&scenario, &options, &AtomicBool::new(false), &mut []).ok()?;
        let s = outcome.summary;
        Some(s.wall_s / s.ticks.max(1) as f64 * 1e6)
    };
    let (mut pinned, mut spread) = (Vec::new(), Vec::new());
    for _ in 0..ROUNDS {
        pinned.push(tick_us(vec![cpu])?);
        spread.push(tick_us(Vec::new())?);
    }
    Some(Calibration {
        pinned_tick_us: crate::bench::stats::median(&mut pinned),
        spread_tick_us: crate::bench::stats::median(&mut spread),
    })
}

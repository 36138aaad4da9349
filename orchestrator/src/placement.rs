//! Whether a small lockstep run goes faster on one core: decided by
//! measuring this machine, not by a rule tuned on another. A cross-core
//! wake-up cost 45 µs on one VM (pinned was 2x faster) and 8-9 µs on the
//! next (pinned was 1.4-1.6x slower), so the first run that needs the
//! answer times a short run of 20 robots pinned and spread, alternately,
//! and keeps the answer for the machine's boot in the user's cache folder
//! (not in /dev/shm, which holds nothing once the user's runs have ended).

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
    let cache = cache_file();
    if let Some(known) = cache.as_deref().and_then(read_own) {
        return Some(known);
    }
    let found = measure(executable)?;
    if let Some(cache) = cache {
        keep(&cache, &found);
    }
    Some(found)
}

/// `$XDG_CACHE_HOME/swarm/placement-BOOT.json` (or `~/.cache/swarm/…`), one
/// file per boot; `None` without a home or a boot id (then every run
/// measures).
fn cache_file() -> Option<PathBuf> {
    let boot = std::fs::read_to_string("/proc/sys/kernel/random/boot_id").ok()?;
    let base = std::env::var_os("XDG_CACHE_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".cache")))?;
    Some(
        base.join("swarm")
            .join(format!("placement-{}.json", boot.trim())),
    )
}

/// A cached answer, trusted only in the user's own private folder (another
/// user's `HOME`, as under `sudo` or `setpriv`, is not).
fn read_own(cache: &Path) -> Option<Calibration> {
    use std::os::unix::fs::MetadataExt;
    let uid = rustix::process::geteuid().as_raw();
    let folder = std::fs::symlink_metadata(cache.parent()?).ok()?;
    let file = std::fs::symlink_metadata(cache).ok()?;
    let own = |m: &std::fs::Metadata| m.uid() == uid && m.mode() & 0o022 == 0;
    if !(own(&folder) && folder.is_dir() && own(&file) && file.is_file()) {
        return None;
    }
    serde_json::from_str(&std::fs::read_to_string(cache).ok()?).ok()
}

/// Best effort: a cache that cannot be written is measured again. Other
/// boots' answers are removed.
fn keep(cache: &Path, found: &Calibration) {
    let folder = cache.parent().expect("a file in a folder");
    let made = folder
        .parent()
        .is_some_and(|base| std::fs::create_dir_all(base).is_ok())
        && swarm_protocol::domain::ensure_private_dir(folder).is_ok();
    let Ok(text) = serde_json::to_string(found) else {
        return;
    };
    if !made {
        return;
    }
    let this_boot = cache.file_stem().unwrap_or_default().to_string_lossy();
    if let Ok(entries) = std::fs::read_dir(folder) {
        for entry in entries.flatten() {
            let name = entry.file_name();
            let name = name.to_string_lossy();
            if name.starts_with("placement-") && !name.starts_with(&*this_boot) {
                let _ = std::fs::remove_file(entry.path());
            }
        }
    }
    let temporary = cache.with_extension(format!("{}.tmp", std::process::id()));
    if std::fs::write(&temporary, text).is_ok() {
        let _ = std::fs::rename(&temporary, cache);
    }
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
        // Its own tag: two first runs after a boot may calibrate at once.
        options.domain_tag = Some(format!("cal{}", std::process::id()));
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

#[cfg(test)]
mod tests {
    use super::*;
    use std::os::unix::fs::PermissionsExt;

    #[test]
    fn an_answer_is_kept_read_back_and_trusted_only_when_private() {
        let base = tempfile::tempdir().unwrap();
        let folder = base.path().join("swarm");
        let cache = folder.join("placement-thisboot.json");
        std::fs::create_dir_all(&folder).unwrap();
        std::fs::write(folder.join("placement-lastboot.json"), "{}").unwrap();
        let found = Calibration {
            pinned_tick_us: 2.0,
            spread_tick_us: 1.0,
        };
        keep(&cache, &found);
        assert_eq!(read_own(&cache), Some(found));
        assert!(!folder.join("placement-lastboot.json").exists());
        let mode = std::fs::metadata(&folder).unwrap().permissions().mode();
        assert_eq!(mode & 0o777, 0o700);

        std::fs::set_permissions(&cache, std::fs::Permissions::from_mode(0o666)).unwrap();
        assert_eq!(read_own(&cache), None, "a file others may write");
    }
}

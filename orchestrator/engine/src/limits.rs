//! The machine's limits a run of N robot processes meets, checked before
//! anything starts: each is raised as far as this process may, and a run
//! that would still not fit is refused naming the limit and how to lift it
//! (a radar that runs out of descriptors at robot 1,346 says much less).

use std::path::Path;

use rustix::process::{Resource, Rlimit, getrlimit, setrlimit};

/// Descriptors a process of the run holds per robot at most: the radar,
/// with a publisher, a subscriber and a notifier per robot (15 measured at
/// N = 1,000; the orchestrator 8, a robot a constant 32).
pub const DESCRIPTORS_PER_ROBOT: u64 = 16;
/// Memory maps of the radar per robot (9 measured at N = 1,000).
pub const MAPS_PER_ROBOT: u64 = 10;
/// What a radio adds per robot to the radar's descriptors and maps: a
/// subscriber to the robot's messages and a publisher of its inbox (11
/// descriptors and 11 maps measured at N = 500).
pub const RADIO_DESCRIPTORS_PER_ROBOT: u64 = 12;
pub const RADIO_MAPS_PER_ROBOT: u64 = 12;
/// The radar's memory per ordered pair of robots (its samples for the
/// worst case of every robot detecting every other).
const RADAR_BYTES_PER_PAIR: u64 = 600;
/// What a process needs besides its robots' share.
const BASE: u64 = 512;

/// A limit a run of `robots` robots would exceed.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{robots} robots need about {need} {what}, more than this machine allows ({have}); {how}")]
pub struct LimitError {
    pub robots: u32,
    pub what: &'static str,
    pub need: u64,
    pub have: u64,
    pub how: String,
}

/// Checks (and raises where it can) every limit a run of `robots` meets,
/// with a radio when `radio`. Children inherit the raised resource limits.
pub fn prepare(robots: u32, radio: bool) -> Result<(), LimitError> {
    let n = u64::from(robots);
    let radio = u64::from(radio);
    let fail = |what, need, have, how: String| LimitError {
        robots,
        what,
        need,
        have,
        how,
    };
    let descriptors = n * (DESCRIPTORS_PER_ROBOT + radio * RADIO_DESCRIPTORS_PER_ROBOT) + BASE;
    let have = raise(Resource::Nofile, descriptors);
    if have < descriptors {
        return Err(fail(
            "open file descriptors per process",
            descriptors,
            have,
            format!(
                "raise the hard limit, e.g. `ulimit -Hn {descriptors}` as root, \
                 LimitNOFILE={descriptors} for a systemd service, or nofile in /etc/security/limits.conf"
            ),
        ));
    }
    let processes = n + 2 + running_processes();
    let have = raise(Resource::Nproc, processes);
    if have < processes {
        return Err(fail(
            "processes for this user (with those already running)",
            processes,
            have,
            format!(
                "raise it, e.g. `ulimit -u {processes}`, or nproc in /etc/security/limits.conf"
            ),
        ));
    }
    if let Some(pid_max) = read_number("/proc/sys/kernel/pid_max")
        && pid_max < processes + 64
    {
        return Err(fail(
            "process ids (with those already in use)",
            processes + 64,
            pid_max,
            format!("raise it: `sysctl -w kernel.pid_max={}`", processes + 64),
        ));
    }
    // The radar's detection samples are sized for N − 1 detections, a few
    // per robot (560 MB measured at N = 1,000), and a robot holds 2 MiB.
    let memory_mib = ((n * n * RADAR_BYTES_PER_PAIR) >> 20) + 2 * n;
    if let Some(available) = available_memory_mib()
        && available < memory_mib
    {
        return Err(fail(
            "MiB of memory",
            memory_mib,
            available,
            "run fewer robots, or on a machine with more memory".into(),
        ));
    }
    let maps = n * (MAPS_PER_ROBOT + radio * RADIO_MAPS_PER_ROBOT) + BASE;
    if let Some(max) = read_number("/proc/sys/vm/max_map_count")
        && max < maps
    {
        return Err(fail(
            "memory maps in the radar emulator",
            maps,
            max,
            format!("raise it: `sysctl -w vm.max_map_count={maps}`"),
        ));
    }
    Ok(())
}

/// The shared memory of a run of `robots`, in bytes, as the sizes of its
/// files: every segment can be touched in full (a converged swarm of N
/// fills every detection sample with N − 1 detections), and tmpfs gives a
/// page only when it is touched, so a file system too small for this
/// kills a process with SIGBUS mid-run. Measured as the files' sizes of
/// real runs (iceoryx2 0.10; swarm-protocol 5): 4.68 MB at N = 20, 23.7
/// MB at 100, 39.1 MB at 300, within 0.1 % of 1.0 MB + 173 kB·N + 540 B·N²;
/// the root folder adds 4.5 kB a robot. Protocol 6 (the agents' values
/// service, velocities in the frame) measured 2.02 MB at N = 4, 11.0 MB at
/// 40 and 29.2 MB at 100, root included: 50 kB more a robot. A tenth more
/// for safety.
pub fn shared_memory_bytes(robots: u32) -> u64 {
    let n = u64::from(robots);
    let files = 1_000_000 + 223_000 * n + 540 * n * n;
    let root = 100_000 + 4_500 * n;
    (files + root) * 11 / 10
}

/// Set to `0` to skip the shared-memory check (a run that will not touch
/// all of its segments, on a file system too small for the worst case).
pub const SHM_CHECK_ENV: &str = "SWARM_SHM_CHECK";

/// The shared-memory file system cannot hold the run.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub struct SharedMemoryError {
    pub robots: u32,
    pub dir: std::path::PathBuf,
    pub size: u64,
    pub free: u64,
    pub need: u64,
}

impl std::fmt::Display for SharedMemoryError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let mib = |bytes: u64| format!("{:.1} MiB", bytes as f64 / f64::from(1 << 20));
        // What the file system's size should be: this run on top of what
        // is used now, and a quarter to spare.
        let enough = (self.size - self.free + self.need).div_ceil(1 << 20) * 5 / 4;
        write!(
            f,
            "{} robots need about {} of shared memory, and {} (a file system of {}) has {} free; \
             give it more, e.g. `docker run --shm-size={enough}m` for a container, or \
             `mount -o remount,size={enough}m {}` as root (or set {SHM_CHECK_ENV}=0 to try anyway)",
            self.robots,
            mib(self.need),
            self.dir.display(),
            mib(self.size),
            mib(self.free),
            self.dir.display(),
        )
    }
}

/// A shared-memory file system that is full: what a run that failed
/// there is told.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error(
    "{} is full ({} of its {} free{}): a process of the run could not get a page of shared memory. \
     Give it more, e.g. `docker run --shm-size=...` for a container, or `mount -o remount,size=... {}` as root",
    dir.display(), kib(*free), kib(*size), if *sigbus { ", and a process died of SIGBUS" } else { "" }, dir.display()
)]
pub struct SharedMemoryFull {
    pub dir: std::path::PathBuf,
    pub size: u64,
    pub free: u64,
    pub sigbus: bool,
}

fn kib(bytes: u64) -> String {
    format!("{} KiB", bytes / 1024)
}

/// Below this much free space a shared-memory file system is full: a
/// node alone takes a few pages, a service many more.
const FULL_BELOW: u64 = 256 * 1024;

/// `dir`'s file system as full, if it is (or a process died of SIGBUS,
/// which means it was while the run needed it).
pub fn shared_memory_full(dir: &Path, sigbus: bool) -> Option<SharedMemoryFull> {
    let stat = rustix::fs::statvfs(dir).ok()?;
    let size = stat.f_blocks * stat.f_frsize;
    let free = stat.f_bavail * stat.f_frsize;
    (sigbus || free < FULL_BELOW).then(|| SharedMemoryFull {
        dir: dir.to_path_buf(),
        size,
        free,
        sigbus,
    })
}

/// Refuses a run of `robots` whose shared memory would not fit in `dir`'s
/// file system (/dev/shm), unless [`SHM_CHECK_ENV`] is `0`.
pub fn check_shared_memory(robots: u32, dir: &Path) -> Result<(), SharedMemoryError> {
    if std::env::var(SHM_CHECK_ENV).is_ok_and(|v| v == "0") {
        return Ok(());
    }
    let Ok(stat) = rustix::fs::statvfs(dir) else {
        return Ok(());
    };
    let size = stat.f_blocks * stat.f_frsize;
    let free = stat.f_bavail * stat.f_frsize;
    let need = shared_memory_bytes(robots);
    if free < need {
        return Err(SharedMemoryError {
            robots,
            dir: dir.to_path_buf(),
            size,
            free,
            need,
        });
    }
    Ok(())
}

/// Lifts `resource`'s soft limit to `need` (and its hard limit too, which
/// only a privileged process may); returns the soft limit it now has.
fn raise(resource: Resource, need: u64) -> u64 {
    let limit = getrlimit(resource);
    let soft = limit.current.unwrap_or(u64::MAX);
    if soft >= need {
        return soft;
    }
    let hard = limit.maximum.unwrap_or(u64::MAX);
    let wanted = Rlimit {
        current: Some(need),
        maximum: Some(hard.max(need)),
    };
    if setrlimit(resource, wanted).is_err() {
        // Unprivileged: as far as the hard limit goes.
        let _ = setrlimit(
            resource,
            Rlimit {
                current: Some(hard.min(need)),
                maximum: limit.maximum,
            },
        );
    }
    getrlimit(resource).current.unwrap_or(u64::MAX)
}

fn running_processes() -> u64 {
    std::fs::read_dir("/proc").map_or(0, |d| {
        d.filter_map(Result::ok)
            .filter(|e| {
                e.file_name()
                    .to_string_lossy()
                    .bytes()
                    .all(|b| b.is_ascii_digit())
            })
            .count() as u64
    })
}

fn available_memory_mib() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let kb: u64 = info
        .lines()
        .find(|l| l.starts_with("MemAvailable:"))?
        .split_whitespace()
        .nth(1)?
        .parse()
        .ok()?;
    Some(kb >> 10)
}

fn read_number(path: impl AsRef<Path>) -> Option<u64> {
    std::fs::read_to_string(path).ok()?.trim().parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_run_fits_and_a_huge_one_is_refused_naming_the_limit() {
        assert_eq!(prepare(20, true), Ok(()));
        // More descriptors than any kernel allows a process (nr_open is
        // at most 2^30), so no privilege can raise the limit this far.
        let e = prepare(u32::MAX / 16, false).unwrap_err();
        let text = e.to_string();
        assert!(text.contains("open file descriptors"), "{text}");
        assert!(text.contains("ulimit -Hn"), "{text}");
    }
}

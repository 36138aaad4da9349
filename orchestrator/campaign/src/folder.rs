//! A campaign's folder: created fresh or resumed, locked while a campaign
//! runs in it, its records read back (a torn last line cut off), and what
//! a dead campaign left (processes, domains) found by its domain tag.

use std::path::{Path, PathBuf};

use swarm_results::RunRecord;

use crate::config::Campaign;

/// The folder a campaign writes into when `--out` is not given.
pub fn default_dir(name: &str) -> PathBuf {
    let secs = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map_or(0, |d| d.as_secs());
    PathBuf::from("results").join(format!("{name}-{}", utc_stamp(secs)))
}

/// `YYYYmmdd-HHMMSS` in UTC, from seconds since the epoch.
pub fn utc_stamp(secs: u64) -> String {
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
pub fn campaign_tag(resolved: &str, dir: &Path) -> String {
    let dir = std::fs::canonicalize(dir).unwrap_or_else(|_| dir.to_path_buf());
    // FNV-1a: stable across builds, unlike std's hasher.
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in resolved.bytes().chain(dir.to_string_lossy().bytes()) {
        h ^= u64::from(b);
        h = h.wrapping_mul(0x0100_0000_01b3);
    }
    format!("c{:08x}", h as u32)
}

/// The name of a campaign folder's lock file.
pub const LOCK_FILE: &str = ".lock";

/// A campaign folder, locked for as long as this value lives. The lock is
/// an `flock` on `DIR/.lock`, which the kernel releases when its holder
/// ends however it ends, so a resume after a SIGKILL finds it free. The
/// file holds the holder's pid, to name it; it stays when the campaign
/// ends (removing it would let a process that opened it before the removal
/// lock a file nobody else sees).
#[derive(Debug)]
pub struct FolderLock {
    _file: std::fs::File,
}

/// Why a folder could not be locked.
#[derive(Debug)]
pub enum LockError {
    /// Another campaign holds it (its pid, as its lock file says).
    Held {
        holder: String,
    },
    Io(std::io::Error),
}

/// Locks `dir` (which must exist) for this campaign, or says who holds it.
pub fn lock(dir: &Path) -> Result<FolderLock, LockError> {
    use rustix::fs::{FlockOperation, flock};
    use std::io::{Read, Seek, Write};
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(dir.join(LOCK_FILE))
        .map_err(LockError::Io)?;
    if let Err(e) = flock(&file, FlockOperation::NonBlockingLockExclusive) {
        if e == rustix::io::Errno::WOULDBLOCK {
            // The holder writes its pid right after it takes the lock.
            let mut holder = String::new();
            for _ in 0..100 {
                holder.clear();
                let _ = file
                    .rewind()
                    .and_then(|()| file.read_to_string(&mut holder));
                if !holder.trim().is_empty() {
                    break;
                }
                std::thread::sleep(std::time::Duration::from_millis(10));
            }
            let holder = holder.trim().to_owned();
            return Err(LockError::Held {
                holder: if holder.is_empty() {
                    "a process that has not written its pid yet".into()
                } else {
                    format!("pid {holder}")
                },
            });
        }
        return Err(LockError::Io(e.into()));
    }
    let pid = std::process::id().to_string();
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| file.write_all(pid.as_bytes()))
        .and_then(|()| file.sync_data())
        .map_err(LockError::Io)?;
    Ok(FolderLock { _file: file })
}

/// Kills any process of the dead campaign's domains and removes the
/// domains' files (the parent-death signal normally killed the processes
/// already).
pub fn clean_up_dead_campaign(tag: &str) {
    use swarm_protocol::domain::{PREFIX_STEM, has_tag, shm_entries_with_prefix};
    for p in swarm_engine::procs::in_domains(tag) {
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
    let roots = swarm_protocol::domain::roots_dir(None);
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
pub fn read_records(path: &Path, campaign: &Campaign) -> Result<Vec<RunRecord>, String> {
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_folder_is_locked_once_and_free_again_when_its_holder_is_gone() {
        let dir = tempfile::tempdir().unwrap();
        let held = lock(dir.path()).unwrap();
        match lock(dir.path()) {
            Err(LockError::Held { holder }) => {
                assert_eq!(holder, format!("pid {}", std::process::id()))
            }
            other => panic!("locked twice: {other:?}"),
        }
        drop(held);
        assert!(lock(dir.path()).is_ok());
    }

    #[test]
    fn utc_stamps() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-13 19:32:59 UTC
        assert_eq!(utc_stamp(1_797_190_379), "20261213-193259");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }
}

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

/// Refuses to resume a campaign whose orchestrator is still alive.
pub fn check_not_running(dir: &Path) -> Result<(), String> {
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
    fn utc_stamps() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-13 19:32:59 UTC
        assert_eq!(utc_stamp(1_797_190_379), "20261213-193259");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }
}

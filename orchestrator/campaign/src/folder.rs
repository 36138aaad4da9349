//! A campaign's folder: where it is, its domain tag (by which a resume
//! finds what a dead campaign left: `swarm_engine::domains`), locked while
//! a campaign runs in it, and its records read back (a torn last line cut
//! off).

use std::path::{Path, PathBuf};

use swarm_results::{ResultsError, RunRecord};

use crate::config::Campaign;
use swarm_results::shown;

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

/// The folder of a campaign's recordings (`--record-cells`).
pub const RECORDINGS_DIR: &str = "recordings";
/// The folder of what a campaign's agents logged (`--keep-agent-values`).
pub const AGENT_VALUES_DIR: &str = "agent-values";

/// The folder of a run's files while a score command (`[task] score`)
/// reads them (`runs/cellC-runJ`): removed once it gave a score, kept
/// when it failed, to see why.
pub const SCORED_RUNS_DIR: &str = "runs";

/// A run's file in one of those folders: `cellC-runJ.EXT`.
pub fn run_file(cell: usize, run: u32, ext: &str) -> String {
    format!("cell{cell}-run{run}.{ext}")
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
    use std::io::{Seek, Write};
    let mut file = std::fs::OpenOptions::new()
        .read(true)
        .write(true)
        .create(true)
        .truncate(false)
        .open(dir.join(LOCK_FILE))
        .map_err(LockError::Io)?;
    if let Err(e) = flock(&file, FlockOperation::NonBlockingLockExclusive) {
        return Err(refused(&mut file, e));
    }
    let pid = std::process::id().to_string();
    file.set_len(0)
        .and_then(|()| file.rewind())
        .and_then(|()| file.write_all(pid.as_bytes()))
        .and_then(|()| file.sync_data())
        .map_err(LockError::Io)?;
    Ok(FolderLock { _file: file })
}

/// Why `flock` refused: the folder's holder, named by the pid it wrote.
fn refused(file: &mut std::fs::File, e: rustix::io::Errno) -> LockError {
    use std::io::{Read, Seek};
    if e != rustix::io::Errno::WOULDBLOCK {
        return LockError::Io(e.into());
    }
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
    LockError::Held {
        holder: if holder.is_empty() {
            "a process that has not written its pid yet, or a swarm campaign merge reading the folder"
                .into()
        } else {
            format!("pid {holder}")
        },
    }
}

/// Locks a campaign folder to read it, changing nothing in it: no campaign
/// can run or resume in it while the value lives. A folder without a lock
/// file has never had a campaign running in it (`None`).
pub fn lock_to_read(dir: &Path) -> Result<Option<FolderLock>, LockError> {
    use rustix::fs::{FlockOperation, flock};
    // flock needs no write access to the file.
    let mut file = match std::fs::File::open(dir.join(LOCK_FILE)) {
        Ok(file) => file,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(LockError::Io(e)),
    };
    if let Err(e) = flock(&file, FlockOperation::NonBlockingLockExclusive) {
        return Err(refused(&mut file, e));
    }
    Ok(Some(FolderLock { _file: file }))
}

/// runs.jsonl as it is on disk: its complete records, each with its line
/// as written (no newline), and whether a torn last line follows them.
/// Every complete line is a record, so the record at index i is line i + 1.
#[derive(Debug, Default)]
pub struct RecordsFile {
    pub records: Vec<(RunRecord, String)>,
    /// Bytes of the complete lines.
    pub good_len: usize,
    /// The file ends in a line the campaign died while writing.
    pub torn: bool,
}

/// Reads runs.jsonl without changing it (a missing file holds no record).
/// Every complete line must be a record of a run of `campaign`; only the
/// last line may be torn (cut anywhere, even inside a character).
pub fn parse_records(path: &Path, campaign: &Campaign) -> Result<RecordsFile, String> {
    let bytes = match std::fs::read(path) {
        Ok(bytes) => bytes,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(RecordsFile::default()),
        Err(e) => return Err(format!("cannot read {}: {e}", path.display())),
    };
    let mut file = RecordsFile::default();
    let lines: Vec<&[u8]> = bytes.split_inclusive(|b| *b == b'\n').collect();
    for (i, line) in lines.iter().enumerate() {
        let complete = line.ends_with(b"\n");
        let last = i + 1 == lines.len();
        let at = |why: String| format!("{} line {}: {why}", path.display(), i + 1);
        let line = &line[..line.len() - usize::from(complete)];
        let record = std::str::from_utf8(line)
            .map_err(|e| {
                format!(
                    "not UTF-8 text (a bad byte at column {}), so not a record",
                    e.valid_up_to() + 1
                )
            })
            .and_then(|text| {
                RunRecord::from_json_line(text)
                    .map(|r| (r, text))
                    .map_err(|e| shown::cut(&e))
            });
        match record {
            Ok((r, text)) if complete => {
                if r.cell_index >= campaign.cells.len() || r.run >= campaign.runs {
                    return Err(at(format!(
                        "cell {} run {} is not in this campaign",
                        r.cell_index, r.run
                    )));
                }
                file.good_len += line.len() + 1;
                file.records.push((r, text.to_owned()));
            }
            _ if last && !complete => file.torn = true,
            Err(why) => return Err(at(why)),
            Ok(_) => unreachable!("only the last line can lack its newline"),
        }
    }
    Ok(file)
}

/// Lines of runs.jsonl in the order a finished campaign keeps them: by
/// (cell, run), in table order, whatever order the runs finished in (a
/// stable sort, so that of two records of one run the later stays later).
/// `lines` are (cell index, run, line without its newline).
pub fn in_table_order(mut lines: Vec<(usize, u32, &str)>) -> String {
    lines.sort_by_key(|&(cell, run, _)| (cell, run));
    lines
        .into_iter()
        .flat_map(|(_, _, line)| [line, "\n"])
        .collect()
}

/// A finished campaign's runs.jsonl in table order (the lines as they
/// were written, only their order changes), or `None` if it is in that
/// order already.
pub fn table_order(path: &Path) -> Result<Option<String>, ResultsError> {
    #[derive(serde::Deserialize)]
    struct Key {
        cell_index: usize,
        run: u32,
    }
    let text = std::fs::read_to_string(path).map_err(|e| ResultsError::read(path, e))?;
    let mut lines = Vec::new();
    for (i, line) in text.lines().enumerate() {
        let key: Key = serde_json::from_str(line).map_err(|e| ResultsError::BadRow {
            path: path.to_owned(),
            row: i as u64 + 1,
            reason: shown::cut(&e.to_string()),
        })?;
        lines.push((key.cell_index, key.run, line));
    }
    let sorted = in_table_order(lines);
    Ok((sorted != text).then_some(sorted))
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
    fn a_folder_locked_to_read_changes_nothing_and_keeps_campaigns_out() {
        let dir = tempfile::tempdir().unwrap();
        // Never a campaign in it: nothing to lock, nothing created.
        assert!(lock_to_read(dir.path()).unwrap().is_none());
        assert!(!dir.path().join(LOCK_FILE).exists());
        drop(lock(dir.path()).unwrap());
        let before = std::fs::read(dir.path().join(LOCK_FILE)).unwrap();
        let reading = lock_to_read(dir.path()).unwrap().expect("a lock file");
        assert!(matches!(lock(dir.path()), Err(LockError::Held { .. })));
        drop(reading);
        assert_eq!(std::fs::read(dir.path().join(LOCK_FILE)).unwrap(), before);
        let running = lock(dir.path()).unwrap();
        match lock_to_read(dir.path()) {
            Err(LockError::Held { holder }) => {
                assert_eq!(holder, format!("pid {}", std::process::id()))
            }
            other => panic!("read while held: {other:?}"),
        }
        drop(running);
    }

    fn campaign() -> Campaign {
        crate::config::from_toml_str(
            "runs = 3\n[grid]\nrobots = [3, 4]\n",
            Path::new("t.toml"),
            None,
        )
        .unwrap()
    }

    fn line(cell: usize, run: u32) -> String {
        RunRecord {
            cell: serde_json::Map::new(),
            cell_index: cell,
            run,
            outcome: swarm_results::RunOutcome::Failed {
                seed: u64::from(run),
                reason: format!("run {run} of cell {cell}"),
                fault: None,
            },
        }
        .to_json_line()
    }

    #[test]
    fn records_are_read_without_change_and_a_torn_last_line_is_found() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        let campaign = campaign();
        assert!(parse_records(&path, &campaign).unwrap().records.is_empty());
        let whole = format!("{}\n{}\n", line(1, 2), line(0, 0));
        let text = format!("{whole}{}", &line(0, 1)[..20]);
        std::fs::write(&path, &text).unwrap();
        let file = parse_records(&path, &campaign).unwrap();
        assert!(file.torn);
        assert_eq!(file.good_len, whole.len());
        assert_eq!(file.records[0].1, line(1, 2), "the line as written");
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "unchanged");
        std::fs::write(&path, format!("{whole}{}\n", line(2, 0))).unwrap();
        let err = parse_records(&path, &campaign).unwrap_err();
        assert!(
            err.contains("line 3") && err.contains("cell 2 run 0"),
            "{err}"
        );
        // A torn line may end inside a character.
        let text = format!("{whole}{{\"reason\":\"caf\u{e9}");
        std::fs::write(&path, &text.as_bytes()[..text.len() - 1]).unwrap();
        assert!(parse_records(&path, &campaign).unwrap().torn);
    }

    #[test]
    fn a_line_that_is_not_text_or_not_a_record_is_named_by_file_and_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        let campaign = campaign();
        let mut bytes = format!("{}\n", line(0, 0)).into_bytes();
        bytes.extend_from_slice(b"{\"run\": \xff\xfe}\n");
        bytes.extend_from_slice(format!("{}\n", line(0, 1)).as_bytes());
        std::fs::write(&path, bytes).unwrap();
        let err = parse_records(&path, &campaign).unwrap_err();
        assert!(
            err.contains(&format!("{} line 2: not UTF-8", path.display())),
            "{err}"
        );
        // A bad value is echoed cut short.
        let huge = format!("{{\"run\":\"{}\"}}\n", "x".repeat(100_000));
        std::fs::write(&path, format!("{}\n{huge}{}\n", line(0, 0), line(0, 1))).unwrap();
        let err = parse_records(&path, &campaign).unwrap_err();
        assert!(
            err.contains("line 2: ") && err.len() < 1000,
            "{}",
            shown::cut(&err)
        );
    }

    #[test]
    fn a_finished_campaigns_records_are_put_in_table_order_as_written() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        let order = [(1, 0), (0, 2), (0, 0), (1, 2), (0, 1), (1, 1)];
        let text: String = order.iter().map(|&(c, r)| line(c, r) + "\n").collect();
        std::fs::write(&path, text).unwrap();
        let sorted: String = [(0, 0), (0, 1), (0, 2), (1, 0), (1, 1), (1, 2)]
            .iter()
            .map(|&(c, r)| line(c, r) + "\n")
            .collect();
        assert_eq!(table_order(&path).unwrap(), Some(sorted.clone()));
        // In order already: nothing to write.
        std::fs::write(&path, &sorted).unwrap();
        assert_eq!(table_order(&path).unwrap(), None);
        // Two records of one run keep their order.
        let lines = vec![(0, 1, "b"), (0, 0, "x"), (0, 1, "a")];
        assert_eq!(in_table_order(lines), "x\nb\na\n");
    }

    #[test]
    fn utc_stamps() {
        assert_eq!(utc_stamp(0), "19700101-000000");
        // 2026-12-13 19:32:59 UTC
        assert_eq!(utc_stamp(1_797_190_379), "20261213-193259");
        assert_eq!(utc_stamp(951_782_400), "20000229-000000");
    }
}

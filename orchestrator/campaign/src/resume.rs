//! What a `--resume` keeps of a campaign's folder: its records, but for a
//! line repeated (dropped if identical, refused if it differs: which run
//! would count?), a torn last line (cut) and the runs that failed outside
//! the robots (run again, so that a fault of the machine cannot bias a
//! table); and none of the temporary files of writers that died.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use serde_json::Value;
use swarm_results::RunRecord;

use crate::config::Campaign;
use crate::folder::{AGENT_VALUES_DIR, RECORDINGS_DIR, parse_records};
use crate::outputs::write_all_or_none;
use swarm_results::shown::cut;

/// A folder's records as a resume keeps them.
#[derive(Debug, Default)]
pub struct Resumed {
    /// The runs not to run again.
    pub records: Vec<RunRecord>,
    /// What the resume dropped or changed, to say.
    pub warnings: Vec<String>,
}

/// Reads runs.jsonl for a resume and leaves in it only the records kept
/// (rewritten atomically if any is dropped; a torn last line is cut). A
/// bad line, or a run recorded twice differently, refuses the resume and
/// changes nothing.
pub fn read_records(path: &Path, campaign: &Campaign) -> Result<Resumed, String> {
    let file = parse_records(path, campaign)?;
    let all = file.records.len();
    let (kept, warnings) = keep(file.records, path)?;
    if kept.len() < all {
        let text: String = kept.iter().flat_map(|(_, line)| [line, "\n"]).collect();
        write_all_or_none(&[(path.to_owned(), text.as_bytes())])
            .map_err(|e| format!("cannot rewrite it: {e}"))?;
    } else if file.torn {
        std::fs::OpenOptions::new()
            .write(true)
            .open(path)
            .and_then(|f| f.set_len(file.good_len as u64))
            .map_err(|e| format!("cannot cut the torn last line of {}: {e}", path.display()))?;
    }
    Ok(Resumed {
        records: kept.into_iter().map(|(record, _)| record).collect(),
        warnings,
    })
}

/// A record and its line as written.
type Line = (RunRecord, String);

/// The records a resume keeps (each with its line), in file order, and
/// what it dropped, in words. `records[i]` is line i + 1 of `path`.
fn keep(records: Vec<Line>, path: &Path) -> Result<(Vec<Line>, Vec<String>), String> {
    let mut warnings = Vec::new();
    let mut first_line: BTreeMap<(usize, u32), usize> = BTreeMap::new();
    let mut kept: Vec<Line> = Vec::new();
    for (i, (record, line)) in records.iter().enumerate() {
        let key = (record.cell_index, record.run);
        let Some(&first) = first_line.get(&key) else {
            first_line.insert(key, i);
            kept.push((record.clone(), line.clone()));
            continue;
        };
        let differ = differences(&records[first].1, line);
        if !differ.is_empty() {
            return Err(format!(
                "{} records cell {} run {} twice, differently: lines {} and {} differ in {}; \
                 remove the line that is wrong",
                path.display(),
                key.0,
                key.1,
                first + 1,
                i + 1,
                differ.join(", ")
            ));
        }
        warnings.push(format!(
            "{} line {} repeats line {} (cell {} run {}): dropped",
            path.display(),
            i + 1,
            first + 1,
            key.0,
            key.1
        ));
    }
    let (again, kept): (Vec<_>, Vec<_>) = kept
        .into_iter()
        .partition(|(record, _)| record.failed_outside_the_robots());
    if let Some((first, _)) = again.first() {
        let reason = match &first.outcome {
            swarm_results::RunOutcome::Failed { reason, .. } => cut(reason),
            swarm_results::RunOutcome::Completed(_) => unreachable!("a failed run"),
        };
        warnings.push(format!(
            "{} run{} that failed outside the robots run{} again (cell {} run {}: {reason}{})",
            again.len(),
            if again.len() == 1 { "" } else { "s" },
            if again.len() == 1 { "s" } else { "" },
            first.cell_index,
            first.run,
            if again.len() > 1 { "; …" } else { "" }
        ));
    }
    Ok((kept, warnings))
}

/// Most differing fields a refusal names.
const SHOWN_DIFFERENCES: usize = 4;

/// The top-level fields in which two record lines differ, each with both
/// values (cut short); none if the records are the same.
fn differences(a: &str, b: &str) -> Vec<String> {
    let (Ok(Value::Object(a)), Ok(Value::Object(b))) = (
        serde_json::from_str::<Value>(a),
        serde_json::from_str::<Value>(b),
    ) else {
        // Both lines were read as records, so both are objects.
        return vec!["their text".into()];
    };
    let missing = Value::String("(none)".into());
    let mut keys: Vec<&String> = a.keys().chain(b.keys()).collect();
    keys.sort();
    keys.dedup();
    let differ: Vec<String> = keys
        .into_iter()
        .filter(|key| a.get(*key) != b.get(*key))
        .map(|key| {
            let value = |v: Option<&Value>| cut(&v.unwrap_or(&missing).to_string());
            format!(
                "{key} ({} against {})",
                value(a.get(key)),
                value(b.get(key))
            )
        })
        .collect();
    let more = differ.len().saturating_sub(SHOWN_DIFFERENCES);
    let mut shown: Vec<String> = differ.into_iter().take(SHOWN_DIFFERENCES).collect();
    if more > 0 {
        shown.push(format!("{more} more"));
    }
    shown
}

/// Removes the temporary files (`.NAME.PID.tmp`, an atomic write's) that
/// writers which died left in a campaign folder and its recordings; says
/// what it removed, and what it left to a writer still alive. Called with
/// the folder locked, so no campaign writes in it meanwhile.
pub fn remove_stale_temporaries(dir: &Path) -> Vec<String> {
    let mut said = Vec::new();
    for folder in [
        dir.to_path_buf(),
        dir.join(RECORDINGS_DIR),
        dir.join(AGENT_VALUES_DIR),
    ] {
        let Ok(entries) = std::fs::read_dir(&folder) else {
            continue;
        };
        let mut stale: Vec<(PathBuf, u32)> = entries
            .filter_map(Result::ok)
            .filter_map(|e| writer_pid(&e.file_name().to_string_lossy()).map(|p| (e.path(), p)))
            .collect();
        stale.sort();
        for (path, pid) in stale {
            let shown = path.display();
            if pid == std::process::id() {
                continue;
            }
            if is_alive(pid) {
                said.push(format!("left {shown}: its writer, pid {pid}, still runs"));
            } else {
                match std::fs::remove_file(&path) {
                    Ok(()) => said.push(format!(
                        "removed {shown}, a temporary file left by pid {pid}, which died writing it"
                    )),
                    Err(e) => said.push(format!("cannot remove {shown}, left by pid {pid}: {e}")),
                }
            }
        }
    }
    said
}

/// The writer's pid of a temporary file's name `.NAME.PID.tmp`.
fn writer_pid(name: &str) -> Option<u32> {
    let inner = name.strip_prefix('.')?.strip_suffix(".tmp")?;
    let (stem, pid) = inner.rsplit_once('.')?;
    if stem.is_empty() || !pid.bytes().all(|b| b.is_ascii_digit()) {
        return None;
    }
    pid.parse().ok()
}

/// Whether a process of that pid exists (one of another user's counts).
fn is_alive(pid: u32) -> bool {
    let Some(pid) = i32::try_from(pid)
        .ok()
        .and_then(rustix::process::Pid::from_raw)
    else {
        return false;
    };
    !matches!(
        rustix::process::test_kill_process(pid),
        Err(rustix::io::Errno::SRCH)
    )
}

#[cfg(test)]
mod tests {
    use swarm_results::{Fault, RunOutcome};

    use super::*;

    fn campaign() -> Campaign {
        crate::config::from_toml_str(
            "runs = 3\n[grid]\nrobots = [3, 4]\n",
            Path::new("t.toml"),
            None,
        )
        .unwrap()
    }

    fn failed(cell: usize, run: u32, reason: &str, fault: Option<Fault>) -> String {
        RunRecord {
            cell: serde_json::Map::new(),
            cell_index: cell,
            run,
            outcome: RunOutcome::Failed {
                seed: u64::from(run),
                reason: reason.into(),
                fault,
            },
        }
        .to_json_line()
    }

    fn robots(cell: usize, run: u32) -> String {
        failed(cell, run, "robot 2's program exited", Some(Fault::Robots))
    }

    fn keys(resumed: &Resumed) -> Vec<(usize, u32)> {
        resumed
            .records
            .iter()
            .map(|r| (r.cell_index, r.run))
            .collect()
    }

    #[test]
    fn an_identical_repeat_is_dropped_with_a_warning_and_a_differing_one_refused() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        let campaign = campaign();
        let text = [robots(0, 0), robots(0, 1), robots(0, 0), robots(1, 2)]
            .map(|l| l + "\n")
            .concat();
        std::fs::write(&path, &text).unwrap();
        let resumed = read_records(&path, &campaign).unwrap();
        assert_eq!(keys(&resumed), [(0, 0), (0, 1), (1, 2)]);
        assert_eq!(resumed.warnings.len(), 1, "{:?}", resumed.warnings);
        assert!(
            resumed.warnings[0].contains("line 3 repeats line 1 (cell 0 run 0): dropped"),
            "{:?}",
            resumed.warnings
        );
        let kept = [robots(0, 0), robots(0, 1), robots(1, 2)]
            .map(|l| l + "\n")
            .concat();
        assert_eq!(std::fs::read_to_string(&path).unwrap(), kept);

        // The same run, recorded otherwise: refused, nothing changed.
        let other = failed(0, 1, "robot 3's program exited", Some(Fault::Robots));
        let text = format!("{kept}{other}\n");
        std::fs::write(&path, &text).unwrap();
        let err = read_records(&path, &campaign).unwrap_err();
        assert!(
            err.contains("cell 0 run 1 twice, differently: lines 2 and 4 differ in reason")
                && err.contains("robot 2's program exited")
                && err.contains("robot 3's program exited"),
            "{err}"
        );
        assert_eq!(std::fs::read_to_string(&path).unwrap(), text);
    }

    #[test]
    fn runs_failed_outside_the_robots_run_again_and_older_failures_stay() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("runs.jsonl");
        let campaign = campaign();
        let stall = failed(0, 1, "no progress for 10.0 s", Some(Fault::Infrastructure));
        let death = failed(1, 0, "radar-emulator died", Some(Fault::Infrastructure));
        let older = failed(1, 1, "radar-emulator died", None);
        let text = [robots(0, 0), stall, older.clone(), death]
            .map(|l| l + "\n")
            .concat();
        std::fs::write(&path, text).unwrap();
        let resumed = read_records(&path, &campaign).unwrap();
        assert_eq!(keys(&resumed), [(0, 0), (1, 1)]);
        assert_eq!(
            resumed.warnings,
            [
                "2 runs that failed outside the robots run again (cell 0 run 1: no progress for 10.0 s; …)"
            ]
        );
        assert_eq!(
            std::fs::read_to_string(&path).unwrap(),
            format!("{}\n{older}\n", robots(0, 0))
        );
    }

    #[test]
    fn differences_name_the_fields_and_both_values() {
        let a = r#"{"a":1,"b":"x","c":true}"#;
        assert!(differences(a, a).is_empty());
        assert_eq!(
            differences(a, r#"{"a":2,"b":"x"}"#),
            ["a (1 against 2)", "c (true against \"(none)\")"]
        );
        let many = r#"{"a":1,"b":2,"c":3,"d":4,"e":5,"f":6}"#;
        assert_eq!(differences(many, "{}").last().unwrap(), "2 more");
        let huge = format!(r#"{{"a":"{}"}}"#, "x".repeat(10_000));
        assert!(differences(a, &huge)[0].len() < 1000);
    }

    #[test]
    fn temporaries_of_dead_writers_are_removed_and_others_kept() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::create_dir(dir.path().join(RECORDINGS_DIR)).unwrap();
        // A pid that was a process and is no more.
        let mut child = std::process::Command::new("true").spawn().unwrap();
        let dead = child.id();
        child.wait().unwrap();
        let parent = std::os::unix::process::parent_id();
        let names = [
            format!(".runs.jsonl.{dead}.tmp"),
            format!("{RECORDINGS_DIR}/.cell0-run1.mcap.{dead}.tmp"),
            format!(".table.md.{parent}.tmp"),
            "notes.tmp".into(),
            ".lock".into(),
            "runs.jsonl".into(),
        ];
        for name in &names {
            std::fs::write(dir.path().join(name), "x").unwrap();
        }
        let said = remove_stale_temporaries(dir.path());
        assert_eq!(said.len(), 3, "{said:?}");
        assert!(said[0].contains(&format!("removed {}", dir.path().join(&names[0]).display())));
        assert!(said[1].starts_with(&format!("left {}", dir.path().join(&names[2]).display())));
        assert!(said[2].contains(&names[1]) && said[2].contains(&format!("pid {dead}")));
        for (name, there) in names.iter().zip([false, false, true, true, true, true]) {
            assert_eq!(dir.path().join(name).exists(), there, "{name}");
        }
        assert_eq!(writer_pid(".table.csv.123.tmp"), Some(123));
        assert_eq!(writer_pid(".123.tmp"), None);
        assert_eq!(writer_pid(".table.csv.12a.tmp"), None);
    }
}

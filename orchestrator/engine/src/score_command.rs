//! A score of the user's own (issue 28's `[task] score = [...]`): a
//! command run after a run, in the scenario's folder, with the run folder
//! as its last argument, under a time limit, whose standard output must be
//! one JSON object of finite numbers. Whatever it does, the run's files
//! are already written: a score that fails is an error naming the command
//! and what it printed, never a lost run.

use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::{Duration, Instant};

use swarm_results::{Summary, shown};

use crate::scenario::TaskSection;

/// A score prints at most this much: one object of numbers needs far less,
/// and the orchestrator keeps it in memory.
pub const MAX_OUTPUT_BYTES: usize = 1 << 20;

/// What the score command gave instead of a score.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ScoreError {
    #[error("the score command `{command}` could not start: {reason}")]
    Start { command: String, reason: String },
    #[error("the score command `{command}` exited with {status}; it said: {stderr}")]
    Failed {
        command: String,
        status: String,
        stderr: String,
    },
    #[error("the score command `{command}` ran past its limit of {limit_s} s and was killed")]
    TimedOut { command: String, limit_s: f64 },
    #[error("the score command `{command}` printed more than {MAX_OUTPUT_BYTES} bytes")]
    TooLong { command: String },
    #[error("the score command `{command}` printed {printed}: {reason}")]
    NotAScore {
        command: String,
        printed: String,
        reason: String,
    },
}

/// Runs `command` (program and arguments, `run_dir` appended) in `folder`
/// with at most `limit` of wall time, and reads its score: the JSON object
/// it prints, each value a finite number. Its standard error is kept for
/// the error only. The command and everything it started are killed at
/// the limit (its own process group).
pub fn run_score(
    command: &[String],
    folder: &Path,
    run_dir: &Path,
    limit: Duration,
) -> Result<BTreeMap<String, f64>, ScoreError> {
    let shown_command = shown::cut(&command.join(" "));
    let (program, args) = command.split_first().ok_or_else(|| ScoreError::Start {
        command: String::new(),
        reason: "the command is empty".into(),
    })?;
    let mut command = Command::new(program);
    let parent = rustix::process::getpid();
    // SAFETY: the closure makes only async-signal-safe system calls and
    // allocates nothing.
    unsafe {
        // An orchestrator SIGKILLed mid-score takes its score along.
        command.pre_exec(move || crate::supervisor::die_with_parent(parent));
    }
    let mut child = command
        .env_remove(crate::remote::HOST_TOKEN_ENV)
        .args(args)
        // It runs elsewhere: a relative `--out` would name another folder.
        .arg(std::path::absolute(run_dir).unwrap_or_else(|_| run_dir.to_path_buf()))
        .current_dir(folder)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .process_group(0)
        .spawn()
        .map_err(|e| ScoreError::Start {
            command: shown_command.clone(),
            reason: e.to_string(),
        })?;
    // Set when a pipe gave more than the bound: the command is then
    // killed, not waited for (it would block on the full pipe).
    let overflow = Arc::new(AtomicBool::new(false));
    let bounded = |pipe: Option<Box<dyn Read + Send>>| {
        let overflow = Arc::clone(&overflow);
        std::thread::spawn(move || {
            let mut bytes = Vec::new();
            if let Some(pipe) = pipe {
                // One byte past the bound tells that it went past.
                let _ = pipe
                    .take(MAX_OUTPUT_BYTES as u64 + 1)
                    .read_to_end(&mut bytes);
            }
            if bytes.len() > MAX_OUTPUT_BYTES {
                overflow.store(true, Ordering::Relaxed);
            }
            bytes
        })
    };
    let stdout = bounded(child.stdout.take().map(|p| Box::new(p) as _));
    let stderr = bounded(child.stderr.take().map(|p| Box::new(p) as _));
    let group = rustix::process::Pid::from_child(&child);
    let kill_group = || {
        let _ = rustix::process::kill_process_group(group, rustix::process::Signal::KILL);
    };
    let deadline = Instant::now() + limit;
    let status = loop {
        match child.try_wait() {
            Ok(Some(status)) => break status,
            Ok(None) if overflow.load(Ordering::Relaxed) => {
                kill_group();
                let _ = child.wait();
                return Err(ScoreError::TooLong {
                    command: shown_command,
                });
            }
            Ok(None) if Instant::now() >= deadline => {
                kill_group();
                let _ = child.wait();
                return Err(ScoreError::TimedOut {
                    command: shown_command,
                    limit_s: limit.as_secs_f64(),
                });
            }
            Ok(None) => std::thread::sleep(Duration::from_millis(5)),
            Err(e) => {
                kill_group();
                return Err(ScoreError::Start {
                    command: shown_command,
                    reason: e.to_string(),
                });
            }
        }
    };
    // What it started may still hold the pipes open.
    kill_group();
    let out = stdout.join().unwrap_or_default();
    let err = stderr.join().unwrap_or_default();
    // First: a writer past the bound may have died of the pipe closed on it.
    if out.len() > MAX_OUTPUT_BYTES || err.len() > MAX_OUTPUT_BYTES {
        return Err(ScoreError::TooLong {
            command: shown_command,
        });
    }
    if !status.success() {
        return Err(ScoreError::Failed {
            command: shown_command,
            status: status.to_string(),
            stderr: match String::from_utf8_lossy(&err).trim() {
                "" => "nothing on stderr".to_owned(),
                said => shown::cut(said),
            },
        });
    }
    parse_score(&out).map_err(|reason| ScoreError::NotAScore {
        command: shown_command,
        printed: shown::cut(String::from_utf8_lossy(&out).trim()),
        reason,
    })
}

/// A score's output: one JSON object whose values are finite numbers.
pub fn parse_score(out: &[u8]) -> Result<BTreeMap<String, f64>, String> {
    let value: serde_json::Value =
        serde_json::from_slice(out).map_err(|e| format!("not JSON ({e})"))?;
    let serde_json::Value::Object(fields) = value else {
        return Err("not a JSON object of numbers".into());
    };
    fields
        .into_iter()
        .map(|(name, value)| {
            // A campaign's `metrics` names it `task.NAME`, a dotted path.
            if name.is_empty() || name.contains('.') {
                return Err(format!(
                    "{name:?} cannot be a score's name: it must be non-empty, with no '.'"
                ));
            }
            match value.as_f64().filter(|v| v.is_finite()) {
                Some(v) => Ok((name, v)),
                None => Err(format!("{name:?} is {value}, not a finite number")),
            }
        })
        .collect()
}

/// Runs the scenario's score command (`[task] score`) on the finished
/// run's folder `run_dir` and keeps what it gave in `summary.task`: its
/// numbers beside the task's own scores, or its error, which is also
/// returned. A name the task's own scores already have is an error too.
pub fn score_into(
    section: &TaskSection,
    run_dir: &Path,
    summary: &mut Summary,
) -> Result<(), ScoreError> {
    let scores = summary.task.get_or_insert_default();
    let result = run_score(
        &section.score,
        &section.working_dir(),
        run_dir,
        section.score_timeout(),
    )
    .and_then(|own| {
        let taken = scores.taken_names();
        match own.keys().find(|name| taken.contains(name)) {
            Some(name) => Err(ScoreError::NotAScore {
                command: shown::cut(&section.score.join(" ")),
                printed: format!("{name:?}"),
                reason: format!(
                    "the task's own scores have that name (its own are {})",
                    taken.join(", ")
                ),
            }),
            None => Ok(own),
        }
    });
    match result {
        Ok(own) => {
            scores.own = own;
            Ok(())
        }
        Err(error) => {
            scores.score_error = Some(error.to_string());
            Err(error)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sh(script: &str, limit_ms: u64) -> Result<BTreeMap<String, f64>, ScoreError> {
        let dir = tempfile::tempdir().unwrap();
        let command = ["sh".to_string(), "-c".into(), script.into(), "score".into()];
        run_score(
            &command,
            dir.path(),
            Path::new("/the/run"),
            Duration::from_millis(limit_ms),
        )
    }

    #[test]
    fn a_score_is_the_json_object_the_command_prints_given_the_run_folder() {
        let score = sh(
            r#"printf '{"coverage": 0.5, "run": %s}' "$(echo $1 | wc -c)""#,
            5_000,
        )
        .unwrap();
        assert_eq!(
            score,
            BTreeMap::from([("coverage".into(), 0.5), ("run".into(), 9.0)])
        );
    }

    #[test]
    fn every_bad_score_is_an_error_naming_the_command_and_what_it_printed() {
        let failed = sh("echo oops >&2; exit 1", 5_000).unwrap_err();
        assert!(
            matches!(&failed, ScoreError::Failed { stderr, .. } if stderr == "oops"),
            "{failed}"
        );
        assert!(
            failed
                .to_string()
                .contains("`sh -c echo oops >&2; exit 1 score`"),
            "{failed}"
        );
        let slow = sh("sleep 30", 200).unwrap_err();
        assert!(matches!(slow, ScoreError::TimedOut { .. }), "{slow}");
        // A grandchild holding the pipe open is killed with the group.
        let started = Instant::now();
        let held = sh("(sleep 30; echo late) & echo '{}'", 5_000);
        assert!(started.elapsed() < Duration::from_secs(20), "{held:?}");
        for (script, says) in [
            (r#"echo '{"x": NaN}'"#, "not JSON"),
            (
                r#"echo '{"x": "nan"}'"#,
                "\"x\" is \"nan\", not a finite number",
            ),
            ("echo '[1, 2]'", "not a JSON object"),
            ("echo", "not JSON"),
            (r#"echo '{"a.b": 1}'"#, "no '.'"),
        ] {
            let e = sh(script, 5_000).unwrap_err();
            assert!(
                matches!(e, ScoreError::NotAScore { .. }) && e.to_string().contains(says),
                "{e}"
            );
        }
        let big = sh("head -c 10000000 /dev/zero | tr '\\0' 1", 10_000).unwrap_err();
        assert!(matches!(big, ScoreError::TooLong { .. }), "{big}");
        let missing = run_score(
            &["/no/such/score".into()],
            Path::new("/"),
            Path::new("/r"),
            Duration::from_secs(1),
        )
        .unwrap_err();
        assert!(matches!(missing, ScoreError::Start { .. }), "{missing}");
    }
}

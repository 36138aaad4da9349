//! `swarm control TAG REQUEST`: finds this user's running run tagged TAG
//! by its control socket (in the run's own folder) and asks it.

use std::io::{BufRead, BufReader, Write};
use std::os::unix::net::UnixStream;
use std::path::PathBuf;

use swarm_engine::steering::CONTROL_SOCKET;
use swarm_protocol::domain::{has_tag, roots_dir, valid_tag};

use crate::cli::ControlArgs;
use crate::error::CliError;

pub fn control_command(args: &ControlArgs) -> Result<(), CliError> {
    if !valid_tag(&args.tag) {
        return Err(CliError::DomainTag(args.tag.clone()));
    }
    let request = args.request.join(" ");
    let socket = find(&args.tag)?;
    let unreachable = |e: std::io::Error| {
        CliError::ControlUnreachable(format!(
            "the run tagged {:?} did not answer ({e}); it may have just ended",
            args.tag
        ))
    };
    let mut stream = UnixStream::connect(&socket).map_err(unreachable)?;
    stream
        .write_all(format!("{request}\n").as_bytes())
        .map_err(unreachable)?;
    let mut line = String::new();
    BufReader::new(&stream)
        .read_line(&mut line)
        .map_err(unreachable)?;
    let answer: serde_json::Value = serde_json::from_str(&line).map_err(|e| {
        CliError::ControlUnreachable(format!("the run's answer does not parse: {e}"))
    })?;
    let ok = answer["ok"].as_bool() == Some(true);
    let message = answer["message"].as_str().unwrap_or_default().to_string();
    // A refusal is the command's error (one JSON object with --json).
    match (ok, args.json) {
        (true, true) => println!("{answer}"),
        (true, false) => println!("{message}"),
        (false, _) => {}
    }
    match ok {
        true => Ok(()),
        false => Err(CliError::ControlRefused(message)),
    }
}

/// The control socket of this user's run tagged `tag`.
fn find(tag: &str) -> Result<PathBuf, CliError> {
    let roots = roots_dir(None);
    let found: Vec<PathBuf> = std::fs::read_dir(&roots)
        .into_iter()
        .flatten()
        .flatten()
        .filter(|e| has_tag(&e.file_name().to_string_lossy(), tag))
        .map(|e| e.path().join(CONTROL_SOCKET))
        .filter(|p| p.exists())
        .collect();
    match found.as_slice() {
        [one] => Ok(one.clone()),
        [] => Err(CliError::ControlUnreachable(format!(
            "no running run of yours is tagged {tag:?} (a run prints its tag at start; give one with --domain-tag)"
        ))),
        _ => Err(CliError::ControlUnreachable(format!(
            "{} running runs are tagged {tag:?}: give each run its own --domain-tag",
            found.len()
        ))),
    }
}

//! `swarm host`: the long-lived process that lends this machine's robots
//! to runs. It listens on one TCP address (127.0.0.1 unless told), admits
//! only connections with the token, and serves each run it accepts on a
//! thread of its own until the run ends, its home goes silent, or the
//! daemon is stopped. It runs `robot-agent`, or an `[[agent]]` program its
//! own `--allow` list names: never a path or a command line from the
//! network.

use std::net::TcpListener;
use std::path::PathBuf;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::thread::JoinHandle;
use std::time::Duration;

use swarm_engine::scenario::{Agent, check_params};
use zenoh::Wait;

use crate::host_run::{self, Accepted};
use crate::session;
use crate::token;
use crate::wire::{self, Open, OpenReply};

/// What `swarm host` was told.
#[derive(Debug, Clone)]
pub struct HostOptions {
    /// `HOST:PORT` to listen on; port 0 picks a free one.
    pub listen: String,
    pub token_file: Option<PathBuf>,
    /// Command lines it may run for an `[[agent]]` (split at spaces).
    pub allow: Vec<String>,
    /// Put into the names of its runs' domains (default `host`).
    pub domain_tag: Option<String>,
    /// This machine measured one core faster for a small lockstep run:
    /// such a run's robots here are pinned to one.
    pub pin_small_runs: bool,
}

/// Why `swarm host` could not serve at all.
#[derive(Debug, thiserror::Error)]
#[error("{0}")]
pub struct DaemonError(pub String);

/// The address to listen on: `address`, with port 0 replaced by one that
/// is free now.
fn listen_address(address: &str) -> Result<String, DaemonError> {
    swarm_engine::scenario::check_address(address)
        .or_else(|e| match address.ends_with(":0") {
            true => Ok(()),
            false => Err(e),
        })
        .map_err(|e| DaemonError(format!("--listen {address}: {e}")))?;
    if !address.ends_with(":0") {
        return Ok(address.to_string());
    }
    let listener =
        TcpListener::bind(address).map_err(|e| DaemonError(format!("--listen {address}: {e}")))?;
    let chosen = listener
        .local_addr()
        .map_err(|e| DaemonError(format!("--listen {address}: {e}")))?;
    Ok(chosen.to_string())
}

/// Serves runs until `stop` is set (SIGINT, SIGTERM). `said` is told the
/// daemon's lines.
pub fn serve(
    options: &HostOptions,
    stop: Arc<AtomicBool>,
    said: &dyn Fn(&str),
) -> Result<(), DaemonError> {
    let token = match &options.token_file {
        Some(path) => token::from_file(path),
        // Set but unusable: say why, as a token file's refusal does.
        None if std::env::var_os(token::ENV).is_some() => token::from_env(),
        None => Err(format!(
            "no token: set {} or give --token-file (the orchestrator sets the same {})",
            token::ENV,
            token::ENV
        )),
    }
    .map_err(DaemonError)?;
    let allowed: Vec<Vec<String>> = options
        .allow
        .iter()
        .map(|a| a.split_whitespace().map(str::to_string).collect::<Vec<_>>())
        .filter(|a| !a.is_empty())
        .collect();
    let tag = options.domain_tag.clone().unwrap_or_else(|| "host".into());
    if !swarm_protocol::domain::valid_tag(&tag) {
        return Err(DaemonError(format!(
            "--domain-tag {tag:?}: use 1 to 10 lowercase letters or digits"
        )));
    }
    // What a killed daemon's runs left here goes first.
    for removed in swarm_protocol::domain::remove_stale(None) {
        said(&format!(
            "removed {removed}, left by a run that ended without cleaning up"
        ));
    }
    let address = listen_address(&options.listen)?;
    // Zenoh reads the token from a dictionary file: one of our own, in a
    // folder nobody else can enter, gone with the daemon.
    let private = tempfile::Builder::new()
        .prefix("swarm-host-")
        .tempdir()
        .map_err(|e| DaemonError(format!("cannot make a private folder: {e}")))?;
    let dictionary = private.path().join("token");
    write_private(&dictionary, &session::dictionary_line(&token))?;
    let config = session::host_config(&address, &dictionary)
        .map_err(|e| DaemonError(format!("cannot configure Zenoh: {e}")))?;
    let session = session::open(config)
        .map_err(|e| DaemonError(format!("cannot listen on {address}: {e}")))?;
    let queryable = session
        .declare_queryable(session::OPEN_KEY)
        .wait()
        .map_err(|e| DaemonError(format!("cannot serve on {address}: {e}")))?;
    said(&format!("listening on {address}"));
    let folder = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("/"));
    let mut runs: Vec<(String, JoinHandle<String>)> = Vec::new();
    while !stop.load(Ordering::Relaxed) {
        let (ended, going): (Vec<_>, Vec<_>) = runs.into_iter().partition(|(_, r)| r.is_finished());
        runs = going;
        for (name, run) in ended {
            let why = run.join().unwrap_or_else(|_| "its thread panicked".into());
            said(&format!("{name} ended: {why}"));
        }
        let Ok(Some(query)) = queryable.recv_timeout(Duration::from_millis(200)) else {
            continue;
        };
        let request = query
            .payload()
            .map(|p| wire::decode::<Open>(&p.to_bytes()))
            .transpose()
            .ok()
            .flatten();
        let reply = match request {
            None => OpenReply::Refused("the request could not be read".into()),
            Some(open) => match accept(open, &allowed, &folder, &tag) {
                Ok(mut run) => {
                    run.pin &= options.pin_small_runs;
                    let name = format!(
                        "run {} ({} robots of host {:?})",
                        run.open.run_key,
                        run.open.robots.len(),
                        run.open.host
                    );
                    said(&format!("{name} accepted"));
                    let (session, stop) = (session.clone(), stop.clone());
                    let handle = std::thread::spawn(move || host_run::serve(session, run, stop));
                    runs.push((name, handle));
                    OpenReply::Ready
                }
                Err(reason) => {
                    // Quoted: the reason holds what came over the network.
                    said(&format!("refused a run: {}", one_line(&reason)));
                    OpenReply::Refused(reason)
                }
            },
        };
        let _ = query.reply(session::OPEN_KEY, wire::encode(&reply)).wait();
    }
    for (name, run) in runs {
        let why = run.join().unwrap_or_else(|_| "its thread panicked".into());
        said(&format!("{name} ended: {why}"));
    }
    Ok(())
}

/// `text` on one line, its control characters escaped (`\n`, `\u{1b}`):
/// a newline in a request's command cannot forge a line of the log.
fn one_line(text: &str) -> String {
    text.chars()
        .map(|c| match c.is_control() {
            true => c.escape_default().to_string(),
            false => c.to_string(),
        })
        .collect()
}

fn write_private(path: &std::path::Path, text: &str) -> Result<(), DaemonError> {
    use std::io::Write;
    use std::os::unix::fs::OpenOptionsExt;
    std::fs::OpenOptions::new()
        .write(true)
        .create_new(true)
        .mode(0o600)
        .open(path)
        .and_then(|mut f| f.write_all(text.as_bytes()))
        .map_err(|e| DaemonError(format!("cannot write {}: {e}", path.display())))
}

/// Checks a run's request against what this host is and may run.
fn accept(
    open: Open,
    allowed: &[Vec<String>],
    folder: &std::path::Path,
    tag: &str,
) -> Result<Accepted, String> {
    if let Some(why) = open.incompatibility() {
        return Err(why);
    }
    if open.run_key.is_empty() || !open.run_key.bytes().all(|b| b.is_ascii_hexdigit()) {
        return Err("its run key is not one of swarm's".into());
    }
    if open.robots.is_empty() || open.robots.iter().any(|&id| id == 0 || id > open.n) {
        return Err(format!("its robots are not ids of a run of {}", open.n));
    }
    let mut agents = Vec::new();
    for agent in &open.agents {
        if !allowed.contains(&agent.command) {
            let list = match allowed.is_empty() {
                true => "it allows none: start it with --allow \"COMMAND\"".to_string(),
                false => format!(
                    "it allows {}",
                    allowed
                        .iter()
                        .map(|a| format!("`{}`", a.join(" ")))
                        .collect::<Vec<_>>()
                        .join(", ")
                ),
            };
            return Err(format!(
                "robot {}'s program `{}` is not in this host's --allow list ({list})",
                agent.id,
                agent.command.join(" ")
            ));
        }
        let params = serde_json::from_str::<toml::Table>(&agent.params)
            .map_err(|e| e.to_string())
            .and_then(|params| {
                check_params("params", &params)
                    .map(|()| params)
                    .map_err(|e| e.to_string())
            })
            .map_err(|why| format!("robot {}'s parameters are not valid: {why}", agent.id))?;
        agents.push(Agent {
            id: Some(agent.id),
            robots: None,
            command: Some(agent.command.clone()),
            program: None,
            args: Vec::new(),
            folder: None,
            params,
            dir: folder.to_path_buf(),
        });
    }
    let pinned = open.lockstep && open.n <= swarm_engine::pool::PIN_UP_TO;
    Ok(Accepted {
        open,
        agents,
        domain_tag: tag.to_string(),
        pin: pinned,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::wire::{AgentCommand, type_details};

    fn open(params: &str) -> Open {
        Open {
            protocol_version: swarm_protocol::PROTOCOL_VERSION,
            types: type_details(),
            run_key: "ab12".into(),
            host: "b".into(),
            n: 4,
            robots: vec![3, 4],
            agents: vec![AgentCommand {
                id: 3,
                command: vec!["python3".into(), "a.py".into()],
                params: params.into(),
            }],
            iceoryx_log: "Fatal".into(),
            lockstep: true,
            task: r#"{"kind":"rendezvous"}"#.into(),
            radio: None,
        }
    }

    #[test]
    fn a_refusal_from_the_network_stays_on_one_line_of_the_log() {
        let forged = "robot 3's program `a\nswarm host: run r1 (2 robots of host \"x\") accepted`";
        let line = one_line(forged);
        assert!(
            !line.contains('\n') && line.contains("`a\\nswarm host"),
            "{line}"
        );
        assert_eq!(one_line("plain `python3 a.py` é"), "plain `python3 a.py` é");
        // A refused open with such a command gives a reason that holds it.
        let mut open = open("{}");
        open.agents[0].command = vec!["a\nforged".into()];
        let refused = accept(open, &[], std::path::Path::new("/tmp"), "t")
            .err()
            .unwrap();
        assert!(
            refused.contains('\n'),
            "the reason keeps the bytes: {refused}"
        );
        assert!(!one_line(&refused).contains('\n'));
    }

    #[test]
    fn an_allowed_agent_gets_its_params_and_bad_ones_are_refused_naming_the_robot() {
        let allowed = [vec!["python3".to_string(), "a.py".to_string()]];
        let here = std::path::Path::new("/srv");
        let accepted = accept(open(r#"{"gain":0.5,"k":3}"#), &allowed, here, "t").unwrap();
        let agent = &accepted.agents[0];
        assert_eq!(agent.robot_ids(), vec![3]);
        assert_eq!(agent.params_json(), r#"{"gain":0.5,"k":3}"#);
        assert_eq!(agent.dir, here);
        for (params, why) in [
            (r#"{"k":[1]}"#, "params.k = [1]: a parameter is a number"),
            ("[1]", "robot 3's parameters are not valid"),
            ("{", "robot 3's parameters are not valid"),
        ] {
            let refused = accept(open(params), &allowed, here, "t").err().unwrap();
            assert!(refused.contains(why), "{params}: {refused}");
        }
        let refused = accept(open("{}"), &[], here, "t").err().unwrap();
        assert!(
            refused.contains("robot 3's program `python3 a.py`"),
            "{refused}"
        );
    }
}

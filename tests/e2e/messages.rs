//! What reaches the user and the agents: no iceoryx2 log text on the
//! terminal (but with `--verbose`), an `[[agent]]` labelled by its program,
//! a Python agent that lacks its package told which interpreter ran it and
//! how to get one with it, and PROTOCOL.md's environment table as an agent
//! really gets it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Output;

use crate::harness::*;

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn write_scenario(dir: &Path, text: &str) -> PathBuf {
    let path = dir.join("s.toml");
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_start_failure_and_a_normal_run_print_no_iceoryx2_text() {
    let dir = TempDir::new("quiet");
    // The issue's case: the other robots lose their domain while they
    // connect, which made iceoryx2 dump its port structures (4 tries in 20).
    let scenario = write_scenario(
        dir.path(),
        "robots = 10\n[[agent]]\nid = 4\ncommand = [\"./nosuch\"]\n",
    );
    for _ in 0..8 {
        let out = run_swarm("quiet", &["run", scenario.to_str().unwrap()]);
        assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
        let err = stderr(&out);
        assert!(err.contains("robot 4's program \"./nosuch\""), "{err}");
        // The one useful line is the first thing said.
        assert!(err.starts_with("swarm: could not start the run"), "{err}");
    }
    let out = run_swarm("quiet", &["run", "--set", "robots=5"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(stderr(&out), "", "a normal run says nothing on stderr");
}

/// An agent that writes its environment and arguments to `env-ID.txt` and
/// `args-ID.txt` in its folder, then becomes `robot-agent` through the
/// `swarm` binary its environment names.
const ENV_AGENT: &str = r#"#!/bin/sh
env > "env-$SWARM_ID.txt"
echo "$@" > "args-$SWARM_ID.txt"
ln -s "$SWARM_BIN" robot-agent
exec ./robot-agent "$@"
"#;

/// The variables PROTOCOL.md's environment table names.
fn documented_environment() -> Vec<String> {
    let text = std::fs::read_to_string(repo().join("PROTOCOL.md")).unwrap();
    let section = text
        .split("<!-- BEGIN ENVIRONMENT -->")
        .nth(1)
        .and_then(|rest| rest.split("<!-- END ENVIRONMENT -->").next())
        .expect("PROTOCOL.md marks its environment table");
    section
        .lines()
        .filter_map(|line| line.strip_prefix("| `"))
        .filter_map(|rest| rest.split_once('`').map(|(name, _)| name.to_owned()))
        .collect()
}

/// Runs 3 robots, robot 2 the env agent, in `swarm`'s environment without
/// any variable of the protocol's (so that what the agent has, the run
/// gave it); returns the run's output and the agent's protocol variables
/// and arguments.
fn run_env_agent(extra: &[&str]) -> (Output, BTreeMap<String, String>, Vec<String>) {
    let dir = TempDir::new("envtable");
    let agent = dir.path().join("agent.sh");
    std::fs::write(&agent, ENV_AGENT).unwrap();
    std::fs::set_permissions(&agent, std::os::unix::fs::PermissionsExt::from_mode(0o755)).unwrap();
    let scenario = write_scenario(
        dir.path(),
        "robots = 3\nmax_time_s = 5.0\n[[agent]]\nid = 2\ncommand = [\"./agent.sh\"]\n",
    );
    let tag = fresh_tag("envtable");
    let mut command = swarm(&tag, &["run", scenario.to_str().unwrap(), "--json"]);
    command.args(extra);
    for (name, _) in std::env::vars() {
        if name.starts_with("SWARM_") || name.starts_with("IOX2_") {
            command.env_remove(name);
        }
    }
    let out = command.output().unwrap();
    assert_clean(&tag);
    assert!(out.status.success(), "{}", stderr(&out));
    let env = std::fs::read_to_string(dir.path().join("env-2.txt")).unwrap();
    let env = env
        .lines()
        .filter_map(|l| l.split_once('='))
        .filter(|(name, _)| name.starts_with("SWARM_") || name.starts_with("IOX2_"))
        .map(|(name, value)| (name.to_owned(), value.to_owned()))
        .collect();
    let args = std::fs::read_to_string(dir.path().join("args-2.txt")).unwrap();
    let args = args.split_whitespace().map(str::to_owned).collect();
    (out, env, args)
}

/// The value after `flag` in an agent's arguments.
fn argument<'a>(args: &'a [String], flag: &str) -> &'a str {
    let at = args.iter().position(|a| a == flag).expect(flag);
    &args[at + 1]
}

#[test]
fn protocol_md_environment_table_is_what_an_agent_gets() {
    let (out, env, args) = run_env_agent(&[]);
    // The agent served the whole run as robot-agent, started through
    // SWARM_BIN.
    let summary = json_of(&out);
    assert_eq!(summary["alive"], 3, "{summary}");
    assert_eq!(summary["deaths"].as_array().unwrap().len(), 0, "{summary}");

    let documented = documented_environment();
    let given: Vec<&String> = env.keys().collect();
    let mut sorted = documented.clone();
    sorted.sort();
    assert_eq!(
        given,
        sorted.iter().collect::<Vec<_>>(),
        "PROTOCOL.md's table against the run"
    );
    let expected = [
        ("SWARM_DOMAIN", argument(&args, "--domain").to_owned()),
        ("SWARM_ROOT", argument(&args, "--root").to_owned()),
        ("SWARM_ROBOTS", "3".to_owned()),
        ("SWARM_ID", "2".to_owned()),
        (
            "SWARM_PROTOCOL_VERSION",
            swarm_protocol::PROTOCOL_VERSION.to_string(),
        ),
        ("IOX2_LOG_LEVEL", "fatal".to_owned()),
        // The [[agent]] gives no params.
        ("SWARM_PARAMS", "{}".to_owned()),
        // The scenario names no task: the paper's rendezvous.
        ("SWARM_TASK", r#"{"kind":"rendezvous"}"#.to_owned()),
    ];
    for (name, value) in &expected {
        assert_eq!(&env[*name], value, "{name}");
    }
    assert!(env["SWARM_DOMAIN"].starts_with("iox2_sw_"), "{env:?}");
    // The very binary that ran the run, by an absolute path.
    let bin = Path::new(&env["SWARM_BIN"]);
    assert!(bin.is_absolute(), "{bin:?}");
    assert_eq!(
        bin.canonicalize().unwrap(),
        Path::new(SWARM).canonicalize().unwrap()
    );
    // Every documented variable was checked.
    assert_eq!(documented.len(), expected.len() + 1, "{documented:?}");

    // --verbose gives every process iceoryx2's debug level.
    let (out, env, _) = run_env_agent(&["--verbose"]);
    assert_eq!(env["IOX2_LOG_LEVEL"], "debug");
    assert_eq!(json_of_verbose(&out)["alive"], 3);
    // ... and the children do log, their lines prefixed.
    let err = stderr(&out);
    let logged = iceoryx_log_lines(&err);
    assert!(
        logged.iter().any(|line| line.starts_with('[')),
        "no child logged at debug level: {err}"
    );
}

/// A `--verbose` run's JSON summary (its stderr may hold iceoryx2's log).
fn json_of_verbose(out: &Output) -> serde_json::Value {
    serde_json::from_slice(&out.stdout).unwrap_or_else(|e| panic!("{e}: {}", stderr(out)))
}

#[test]
fn a_python_agent_without_its_package_is_told_which_python_ran_and_how_to_get_one() {
    // A python3 first on PATH that is a plain Python, without the package:
    // the interpreter the test environment's venv was made from.
    let venv_python = crate::python::python();
    let base = command(&venv_python)
        .args(["-c", "import sys; print(sys._base_executable)"])
        .output()
        .unwrap();
    assert!(base.status.success(), "{}", stderr(&base));
    let base = PathBuf::from(String::from_utf8(base.stdout).unwrap().trim());
    let dir = TempDir::new("pybare");
    let bare = dir.path().join("python3");
    std::os::unix::fs::symlink(&base, &bare).unwrap();
    let check = command(&bare)
        .args(["-c", "import swarm_agent"])
        .output()
        .unwrap();
    assert!(
        !check.status.success(),
        "{} has swarm_agent: this test needs a Python without it",
        base.display()
    );

    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut paths = vec![dir.path().to_path_buf()];
    paths.extend(std::env::split_paths(&path));
    let example = repo().join("examples/python/all-p.toml");
    let tag = fresh_tag("pybare");
    let out = swarm(&tag, &["run", example.to_str().unwrap()])
        .env("PATH", std::env::join_paths(paths).unwrap())
        .output()
        .unwrap();
    assert_clean(&tag);
    assert_no_iceoryx_text(&out);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    for needle in [
        // Labelled by its program, on the terminal and in the error.
        "[python3 paper_p.py ",
        "could not start the run: python3 paper_p.py ",
        "No module named 'swarm_agent'",
        &format!("python3 is {}", bare.display()),
        ". .venv/bin/activate",
        "pip install ./python",
    ] {
        assert!(err.contains(needle), "lacks {needle:?}: {err}");
    }
}

//! `[[agent]]`: a robot run by a program of the user's. Its `command` is
//! run with the protocol's arguments appended (and given in `SWARM_*`
//! variables), in the folder of the scenario file that names it, a relative
//! program path taken from there; with `--out`, its whole output is kept in
//! `OUT/agents/ID.log`.

use std::path::{Path, PathBuf};
use std::process::Output;

use crate::harness::*;

/// A fixture agent built by `cargo test` (tests/fixtures/agents/).
fn fixture_agent(name: &str) -> PathBuf {
    let swarm = PathBuf::from(SWARM);
    swarm.parent().unwrap().join("examples").join(name)
}

/// `swarm ARGS` run in the folder `cwd`, checked to leave nothing behind.
fn run_in(cwd: &Path, test: &str, args: &[&str]) -> Output {
    let tag = fresh_tag(test);
    let out = swarm(&tag, args)
        .current_dir(cwd)
        .output()
        .expect("swarm starts");
    assert_clean(&tag);
    out
}

/// A folder `scenarios/` under `root` holding `agent` (the hang fixture,
/// linked) and `s.toml`: 6 robots, robot 3 run by `agent_lines`.
fn scenario_beside_agent(root: &Path, agent_lines: &str) -> PathBuf {
    let folder = root.join("scenarios");
    std::fs::create_dir(&folder).unwrap();
    std::os::unix::fs::symlink(fixture_agent("hang-agent"), folder.join("agent")).unwrap();
    let path = folder.join("s.toml");
    std::fs::write(
        &path,
        format!("robots = 6\n[clock]\nrobot_timeout_ms = 300\n[[agent]]\nid = 3\n{agent_lines}\n"),
    )
    .unwrap();
    path
}

/// Robot 3 ran the hang fixture: it answered until tick 4, then was
/// destroyed at its deadline.
fn assert_robot_3_hung(out: &Output) {
    assert!(out.status.success(), "{}", stderr(out));
    let s = json_of(out);
    assert_eq!(s["deaths"][0]["robot"], 3, "{s}");
    assert_eq!(s["deaths"][0]["cause"], "timeout", "{s}");
    assert_eq!(s["deaths"].as_array().unwrap().len(), 1, "{s}");
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn a_relative_command_runs_from_the_scenarios_folder_and_its_output_is_kept() {
    let dir = TempDir::new("agentcmd");
    let root = dir.path();
    scenario_beside_agent(root, "command = [\"./agent\", \"--from-tick\", \"4\"]");
    // Run from `root`, where there is no `./agent`: the scenario's folder
    // is where it is found. Every path is relative to `root`.
    let out = run_in(
        root,
        "agentcmd",
        &["run", "scenarios/s.toml", "--out", "out", "--json"],
    );
    assert_robot_3_hung(&out);
    assert!(root.join("out/summary.json").is_file());
    // Only the [[agent]] robot's output is written, whole.
    let logs: Vec<String> = std::fs::read_dir(root.join("out/agents"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(logs, ["3.log"]);
    let log = read(&root.join("out/agents/3.log"));
    assert!(
        log.contains("hang-agent: robot 3 of 6, misbehaving from tick 4"),
        "{log:?}"
    );
    // ... and still forwarded, prefixed, to swarm's stderr.
    assert!(
        stderr(&out).contains("[agent 3] hang-agent: robot 3 of 6"),
        "{}",
        stderr(&out)
    );

    // `program` + `args` is the same agent, its paths taken alike.
    let dir = TempDir::new("agentprog");
    let root = dir.path();
    scenario_beside_agent(
        root,
        "program = \"./agent\"\nargs = [\"--from-tick\", \"4\"]",
    );
    let out = run_in(root, "agentprog", &["run", "scenarios/s.toml", "--json"]);
    assert_robot_3_hung(&out);
}

#[test]
fn a_shell_command_gets_the_protocol_arguments_after_its_own_and_in_its_environment() {
    let dir = TempDir::new("agentsh");
    let root = dir.path();
    // sh -c SCRIPT NAME ARGS...: NAME is $0, the rest (its own, then the
    // protocol's) "$@".
    scenario_beside_agent(
        root,
        r#"command = ["sh", "-c", "echo \"args: $*\" >&2; echo \"env: $SWARM_ID $SWARM_ROBOTS $SWARM_PROTOCOL_VERSION $SWARM_DOMAIN $SWARM_ROOT\"; echo \"in: $(pwd)\"; exec ./agent \"$@\"", "launch", "--from-tick", "4"]"#,
    );
    let out = run_in(
        root,
        "agentsh",
        &["run", "scenarios/s.toml", "--out", "out", "--json"],
    );
    assert_robot_3_hung(&out);
    let log = read(&root.join("out/agents/3.log"));
    let args = log
        .lines()
        .find_map(|l| l.strip_prefix("args: "))
        .unwrap_or_else(|| panic!("{log:?}"));
    let words: Vec<&str> = args.split(' ').collect();
    assert_eq!(
        words[..4],
        ["--from-tick", "4", "--domain", words[3]],
        "{args}"
    );
    assert!(words[3].starts_with("iox2_sw_"), "{args}");
    assert_eq!(words[4], "--root", "{args}");
    assert_eq!(words[6..], ["--robots", "6", "--id", "3"], "{args}");
    let env = format!(
        "env: 3 6 {} {} {}",
        swarm_protocol::PROTOCOL_VERSION,
        words[3],
        words[5]
    );
    assert!(log.lines().any(|l| l == env), "{env:?} not in {log:?}");
    let folder = root.join("scenarios").canonicalize().unwrap();
    assert!(
        log.lines()
            .any(|l| l == format!("in: {}", folder.display())),
        "{log:?}"
    );
    assert!(log.contains("hang-agent: robot 3 of 6"), "{log:?}");
}

#[test]
fn agents_that_cannot_start_are_refused_naming_the_program_and_where_it_was_looked_for() {
    let dir = TempDir::new("agentbad");
    let root = dir.path();
    let folder = root.join("scenarios");
    std::fs::create_dir(&folder).unwrap();
    let folder = folder.canonicalize().unwrap();
    let write = |agent_lines: &str| {
        std::fs::write(
            folder.join("s.toml"),
            format!("robots = 4\n[[agent]]\nid = 3\n{agent_lines}\n"),
        )
        .unwrap();
    };

    // A relative path: not where the scenario is (nor in the working
    // directory, which holds one of that name).
    std::os::unix::fs::symlink(fixture_agent("hang-agent"), root.join("agent")).unwrap();
    write("command = [\"./agent\"]");
    let out = run_in(root, "agentbad", &["run", "scenarios/s.toml"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    for needle in [
        "robot 3's program \"./agent\"",
        &format!("looked for in {}", folder.display()),
        "No such file",
    ] {
        assert!(err.contains(needle), "lacks {needle:?}: {err}");
    }

    // A bare name is looked for in PATH.
    write("command = [\"no-such-agent-program\", \"-v\"]");
    let out = run_in(root, "agentbad", &["run", "scenarios/s.toml"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(err.contains("\"no-such-agent-program\""), "{err}");
    assert!(err.contains("looked for in PATH"), "{err}");

    // One that starts and fails at connect is a start failure showing its
    // output, which its log keeps too.
    write(r#"command = ["sh", "-c", "echo 'agent: cannot connect' >&2; exit 7"]"#);
    let out = run_in(
        root,
        "agentbad",
        &["run", "scenarios/s.toml", "--out", "out"],
    );
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    let err = stderr(&out);
    for needle in [
        "sh 3 (pid",
        "exited with status 7",
        "before it was ready",
        "its command: sh -c",
        &format!("run in {}", folder.display()),
        "agent: cannot connect",
    ] {
        assert!(err.contains(needle), "lacks {needle:?}: {err}");
    }
    let log = read(&root.join("out/agents/3.log"));
    assert_eq!(log, "agent: cannot connect\n");
    assert!(!root.join("out/summary.json").exists());

    // Both forms, or neither: a bad scenario, nothing started.
    for (lines, key) in [
        (
            "command = [\"./agent\"]\nprogram = \"./agent\"",
            "agent[0].program",
        ),
        ("args = [\"-v\"]", "agent[0].command"),
        ("command = []", "agent[0].command"),
    ] {
        write(lines);
        let out = run_in(root, "agentbad", &["run", "scenarios/s.toml"]);
        assert_eq!(out.status.code(), Some(2), "{lines}: {}", stderr(&out));
        assert!(stderr(&out).contains(key), "{lines}: {}", stderr(&out));
    }
}

//! Robots written in Python (`python/swarm_agent`, `examples/python/`):
//! real Python processes on the PyPI iceoryx2 bindings, in real runs.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

use crate::campaigns::campaign_tag;
use crate::harness::{
    TempDir, assert_clean, command, deterministic_part, fixture_path, fresh_tag, json_of, stderr,
    swarm,
};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// The folder of the Python environment the tests use: $SWARM_PYTHON_ENV
/// (CI makes one with `pip install ./python`), else one this suite makes
/// once in its target folder with `pip install -e python` (needs PyPI).
/// Without it the tests fail: they are never skipped.
fn python_env() -> &'static Path {
    static ENV: OnceLock<PathBuf> = OnceLock::new();
    ENV.get_or_init(|| {
        if let Some(dir) = std::env::var_os("SWARM_PYTHON_ENV") {
            return PathBuf::from(dir);
        }
        let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join("python-env");
        std::fs::create_dir_all(&dir).unwrap();
        // One maker at a time, across the processes nextest runs.
        let lock = std::fs::File::create(dir.join(".lock")).unwrap();
        rustix::fs::flock(&lock, rustix::fs::FlockOperation::LockExclusive).unwrap();
        let stamp = dir.join(".installed");
        if !stamp.exists() {
            let run = |c: &mut Command| {
                let out = c.output().expect("python3 starts");
                assert!(
                    out.status.success(),
                    "making the Python environment failed ({c:?}): {}{}",
                    String::from_utf8_lossy(&out.stdout),
                    String::from_utf8_lossy(&out.stderr)
                );
            };
            run(Command::new("python3")
                .args(["-m", "venv", "--clear"])
                .arg(&dir));
            run(Command::new(dir.join("bin/pip"))
                .args(["install", "-q", "-e"])
                .arg(repo().join("python")));
            std::fs::write(&stamp, "").unwrap();
        }
        dir
    })
}

pub(crate) fn python() -> PathBuf {
    python_env().join("bin/python3")
}

/// `swarm` with the Python environment first on PATH, so that a scenario's
/// `command = ["python3", ...]` finds the package.
fn swarm_with_python(tag: &str, args: &[&str]) -> Command {
    with_python_on_path(swarm(tag, args))
}

pub(crate) fn with_python_on_path(mut c: Command) -> Command {
    let path = std::env::var_os("PATH").unwrap_or_default();
    let mut paths = vec![python_env().join("bin")];
    paths.extend(std::env::split_paths(&path));
    c.env("PATH", std::env::join_paths(paths).unwrap());
    c
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn the_python_package_passes_its_own_tests_against_this_binary() {
    let out = command(python())
        .args(["-m", "unittest", "discover", "-v", "-s"])
        .arg(repo().join("python/tests"))
        .env("SWARM_BIN", crate::harness::SWARM)
        .output()
        .unwrap();
    let text = stderr(&out);
    assert!(out.status.success(), "python tests failed:\n{text}");
    // The layout test ran and was not skipped.
    let layout = text
        .lines()
        .find(|l| l.starts_with("test_every_payload_has_the_rust_name_size_alignment_and_fields "))
        .unwrap_or_else(|| panic!("the layout test did not run:\n{text}"));
    assert!(layout.ends_with("... ok"), "{layout}");
    assert!(!text.contains("skipped"), "{text}");
}

#[test]
fn python_p_agents_give_the_same_trajectory_as_robot_agent() {
    let dir = TempDir::new("pyp");
    let (py, rs) = (dir.path().join("py"), dir.path().join("rs"));
    let example = repo().join("examples/python/all-p.toml");
    let tag = fresh_tag("pyp");
    // From another working directory: the agents' paths are the scenario's.
    let out = swarm_with_python(
        &tag,
        &[
            "run",
            example.to_str().unwrap(),
            "--out",
            py.to_str().unwrap(),
            "--json",
        ],
    )
    .current_dir(dir.path())
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_clean(&tag);
    let tag = fresh_tag("pyp");
    let reference = swarm(&tag, &["run", "--out", rs.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(reference.status.success(), "{}", stderr(&reference));
    assert_clean(&tag);
    assert_eq!(
        read(&py.join("trajectory.csv")),
        read(&rs.join("trajectory.csv"))
    );
    assert_eq!(
        read(&py.join("connectivity.csv")),
        read(&rs.join("connectivity.csv"))
    );
    let (a, b) = (json_of(&out), json_of(&reference));
    assert_eq!(a["success"], true);
    assert_eq!(a["alive"], 10);
    // Every agent kept its output, and left cleanly: nothing went wrong,
    // even at stop.
    for id in 2..=10 {
        let log = read(&py.join(format!("agents/{id}.log")));
        assert!(!log.contains("Traceback"), "agent {id}:\n{log}");
    }
    let mut a = deterministic_part(&a);
    let mut b = deterministic_part(&b);
    // The scenario differs (its agents), nothing else.
    a.as_object_mut().unwrap().remove("scenario");
    b.as_object_mut().unwrap().remove("scenario");
    assert_eq!(a, b);
}

fn campaign_text(agents: bool) -> String {
    let mut s = String::from(
        "name = \"pycampaign\"\nruns = 3\nseed = 11\n[base]\nrobots = 5\nmax_time_s = 120.0\n[grid]\n\"controller.kind\" = [\"P\"]\n",
    );
    if agents {
        let p = repo().join("examples/python/paper_p.py");
        for id in 2..=5 {
            s += &format!(
                "[[base.agent]]\nid = {id}\ncommand = [\"python3\", {:?}]\n",
                p.to_str().unwrap()
            );
        }
    }
    s
}

#[test]
fn a_campaign_of_python_agents_gives_the_runs_of_robot_agent() {
    let dir = TempDir::new("pycamp");
    let mut records = Vec::new();
    for agents in [true, false] {
        let file = dir.path().join(format!("c{agents}.toml"));
        std::fs::write(&file, campaign_text(agents)).unwrap();
        let out_dir = dir.path().join(format!("out{agents}"));
        let mut c = command(crate::harness::SWARM);
        c.args([
            "campaign",
            file.to_str().unwrap(),
            "--out",
            out_dir.to_str().unwrap(),
        ]);
        let out = with_python_on_path(c).output().unwrap();
        assert!(out.status.success(), "{}", stderr(&out));
        assert_clean(&campaign_tag(&stderr(&out)));
        let runs: Vec<serde_json::Value> = read(&out_dir.join("runs.jsonl"))
            .lines()
            .map(|l| {
                let v: serde_json::Value = serde_json::from_str(l).unwrap();
                deterministic_part(&v)
            })
            .collect();
        assert_eq!(runs.len(), 3);
        records.push(runs);
    }
    assert!(
        records[0].iter().all(|r| r["status"] == "completed"),
        "{:?}",
        records[0]
    );
    assert_eq!(records[0], records[1]);
}

/// A scenario of 6 robots where robot 3 runs `args` (a fixture) and the
/// others run robot-agent.
fn one_python_agent(dir: &Path, script: &str, args: &[&str], extra: &str) -> PathBuf {
    let mut command = vec![
        python().display().to_string(),
        fixture_path("python").join(script).display().to_string(),
    ];
    command.extend(args.iter().map(|s| s.to_string()));
    let file = dir.join("scenario.toml");
    std::fs::write(
        &file,
        format!(
            "robots = 6\nmax_time_s = 40.0\n{extra}\n[[agent]]\nid = 3\ncommand = {command:?}\n"
        ),
    )
    .unwrap();
    file
}

#[test]
fn a_python_agent_that_raises_mid_run_dies_alone_and_the_run_goes_on() {
    let dir = TempDir::new("pyraise");
    let file = one_python_agent(dir.path(), "raises.py", &["--raise-at", "5"], "");
    let out_dir = dir.path().join("out");
    let tag = fresh_tag("pyraise");
    let out = swarm(
        &tag,
        &[
            "run",
            file.to_str().unwrap(),
            "--json",
            "--out",
            out_dir.to_str().unwrap(),
        ],
    )
    .output()
    .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_clean(&tag);
    let summary = json_of(&out);
    let deaths = summary["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{deaths:?}");
    assert_eq!(deaths[0]["robot"], 3);
    assert_eq!(deaths[0]["cause"], "died");
    assert_eq!(summary["alive"], 5);
    // The traceback is kept, in the agent's log and on the terminal.
    let log = read(&out_dir.join("agents/3.log"));
    assert!(
        log.contains("ValueError: controller bug at tick 5"),
        "{log}"
    );
    assert!(
        stderr(&out).contains("controller bug at tick 5"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn a_python_agent_killed_by_a_scheduled_failure_is_recorded_and_nothing_is_left() {
    let dir = TempDir::new("pykill");
    let file = one_python_agent(
        dir.path(),
        "raises.py",
        &["--raise-at", "100000"],
        "[[failure]]\nat_s = 6.0\nkill = 3\n",
    );
    let tag = fresh_tag("pykill");
    let out = swarm(&tag, &["run", file.to_str().unwrap(), "--json"])
        .output()
        .unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    assert_clean(&tag);
    let summary = json_of(&out);
    let deaths = summary["deaths"].as_array().unwrap();
    assert_eq!(deaths.len(), 1, "{deaths:?}");
    assert_eq!(deaths[0]["robot"], 3);
    assert_eq!(deaths[0]["cause"], "scheduled");
    assert_eq!(deaths[0]["tick"], 6);
}

#[test]
fn a_python_agent_of_another_protocol_is_refused_at_connect_naming_the_mismatch() {
    let dir = TempDir::new("pyrefuse");
    let version = swarm_protocol::PROTOCOL_VERSION;
    let (older, theirs, ours) = (
        (version - 1).to_string(),
        format!("swarm-protocol = {}", version - 1),
        format!("swarm-protocol = {version}"),
    );
    let cases: [(Vec<&str>, Vec<&str>); 2] = [
        (
            vec!["--type-name", "swarm::Cmd"],
            vec![
                "swarm/robot/3/command",
                "'swarm::Cmd'",
                "'swarm::Command' (48 bytes, align 8)",
            ],
        ),
        (
            vec!["--version", &older],
            vec!["protocol version mismatch", &theirs, &ours],
        ),
    ];
    for (args, expected) in cases {
        let file = one_python_agent(dir.path(), "mismatched.py", &args, "");
        let tag = fresh_tag("pyrefuse");
        let out = swarm(&tag, &["run", file.to_str().unwrap()])
            .output()
            .unwrap();
        assert_clean(&tag);
        let text = stderr(&out);
        assert_eq!(out.status.code(), Some(3), "{text}");
        for e in expected {
            assert!(text.contains(e), "{e:?} not in:\n{text}");
        }
    }
}

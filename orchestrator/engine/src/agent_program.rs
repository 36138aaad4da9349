//! An `[[agent]]`'s program as the orchestrator starts it and speaks of it:
//! the label its output and errors go under, the environment the protocol
//! gives it, and, when it fails to start, which interpreter ran it.

use std::ffi::OsStr;
use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};

use swarm_protocol::Domain;
use swarm_results::{ControllerGroup, RanBy};

use crate::scenario::{Agent, Scenario};

/// The label of robot `id` run by `agent`, on the terminal and in errors:
/// its [`program_label`], then the id: `python3 agent.py 3`,
/// `hang-agent 3`, `sh 3` for `sh -c ...`.
pub fn label(agent: &Agent, id: u32) -> String {
    format!("{} {}", program_label(agent), id)
}

/// What `agent` runs, as its robots' labels and the summary name it: its
/// program's file name, then its first argument's when that is not an
/// option (an interpreter's script): `python3 agent.py`, `hang-agent`.
pub fn program_label(agent: &Agent) -> String {
    let file_name = |word: &Path| {
        word.file_name().map_or_else(
            || word.display().to_string(),
            |n| n.to_string_lossy().into_owned(),
        )
    };
    let mut words = vec![file_name(agent.program_name())];
    if let Some(script) = agent.own_args().first().filter(|a| !a.starts_with('-')) {
        words.push(file_name(Path::new(script)));
    }
    words.join(" ")
}

/// What ran each robot of `scenario`, for its summary: its `[[agent]]`'s
/// program, else robot-agent's controller (the anchor's static). Empty
/// without `[[agent]]`, where the summary's `controller` says it all.
pub fn controllers(scenario: &Scenario) -> Vec<ControllerGroup> {
    if scenario.agent.is_empty() {
        return Vec::new();
    }
    let (kind, anchor) = (scenario.controller.kind, scenario.dynamics.anchor);
    swarm_results::controllers::group(scenario.robots, |id| match scenario.agent_of(id) {
        Some(agent) => RanBy::Program(program_label(agent)),
        None => RanBy::RobotAgent(kind.of_robot(id, anchor)),
    })
}

/// The environment the protocol gives robot `id`'s `[[agent]]` (PROTOCOL.md
/// "Environment"), over the orchestrator's own; `swarm_bin` is the binary
/// running the run, for an agent to ask `swarm protocol --json`.
pub fn environment(
    domain: &Domain,
    robots: u32,
    id: u32,
    swarm_bin: &Path,
    agent: &Agent,
) -> Vec<(String, String)> {
    [
        ("SWARM_DOMAIN", domain.prefix().to_owned()),
        ("SWARM_ROOT", domain.root().display().to_string()),
        ("SWARM_ROBOTS", robots.to_string()),
        ("SWARM_ID", id.to_string()),
        (
            "SWARM_PROTOCOL_VERSION",
            swarm_protocol::PROTOCOL_VERSION.to_string(),
        ),
        ("SWARM_BIN", swarm_bin.display().to_string()),
        ("SWARM_PARAMS", agent.params_json()),
    ]
    .into_iter()
    .map(|(name, value)| (name.to_owned(), value))
    .collect()
}

/// Where a bare program `name` is found in `path` (a PATH value), as the
/// kernel's exec would find it from `dir` (a relative entry is taken from
/// there): the first executable file.
pub fn find_in_path(name: &Path, path: Option<&OsStr>, dir: &Path) -> Option<PathBuf> {
    std::env::split_paths(path?)
        .map(|entry| dir.join(entry).join(name))
        .find(|candidate| {
            candidate
                .metadata()
                .is_ok_and(|m| m.is_file() && m.permissions().mode() & 0o111 != 0)
        })
}

/// The interpreter a Python agent's program runs under, as the user would
/// look for it: the program itself when it is named `python...`, or the
/// interpreter its `#!` line names (`#!/usr/bin/env python3` is looked up
/// in PATH). Returns the name as given and the file it is, if found.
fn python_interpreter(agent: &Agent) -> Option<(String, Option<PathBuf>)> {
    let dir = agent.working_dir();
    let path = std::env::var_os("PATH");
    let resolve = |name: &Path| match name.components().count() {
        1 if !name.is_absolute() => find_in_path(name, path.as_deref(), &dir),
        _ => Some(dir.join(name)).filter(|p| p.is_file()),
    };
    let is_python = |name: &Path| {
        name.file_name()
            .is_some_and(|n| n.to_string_lossy().starts_with("python"))
    };
    let program = agent.program_name();
    if is_python(program) {
        let found = if program.to_string_lossy().contains('/') {
            Some(agent.resolved_program(&dir))
        } else {
            resolve(program)
        };
        return Some((program.display().to_string(), found));
    }
    // A script: its first line says what runs it.
    let script = std::fs::read(agent.resolved_program(&dir)).ok()?;
    let first = script.split(|&b| b == b'\n').next()?;
    let words: Vec<String> = String::from_utf8_lossy(first.strip_prefix(b"#!")?)
        .split_whitespace()
        .map(str::to_owned)
        .collect();
    let name = match words.first().map(Path::new) {
        Some(env) if env.file_name() == Some(OsStr::new("env")) => {
            words.iter().skip(1).find(|w| !w.starts_with('-'))?.clone()
        }
        Some(interpreter) => interpreter.display().to_string(),
        None => return None,
    };
    is_python(Path::new(&name)).then(|| {
        let found = resolve(Path::new(&name));
        (name, found)
    })
}

/// What a start failure of `agent` adds to its message, given its last
/// output: for a Python agent, which interpreter ran it, and when that
/// lacked a module, how to run one that has it. Empty for other programs.
pub fn start_failure_hint(agent: &Agent, output: &str) -> String {
    let Some((name, found)) = python_interpreter(agent) else {
        return String::new();
    };
    let which = match &found {
        Some(file) if file.as_os_str() != OsStr::new(&name) => {
            format!("{name} is {}", file.display())
        }
        Some(_) => format!("the interpreter is {name}"),
        None => format!("{name} was not found (PATH: {})", path_shown()),
    };
    let Some(module) = missing_module(output) else {
        return which;
    };
    if module == "swarm_agent" || module == "iceoryx2" {
        format!(
            "{which}, which has no module {module:?}: run swarm with the virtual environment that has \
             the package activated (`. .venv/bin/activate`), or name that environment's python3 in \
             the command (`command = [\".venv/bin/python3\", ...]`, relative to the scenario's folder), \
             or install the package into this interpreter: `pip install ./python` from the swarm \
             repository (README \"Write your own agent\")"
        )
    } else {
        format!(
            "{which}, which has no module {module:?}: install it into that interpreter, or run one that has it"
        )
    }
}

/// PATH as the agent got it, for a message.
fn path_shown() -> String {
    std::env::var_os("PATH").map_or_else(|| "unset".into(), |p| p.to_string_lossy().into_owned())
}

/// The module a Python traceback says is missing
/// (`ModuleNotFoundError: No module named 'swarm_agent'`; the top-level
/// package of a dotted name).
fn missing_module(output: &str) -> Option<String> {
    let (_, rest) = output.rsplit_once("No module named '")?;
    let name = rest.split('\'').next()?;
    Some(name.split('.').next().unwrap_or(name).to_owned())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn agent(command: &[&str]) -> Agent {
        Agent {
            id: Some(3),
            robots: None,
            command: Some(command.iter().map(|w| w.to_string()).collect()),
            program: None,
            args: Vec::new(),
            folder: None,
            params: toml::Table::new(),
            dir: PathBuf::new(),
        }
    }

    #[test]
    fn an_agent_is_labelled_by_its_program_its_script_and_its_id() {
        assert_eq!(
            label(&agent(&["python3", "agent.py", "--gain", "2"]), 3),
            "python3 agent.py 3"
        );
        assert_eq!(
            label(&agent(&[".venv/bin/python3", "bots/p.py"]), 3),
            "python3 p.py 3"
        );
        assert_eq!(
            label(&agent(&["./hang-agent", "--forever"]), 3),
            "hang-agent 3"
        );
        assert_eq!(label(&agent(&["sh", "-c", "exec ./a", "a"]), 3), "sh 3");
    }

    #[test]
    fn a_summary_names_each_robots_program_or_robot_agents_kind() {
        let plain = crate::scenario::from_toml_str("robots = 4\n").unwrap();
        assert!(controllers(&plain).is_empty());
        let s = crate::scenario::from_toml_str(
            "robots = 6\n[controller]\nkind = \"R\"\n\
             [[agent]]\nid = 2\ncommand = [\"python3\", \"flock.py\", \"--k\", \"3\"]\n\
             [[agent]]\nid = 5\ncommand = [\".venv/bin/python3\", \"bots/flock.py\"]\n\
             [[agent]]\nid = 6\nprogram = \"./hang-agent\"\n",
        )
        .unwrap();
        let groups = controllers(&s);
        let shown: Vec<(RanBy, &[u32])> = groups
            .iter()
            .map(|g| (g.ran_by.clone(), &g.robots[..]))
            .collect();
        let program = |label: &str| RanBy::Program(label.into());
        assert_eq!(
            shown,
            [
                (
                    RanBy::RobotAgent(swarm_model::ControllerKind::Static),
                    &[1][..]
                ),
                (program("python3 flock.py"), &[2, 5]),
                (RanBy::RobotAgent(swarm_model::ControllerKind::R), &[3, 4]),
                (program("hang-agent"), &[6]),
            ]
        );
    }

    #[test]
    fn a_missing_module_is_read_from_the_traceback() {
        let traceback = "Traceback (most recent call last):\n  File \"a.py\", line 1\n\
                         ModuleNotFoundError: No module named 'swarm_agent.controllers'\n";
        assert_eq!(missing_module(traceback).as_deref(), Some("swarm_agent"));
        assert_eq!(missing_module("ImportError: cannot import name 'x'"), None);
    }

    #[test]
    fn a_program_is_found_in_path_as_exec_finds_it() {
        let dir = tempfile::tempdir().unwrap();
        let (first, second) = (dir.path().join("a"), dir.path().join("b"));
        std::fs::create_dir_all(&first).unwrap();
        std::fs::create_dir_all(&second).unwrap();
        // Not executable in the first folder, executable in the second.
        std::fs::write(first.join("tool"), "").unwrap();
        std::fs::write(second.join("tool"), "").unwrap();
        std::fs::set_permissions(second.join("tool"), std::fs::Permissions::from_mode(0o755))
            .unwrap();
        let path = std::env::join_paths([&first, &second]).unwrap();
        assert_eq!(
            find_in_path(Path::new("tool"), Some(&path), Path::new("/")),
            Some(second.join("tool"))
        );
        assert_eq!(
            find_in_path(Path::new("nope"), Some(&path), Path::new("/")),
            None
        );
        // A relative entry is the program's folder's.
        assert_eq!(
            find_in_path(Path::new("tool"), Some(OsStr::new("b")), dir.path()),
            Some(second.join("tool"))
        );
    }

    #[test]
    fn a_python_script_names_its_interpreter_and_the_way_to_the_package() {
        let dir = tempfile::tempdir().unwrap();
        let script = dir.path().join("agent.py");
        std::fs::write(
            &script,
            "#!/usr/bin/env -S python3 -u\nimport swarm_agent\n",
        )
        .unwrap();
        let mut a = agent(&["./agent.py"]);
        a.dir = dir.path().to_path_buf();
        let hint = start_failure_hint(&a, "ModuleNotFoundError: No module named 'swarm_agent'");
        assert!(hint.starts_with("python3 "), "{hint}");
        assert!(hint.contains("pip install ./python"), "{hint}");
        assert!(hint.contains(".venv/bin/activate"), "{hint}");
        // Not Python: nothing to add.
        std::fs::write(&script, "#!/bin/sh\nexit 1\n").unwrap();
        assert_eq!(start_failure_hint(&a, "No module named 'x'"), "");
    }
}

//! Hand-picked robot programs (`[[agent]]`): their typed form, where they
//! run and what they start, and their validation.

use std::os::unix::ffi::OsStrExt;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use super::error::invalid;

/// A robot run by another program than `robot-agent` (`[[agent]]`):
/// `command = ["python3", "agent.py", "--flag"]` (the program, then its
/// arguments), or `program` and `args`, which mean `command = [program,
/// args...]`. The protocol's arguments (`--domain D --root R --robots N
/// --id I`) are appended after them, and given in `SWARM_*` environment
/// variables too. The program runs in [`Agent::dir`]; a relative path to it
/// (one with a '/') is taken from there, a bare name is looked up in PATH.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agent {
    pub id: u32,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub command: Option<Vec<String>>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub program: Option<PathBuf>,
    /// Only with `program`.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub args: Vec<String>,
    /// The key `folder`: the folder to run in instead of the scenario
    /// file's, relative to that one unless absolute. A run's
    /// `scenario.toml` gives it absolute, so the agent runs where it ran.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub folder: Option<PathBuf>,
    /// The folder the agent runs in: its `folder`, or the folder of the
    /// scenario file that names it (for a scenario given without a file,
    /// or an `agent` set by `--set`, the orchestrator's working directory):
    /// the program's working directory, and where a relative path to it is
    /// found. Not a key: set when the scenario is loaded
    /// ([`Scenario::set_agent_dir`]); empty, the orchestrator's working
    /// directory.
    ///
    /// [`Scenario::set_agent_dir`]: super::Scenario::set_agent_dir
    #[serde(skip)]
    pub dir: PathBuf,
}

impl Agent {
    /// The program as the scenario names it: `command`'s first element, or
    /// `program`.
    pub fn program_name(&self) -> &Path {
        match (&self.command, &self.program) {
            (Some(command), _) => command.first().map_or(Path::new(""), Path::new),
            (None, Some(program)) => program,
            (None, None) => Path::new(""),
        }
    }

    /// The program's own arguments, before the protocol's.
    pub fn own_args(&self) -> &[String] {
        match &self.command {
            Some(command) => command.get(1..).unwrap_or_default(),
            None => &self.args,
        }
    }

    /// The folder the program runs in: [`dir`](Self::dir), or the
    /// orchestrator's working directory if it is empty.
    pub fn working_dir(&self) -> PathBuf {
        if self.dir.as_os_str().is_empty() {
            std::env::current_dir().unwrap_or_default()
        } else {
            self.dir.clone()
        }
    }

    /// What to start, for a program run in `dir`: a relative path (a name
    /// with a '/') joined to `dir` (by the orchestrator, not left to the
    /// child's working directory), an absolute one as it is, a bare name
    /// as it is (looked up in PATH).
    pub fn resolved_program(&self, dir: &Path) -> PathBuf {
        let program = self.program_name();
        if program.is_absolute() || !has_slash(program) {
            return program.to_path_buf();
        }
        // `./agent` in /a/b is /a/b/agent (components drop inner `.`s).
        program
            .components()
            .filter(|c| *c != Component::CurDir)
            .fold(dir.to_path_buf(), |path, c| path.join(c))
    }

    /// The program and its own arguments as a user would type them, for
    /// messages.
    pub fn shown_command(&self) -> String {
        std::iter::once(self.program_name().display().to_string())
            .chain(self.own_args().iter().cloned())
            .map(|word| {
                if word.is_empty() || word.contains(char::is_whitespace) {
                    format!("{word:?}")
                } else {
                    word
                }
            })
            .collect::<Vec<_>>()
            .join(" ")
    }
}

/// Whether a program name is a path (has a '/'), not a name to look up in
/// PATH.
fn has_slash(program: &Path) -> bool {
    program.as_os_str().as_bytes().contains(&b'/')
}

/// Checks `[[agent]]` in a run of `n` robots.
pub(super) fn validate_agents(agents: &[Agent], n: u32) -> Result<(), ScenarioError> {
    for (i, a) in agents.iter().enumerate() {
        if !(1..=n).contains(&a.id) {
            return Err(invalid(
                &format!("agent[{i}].id"),
                a.id,
                format!("no such robot: ids are 1..={n}"),
            ));
        }
        if agents[..i].iter().any(|b| b.id == a.id) {
            return Err(invalid(
                &format!("agent[{i}].id"),
                a.id,
                "duplicate: another [[agent]] runs this robot",
            ));
        }
        let key = |field: &str| format!("agent[{i}].{field}");
        match (&a.command, &a.program) {
            (Some(command), Some(program)) => {
                return Err(invalid(
                    &key("program"),
                    format!("{:?}", program.display().to_string()),
                    format!(
                        "give `command` or `program` (with `args`), not both: `command = {command:?}` names the program already"
                    ),
                ));
            }
            (None, None) => {
                return Err(invalid(
                    &key("command"),
                    "(missing)",
                    "an [[agent]] needs its program: give `command = [\"program\", \"arg\", ...]`, or `program` (and `args`)",
                ));
            }
            (Some(command), None) => {
                if command.first().is_none_or(String::is_empty) {
                    return Err(invalid(
                        &key("command"),
                        format!("{command:?}"),
                        "its first element must name a program",
                    ));
                }
                if !a.args.is_empty() {
                    return Err(invalid(
                        &key("args"),
                        format!("{:?}", a.args),
                        "`args` goes with `program`: with `command`, put the arguments in it",
                    ));
                }
            }
            (None, Some(program)) => {
                if program.as_os_str().is_empty() {
                    return Err(invalid(&key("program"), "\"\"", "must name a program"));
                }
            }
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use super::Agent;
    use crate::scenario::{folder_of, from_toml_str, load};

    fn strings(items: &[&str]) -> Vec<String> {
        items.iter().map(|s| s.to_string()).collect()
    }

    #[test]
    fn command_and_program_with_args_are_the_same_agent() {
        let command =
            from_toml_str("[[agent]]\nid = 3\ncommand = [\"python3\", \"agent.py\", \"--flag\"]\n")
                .expect("valid");
        let program = from_toml_str(
            "[[agent]]\nid = 3\nprogram = \"python3\"\nargs = [\"agent.py\", \"--flag\"]\n",
        )
        .expect("valid");
        for scenario in [&command, &program] {
            let agent = &scenario.agent[0];
            assert_eq!(agent.program_name(), Path::new("python3"));
            assert_eq!(agent.own_args(), strings(&["agent.py", "--flag"]));
            assert_eq!(agent.shown_command(), "python3 agent.py --flag");
        }
        let bare = from_toml_str("[[agent]]\nid = 3\ncommand = [\"./a b\", \"\"]\n").unwrap();
        assert!(bare.agent[0].own_args() == [String::new()]);
        assert_eq!(bare.agent[0].shown_command(), "\"./a b\" \"\"");
        let alone = from_toml_str("[[agent]]\nid = 3\nprogram = \"x\"\n").unwrap();
        assert!(alone.agent[0].own_args().is_empty());
    }

    #[test]
    fn an_agent_serializes_as_it_was_written_and_reads_back_equal() {
        for text in [
            "[[agent]]\nid = 3\ncommand = [\"./agent\", \"-v\"]\n",
            "[[agent]]\nid = 3\nprogram = \"agent\"\nargs = [\"-v\"]\n",
            "[[agent]]\nid = 3\nprogram = \"agent\"\n",
        ] {
            let scenario = from_toml_str(text).expect(text);
            let written = toml::to_string(&scenario.agent[0]).unwrap();
            let body = text.trim_start_matches("[[agent]]\n");
            assert_eq!(written, body, "{text}");
            let again = from_toml_str(&toml::to_string(&scenario).unwrap()).unwrap();
            assert_eq!(again, scenario);
        }
        // Not a key: the folder never reaches a written scenario.
        let mut scenario = from_toml_str("[[agent]]\nid = 3\ncommand = [\"a\"]\n").unwrap();
        scenario.set_agent_dir(Path::new("/somewhere/else"));
        let json = serde_json::to_string(&scenario).unwrap();
        assert!(!json.contains("somewhere"), "{json}");
    }

    #[test]
    fn a_program_is_resolved_against_the_agents_folder() {
        let agent = |program: &str| Agent {
            id: 1,
            command: Some(vec![program.to_owned()]),
            program: None,
            args: Vec::new(),
            folder: None,
            dir: PathBuf::from("/scenarios/mine"),
        };
        let cases = [
            ("./agent", "/scenarios/mine/agent"),
            ("bin/agent", "/scenarios/mine/bin/agent"),
            ("../bin/./agent", "/scenarios/mine/../bin/agent"),
            ("/opt/agent", "/opt/agent"),
            // A bare name is looked up in PATH.
            ("python3", "python3"),
        ];
        for (program, expected) in cases {
            let a = agent(program);
            assert_eq!(
                a.resolved_program(&a.working_dir()),
                Path::new(expected),
                "{program}"
            );
        }
        let mut here = agent("./agent");
        here.dir = PathBuf::new();
        let cwd = std::env::current_dir().unwrap();
        assert_eq!(here.working_dir(), cwd);
        assert_eq!(
            here.resolved_program(&here.working_dir()),
            cwd.join("agent")
        );
    }

    #[test]
    fn agents_run_in_the_folder_of_the_file_that_names_them() {
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("sub");
        std::fs::create_dir(&sub).unwrap();
        let file = sub.join("s.toml");
        std::fs::write(&file, "[[agent]]\nid = 3\ncommand = [\"./agent\"]\n").unwrap();
        let folder = sub.canonicalize().unwrap();
        assert_eq!(folder_of(&file), folder);
        assert_eq!(folder_of(&sub.join("no-such.toml")), folder);

        let scenario = load(Some(&file), &strings(&["robots=4"]), None).unwrap();
        assert_eq!(scenario.agent[0].dir, folder);
        assert_eq!(
            scenario.agent[0].resolved_program(&scenario.agent[0].working_dir()),
            folder.join("agent")
        );
        // Agents given on the command line run in the working directory.
        let cwd = std::env::current_dir().unwrap();
        let sets = strings(&["agent=[{id = 2, command = [\"./other\"]}]"]);
        let scenario = load(Some(&file), &sets, None).unwrap();
        assert_eq!(scenario.agent[0].id, 2);
        assert_eq!(scenario.agent[0].dir, cwd);
        let scenario = load(None, &sets, None).unwrap();
        assert_eq!(scenario.agent[0].dir, cwd);
        // An error names the key, whatever the form.
        let sets = strings(&["agent=[{id = 2}]"]);
        let err = load(Some(&file), &sets, None).unwrap_err().to_string();
        assert!(err.contains("agent[0].command"), "{err}");
    }

    #[test]
    fn agents_are_validated_naming_the_key() {
        // (scenario text, text the error must contain)
        let cases = [
            ("[[agent]]\nid = 0\nprogram = \"x\"\n", "agent[0].id"),
            (
                "[[agent]]\nid = 2\nprogram = \"x\"\n[[agent]]\nid = 2\nprogram = \"y\"\n",
                "agent[1].id",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nprogram = \"b\"\n",
                "agent[0].program",
            ),
            ("[[agent]]\nid = 2\n", "agent[0].command"),
            ("[[agent]]\nid = 2\nargs = [\"x\"]\n", "agent[0].command"),
            ("[[agent]]\nid = 2\ncommand = []\n", "agent[0].command"),
            ("[[agent]]\nid = 2\ncommand = [\"\"]\n", "agent[0].command"),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nargs = [\"x\"]\n",
                "agent[0].args",
            ),
            ("[[agent]]\nid = 2\nprogram = \"\"\n", "agent[0].program"),
            (
                "[[agent]]\nid = 2\nprogram = \"a\"\n[[agent]]\nid = 3\n",
                "agent[1].command",
            ),
            ("[[agent]]\nid = 2\ncommand = \"a b\"\n", "command"),
        ];
        for (text, needle) in cases {
            let err = from_toml_str(text).expect_err(text).to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }
}

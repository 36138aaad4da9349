//! Hand-picked robot programs (`[[agent]]`): their typed form, the robots
//! each runs and the one lookup of a robot's, where they run and what they
//! start, their parameters, and their validation.

use std::os::unix::ffi::OsStrExt;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};
use toml::{Table, Value};

use super::ScenarioError;
use super::error::invalid;
use super::robot_ids::{self, Claims, RobotIds};

/// Most parameters of one `[[agent]]`.
pub const MAX_PARAMS: usize = 64;
/// The longest parameter name, in bytes.
pub const MAX_PARAM_NAME: usize = 64;
/// The longest string parameter, in bytes: with [`MAX_PARAMS`] and
/// [`MAX_PARAM_NAME`], `SWARM_PARAMS` stays far below the 128 KiB Linux
/// allows one environment variable.
pub const MAX_PARAM_STRING: usize = 1024;

/// A program run instead of `robot-agent` (`[[agent]]`) by one robot (`id =
/// 3`) or many (`robots = ["2-30", 35]`, ids and ranges as `[[host]]`
/// takes them; each robot its own process): `command = ["python3",
/// "agent.py", "--flag"]` (the program, then its arguments), or `program`
/// and `args`, which mean `command = [program, args...]`. The protocol's
/// arguments (`--domain D --root R --robots N --id I`) are appended after
/// them, and given in `SWARM_*` environment variables too, with `params`
/// as the JSON object `SWARM_PARAMS`. The program runs in [`Agent::dir`];
/// a relative path to it (one with a '/') is taken from there, a bare name
/// is looked up in PATH.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agent {
    /// The one robot it runs; or `robots`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub id: Option<u32>,
    /// The robots it runs, ids and ranges; or `id`. Kept as written, so a
    /// run's `scenario.toml` says it as the file did.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robots: Option<Vec<RobotIds>>,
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
    /// The controller's parameters (`params = { gain = 2.0, k = 3 }`):
    /// numbers, strings and booleans (checked in validation), in the order
    /// written; the program gets them as one JSON object, `SWARM_PARAMS`.
    #[serde(default, skip_serializing_if = "Table::is_empty")]
    pub params: Table,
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

/// The `[[agent]]` that runs robot `id`, if any: the one lookup every
/// part of a run goes through (spawning and replacing, logs, labels,
/// hosts). Robots none names run robot-agent.
pub fn agent_of(agents: &[Agent], id: u32) -> Option<&Agent> {
    agents.iter().find(|a| a.runs(id))
}

impl Agent {
    /// Whether this declaration runs robot `id`.
    pub fn runs(&self, id: u32) -> bool {
        match (self.id, &self.robots) {
            (Some(one), _) => one == id,
            (None, Some(list)) => robot_ids::names(list, id),
            (None, None) => false,
        }
    }

    /// The robots this declaration runs, in id order (valid once validated).
    pub fn robot_ids(&self) -> Vec<u32> {
        match (self.id, &self.robots) {
            (Some(one), _) => vec![one],
            (None, Some(list)) => robot_ids::ids_of(list),
            (None, None) => Vec::new(),
        }
    }

    /// The parameters as the program gets them in `SWARM_PARAMS`: one JSON
    /// object, in the order written (`{}` when none).
    pub fn params_json(&self) -> String {
        serde_json::to_string(&self.params).expect("a table of plain values serializes to JSON")
    }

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
    let mut claims = Claims::new(n);
    // The key a declaration names its robots by, for messages.
    let robots_key = |a: &Agent, i: usize| match a.id {
        Some(_) => format!("agent[{i}].id"),
        None => format!("agent[{i}].robots"),
    };
    for (i, a) in agents.iter().enumerate() {
        let key = |field: &str| format!("agent[{i}].{field}");
        let entries = match (a.id, &a.robots) {
            (Some(id), Some(list)) => {
                return Err(invalid(
                    &key("robots"),
                    shown_list(list),
                    format!(
                        "give `id` (one robot) or `robots` (ids and ranges), not both: `id = {id}` names its robot already"
                    ),
                ));
            }
            (None, None) => {
                return Err(invalid(
                    &key("id"),
                    "(missing)",
                    "an [[agent]] names its robots: `id = 3`, or `robots = [\"2-30\", 35]`",
                ));
            }
            (Some(id), None) => vec![RobotIds::One(id)],
            (None, Some(list)) if list.is_empty() => {
                return Err(invalid(
                    &key("robots"),
                    "[]",
                    "names no robot: name its robots or leave the [[agent]] out",
                ));
            }
            (None, Some(list)) => list.clone(),
        };
        let this = robots_key(a, i);
        for entry in &entries {
            claims.claim(&this, entry, i, "", |id, j| {
                format!(
                    "robot {id} is also in {}: one [[agent]] per robot",
                    robots_key(&agents[j], j)
                )
            })?;
        }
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
        check_params(&key("params"), &a.params)?;
    }
    Ok(())
}

/// A list of robots as written in TOML, for messages.
fn shown_list(list: &[RobotIds]) -> String {
    let items: Vec<String> = list.iter().map(ToString::to_string).collect();
    format!("[{}]", items.join(", "))
}

/// Checks an agent's parameters (at `key`, e.g. `agent[0].params`): at
/// most [`MAX_PARAMS`], each named by 1 to [`MAX_PARAM_NAME`] letters,
/// digits, '_' or '-' (a bare TOML key, so `--set agent.0.params.NAME=V`
/// reaches every one), each a finite number, a string of at most
/// [`MAX_PARAM_STRING`] bytes, or a boolean. A host checks what it is sent
/// with it too.
pub fn check_params(key: &str, params: &Table) -> Result<(), ScenarioError> {
    if params.len() > MAX_PARAMS {
        return Err(invalid(
            key,
            format!("({} parameters)", params.len()),
            format!("at most {MAX_PARAMS} parameters"),
        ));
    }
    for (name, value) in params {
        let key = format!("{key}.{name}");
        let named = !name.is_empty()
            && name.len() <= MAX_PARAM_NAME
            && name
                .bytes()
                .all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if !named {
            return Err(invalid(
                &key,
                value,
                format!(
                    "a parameter's name is 1 to {MAX_PARAM_NAME} letters, digits, '_' or '-' (a bare TOML key)"
                ),
            ));
        }
        let refusal = match value {
            Value::Integer(_) | Value::Boolean(_) => None,
            Value::Float(f) if f.is_finite() => None,
            Value::Float(_) => Some("must be finite: JSON has no NaN or infinity".to_string()),
            Value::String(s) if s.len() <= MAX_PARAM_STRING => None,
            Value::String(s) => Some(format!(
                "a string parameter has at most {MAX_PARAM_STRING} bytes (this one {})",
                s.len()
            )),
            Value::Array(_) | Value::Table(_) | Value::Datetime(_) => Some(format!(
                "a parameter is a number, a string or a boolean, not {}",
                match value {
                    Value::Array(_) => "an array",
                    Value::Table(_) => "a table",
                    _ => "a date or time",
                }
            )),
        };
        if let Some(reason) = refusal {
            return Err(invalid(&key, value, reason));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::path::{Path, PathBuf};

    use super::{Agent, MAX_PARAM_NAME, MAX_PARAM_STRING, MAX_PARAMS};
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
            "[[agent]]\nrobots = [\"2-4\", 7]\ncommand = [\"a\"]\n",
        ] {
            let scenario = from_toml_str(text).expect(text);
            let written = toml::to_string(&scenario.agent[0]).unwrap();
            let body = text.trim_start_matches("[[agent]]\n");
            assert_eq!(written, body, "{text}");
            let again = from_toml_str(&toml::to_string(&scenario).unwrap()).unwrap();
            assert_eq!(again, scenario);
        }
        // Parameters, in a scenario's own table, in the order written.
        let text = "[[agent]]\nid = 3\ncommand = [\"a\"]\n\n[agent.params]\ngain = 2.0\nk = 3\nmode = \"x\"\non = true\n";
        let scenario = from_toml_str(text).expect(text);
        let written = toml::to_string(&scenario).unwrap();
        assert!(written.contains(text), "{written}");
        assert_eq!(from_toml_str(&written).unwrap(), scenario);
        // Not a key: the folder never reaches a written scenario.
        let mut scenario = from_toml_str("[[agent]]\nid = 3\ncommand = [\"a\"]\n").unwrap();
        scenario.set_agent_dir(Path::new("/somewhere/else"));
        let json = serde_json::to_string(&scenario).unwrap();
        assert!(!json.contains("somewhere"), "{json}");
    }

    #[test]
    fn a_program_is_resolved_against_the_agents_folder() {
        let agent = |program: &str| Agent {
            id: Some(1),
            robots: None,
            command: Some(vec![program.to_owned()]),
            program: None,
            args: Vec::new(),
            folder: None,
            params: toml::Table::new(),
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
        assert_eq!(scenario.agent[0].id, Some(2));
        assert_eq!(scenario.agent[0].dir, cwd);
        let scenario = load(None, &sets, None).unwrap();
        assert_eq!(scenario.agent[0].dir, cwd);
        // An error names the key, whatever the form.
        let sets = strings(&["agent=[{id = 2}]"]);
        let err = load(Some(&file), &sets, None).unwrap_err().to_string();
        assert!(err.contains("agent[0].command"), "{err}");
    }

    #[test]
    fn one_declaration_runs_many_robots_and_one_lookup_finds_each_robots() {
        let scenario = from_toml_str(
            "robots = 40\n[[agent]]\nrobots = [\"2-30\", 35]\ncommand = [\"a\"]\n\
             [[agent]]\nid = 31\ncommand = [\"b\"]\n",
        )
        .expect("valid");
        let wide = &scenario.agent[0];
        assert_eq!(wide.robot_ids().len(), 30);
        assert_eq!(wide.robot_ids()[..3], [2, 3, 4]);
        assert_eq!(wide.robot_ids().last(), Some(&35));
        let program = |id| scenario.agent_of(id).map(|a| a.shown_command());
        assert_eq!(program(2).as_deref(), Some("a"));
        assert_eq!(program(30).as_deref(), Some("a"));
        assert_eq!(program(35).as_deref(), Some("a"));
        assert_eq!(program(31).as_deref(), Some("b"));
        for robot_agent in [1, 32, 34, 36, 40] {
            assert_eq!(program(robot_agent), None, "{robot_agent}");
        }
    }

    #[test]
    fn params_reach_the_program_as_one_json_object_in_order() {
        let scenario = from_toml_str(
            "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { gain = 2.0, k = 3, name = \"flock \\\"x\\\"\", on = false, big = 1e300 }\n",
        )
        .expect("valid");
        assert_eq!(
            scenario.agent[0].params_json(),
            r#"{"gain":2.0,"k":3,"name":"flock \"x\"","on":false,"big":1e+300}"#
        );
        let none = from_toml_str("[[agent]]\nid = 2\ncommand = [\"a\"]\n").unwrap();
        assert_eq!(none.agent[0].params_json(), "{}");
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
            // Robots: both forms, neither, none, out of range, overlaps
            // (naming both declarations), bad ranges.
            (
                "[[agent]]\nid = 2\nrobots = [3]\ncommand = [\"a\"]\n",
                "agent[0].robots = [3]: give `id` (one robot) or `robots`",
            ),
            ("[[agent]]\ncommand = [\"a\"]\n", "agent[0].id = (missing)"),
            (
                "[[agent]]\nrobots = []\ncommand = [\"a\"]\n",
                "agent[0].robots = []: names no robot",
            ),
            (
                "[[agent]]\nrobots = [\"8-11\"]\ncommand = [\"a\"]\n",
                "agent[0].robots = \"8-11\": no such robot: ids are 1..=10",
            ),
            (
                "[[agent]]\nrobots = [0]\ncommand = [\"a\"]\n",
                "agent[0].robots = 0: no such robot",
            ),
            (
                "[[agent]]\nrobots = [\"5-3\"]\ncommand = [\"a\"]\n",
                "agent[0].robots = \"5-3\": the range runs backwards",
            ),
            (
                "[[agent]]\nrobots = [\"2-9\"]\ncommand = [\"a\"]\n[[agent]]\nrobots = [10, \"6-7\"]\ncommand = [\"b\"]\n",
                "agent[1].robots = \"6-7\": robot 6 is also in agent[0].robots",
            ),
            (
                "[[agent]]\nrobots = [\"2-9\"]\ncommand = [\"a\"]\n[[agent]]\nid = 7\ncommand = [\"b\"]\n",
                "agent[1].id = 7: robot 7 is also in agent[0].robots",
            ),
            (
                "[[agent]]\nid = 7\ncommand = [\"a\"]\n[[agent]]\nrobots = [\"2-9\"]\ncommand = [\"b\"]\n",
                "agent[1].robots = \"2-9\": robot 7 is also in agent[0].id",
            ),
            (
                "[[agent]]\nrobots = [\"x\"]\ncommand = [\"a\"]\n",
                "agent[0].robots = \"x\"",
            ),
            ("[[agent]]\nrobots = [1.5]\ncommand = [\"a\"]\n", "robots"),
            // Params: only numbers, strings and booleans, bounded.
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { k = [1, 2] }\n",
                "agent[0].params.k = [1, 2]: a parameter is a number, a string or a boolean, not an array",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { k = { a = 1 } }\n",
                "agent[0].params.k",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { when = 1979-05-27 }\n",
                "agent[0].params.when = 1979-05-27: a parameter is a number, a string or a boolean, not a date",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { g = nan }\n",
                "agent[0].params.g = nan: must be finite",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { g = -inf }\n",
                "agent[0].params.g",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { \"a.b\" = 1 }\n",
                "agent[0].params.a.b = 1: a parameter's name is 1 to 64",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = { \"\" = 1 }\n",
                "agent[0].params. = 1",
            ),
            (
                "[[agent]]\nid = 2\ncommand = [\"a\"]\nparams = 3\n",
                "params",
            ),
        ];
        for (text, needle) in cases {
            let err = from_toml_str(text).expect_err(text).to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
        // The bounds, at and past them.
        let with = |params: String| {
            from_toml_str(&format!(
                "[[agent]]\nid = 2\ncommand = [\"a\"]\n[agent.params]\n{params}"
            ))
        };
        let many = |n: usize| (0..n).map(|i| format!("p{i} = {i}\n")).collect::<String>();
        with(many(MAX_PARAMS)).expect("the most parameters");
        let err = with(many(MAX_PARAMS + 1)).unwrap_err().to_string();
        assert!(
            err.contains("agent[0].params = (65 parameters): at most 64"),
            "{err}"
        );
        let name = "n".repeat(MAX_PARAM_NAME);
        with(format!("{name} = 1\n")).expect("the longest name");
        let err = with(format!("{name}x = 1\n")).unwrap_err().to_string();
        assert!(err.contains(&format!("agent[0].params.{name}x")), "{err}");
        let long = "s".repeat(MAX_PARAM_STRING);
        with(format!("s = \"{long}\"\n")).expect("the longest string");
        let err = with(format!("s = \"{long}s\"\n")).unwrap_err().to_string();
        assert!(
            err.contains("agent[0].params.s") && err.contains("1025"),
            "{err}"
        );
    }
}

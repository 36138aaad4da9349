//! The scenario's failure schedule (`[[failure]]`), its jams (`[[jam]]`)
//! and hand-picked robot programs (`[[agent]]`): their typed form and
//! validation.

use std::os::unix::ffi::OsStrExt;
use std::path::{Component, Path, PathBuf};

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use super::error::{ensure, invalid};

/// `kill = 7`, `kill = "cut-vertex"`, `kill = "random"`,
/// `kill = "max-degree"` or `kill = "area"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Kill {
    Robot(u32),
    Named(String),
}

/// The words `kill` takes besides a robot id.
pub const KILL_WORDS: [&str; 4] = ["cut-vertex", "random", "max-degree", "area"];

/// One scheduled failure: at `at_s`, kill a robot (or several).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Failure {
    /// When, in seconds; the kill takes effect at the start of tick
    /// round(at_s / dt_s).
    pub at_s: f64,
    /// With `until_s`, the time is drawn uniformly in [at_s, until_s] from
    /// the run's seed (a random moment, the same for the same seed).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub until_s: Option<f64>,
    pub kill: Kill,
    /// How many robots, for `kill = "random"` (default 1) and for a
    /// repeated cut-vertex adversary (required).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u32>,
    /// For `kill = "cut-vertex"`: `"random"` kills a random robot when no
    /// robot splits the graph; `"none"` (the default) kills nobody.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<String>,
    /// For `kill = "cut-vertex"`: true makes it an adversary that, from
    /// `at_s` on, destroys a cut vertex at every tick where one exists,
    /// until it has destroyed `count` robots.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub repeat: Option<bool>,
    /// For `kill = "area"`: the sphere's radius (km).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radius_km: Option<f64>,
    /// For `kill = "area"`: the sphere's centre (km), inside the workspace.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center_km: Option<[f64; 3]>,
    /// For `kill = "area"`, instead of `center_km`: `"random-robot"`
    /// centres it on a live robot drawn from the seed at that tick.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center: Option<String>,
}

impl Failure {
    pub fn is(&self, word: &str) -> bool {
        matches!(&self.kill, Kill::Named(k) if k == word)
    }

    /// A cut-vertex kill with `repeat = true`.
    pub fn is_adversary(&self) -> bool {
        self.is("cut-vertex") && self.repeat == Some(true)
    }
}

/// A jam (`[[jam]]`): from `at_s` up to `until_s`, a live robot inside the
/// sphere neither detects nor is detected; its radar still spends energy
/// and nobody dies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Jam {
    pub at_s: f64,
    pub until_s: f64,
    pub center_km: [f64; 3],
    pub radius_km: f64,
}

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

/// What failures and jams are checked against.
pub(super) struct Bounds {
    pub robots: u32,
    pub max_time_s: f64,
    pub dt_s: f64,
    pub workspace_km: f64,
}

impl Bounds {
    /// When a failure or jam starts: a time within the run.
    fn check_start(&self, key: &str, at_s: f64) -> Result<(), ScenarioError> {
        ensure(
            at_s.is_finite() && (0.0..=self.max_time_s).contains(&at_s),
            key,
            at_s,
            format!(
                "must be a time within the run, 0 to max_time_s = {}",
                self.max_time_s
            ),
        )
    }

    /// A sphere's centre must be in the workspace cube [0, size]^3, and
    /// its radius a positive distance.
    fn check_sphere(
        &self,
        key: &dyn Fn(&str) -> String,
        center_km: Option<[f64; 3]>,
        radius_km: f64,
    ) -> Result<(), ScenarioError> {
        if let Some(c) = center_km
            && !c.iter().all(|x| (0.0..=self.workspace_km).contains(x))
        {
            return Err(invalid(
                &key("center_km"),
                format!("{c:?}"),
                format!(
                    "must be inside the workspace, [0, {0}] km on each axis (workspace.size_km = {0})",
                    self.workspace_km
                ),
            ));
        }
        ensure(
            radius_km.is_finite() && radius_km > 0.0,
            &key("radius_km"),
            radius_km,
            "must be a finite distance > 0 (km)",
        )?;
        super::validate::at_most(&key("radius_km"), radius_km, super::MAX_DISTANCE_KM, "km")
    }
}

/// Checks `[[failure]]`.
pub(super) fn validate_failures(failures: &[Failure], b: &Bounds) -> Result<(), ScenarioError> {
    let (n, max_time_s) = (b.robots, b.max_time_s);
    for (i, f) in failures.iter().enumerate() {
        let key = |field: &str| format!("failure[{i}].{field}");
        b.check_start(&key("at_s"), f.at_s)?;
        if let Some(until) = f.until_s
            && (!until.is_finite() || until < f.at_s || until > max_time_s)
        {
            return Err(invalid(
                &key("until_s"),
                until,
                format!(
                    "must be a time from at_s = {} to max_time_s = {}",
                    f.at_s, max_time_s
                ),
            ));
        }
        match &f.kill {
            Kill::Robot(id) if !(1..=n).contains(id) => {
                return Err(invalid(
                    &key("kill"),
                    id,
                    format!("no such robot: ids are 1..={n}"),
                ));
            }
            Kill::Named(name) if !KILL_WORDS.contains(&name.as_str()) => {
                return Err(invalid(
                    &key("kill"),
                    format!("{name:?}"),
                    "expected a robot id, \"cut-vertex\", \"random\", \"max-degree\" or \"area\"",
                ));
            }
            _ => {}
        }
        validate_count_and_repeat(f, n, &key)?;
        if let Some(fallback) = &f.fallback {
            if !f.is("cut-vertex") {
                return Err(invalid(
                    &key("fallback"),
                    format!("{fallback:?}"),
                    "only a `kill = \"cut-vertex\"` takes a fallback",
                ));
            }
            if f.is_adversary() {
                return Err(invalid(
                    &key("fallback"),
                    format!("{fallback:?}"),
                    "a repeated adversary (repeat = true) waits for a cut vertex: it takes no fallback",
                ));
            }
            if fallback != "random" && fallback != "none" {
                return Err(invalid(
                    &key("fallback"),
                    format!("{fallback:?}"),
                    "expected \"random\" or \"none\"",
                ));
            }
        }
        validate_area(f, b, &key)?;
    }
    Ok(())
}

/// `count` belongs to random kills and to the repeated adversary, which
/// needs it; `repeat` only to cut-vertex kills.
fn validate_count_and_repeat(
    f: &Failure,
    n: u32,
    key: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    if let Some(repeat) = f.repeat {
        if !f.is("cut-vertex") {
            return Err(invalid(
                &key("repeat"),
                repeat,
                "only a `kill = \"cut-vertex\"` can repeat",
            ));
        }
        if repeat && f.count.is_none() {
            return Err(invalid(
                &key("repeat"),
                repeat,
                "a repeated adversary needs `count`: how many robots it may destroy",
            ));
        }
    }
    if let Some(count) = f.count {
        if !(f.is("random") || f.is_adversary()) {
            return Err(invalid(
                &key("count"),
                count,
                "only a `kill = \"random\"` or a `kill = \"cut-vertex\"` with `repeat = true` takes a count",
            ));
        }
        if !(1..=n).contains(&count) {
            return Err(invalid(&key("count"), count, format!("must be 1..={n}")));
        }
    }
    Ok(())
}

/// An area kill needs a radius and exactly one centre; the other kills
/// take neither.
fn validate_area(
    f: &Failure,
    b: &Bounds,
    key: &dyn Fn(&str) -> String,
) -> Result<(), ScenarioError> {
    if !f.is("area") {
        let given = [
            ("radius_km", f.radius_km.is_some()),
            ("center_km", f.center_km.is_some()),
            ("center", f.center.is_some()),
        ];
        if let Some((field, _)) = given.iter().find(|(_, given)| *given) {
            return Err(invalid(
                &key(field),
                "(given)",
                "only a `kill = \"area\"` takes a sphere (radius_km, center_km or center)",
            ));
        }
        return Ok(());
    }
    match (&f.center_km, &f.center) {
        (Some(_), Some(center)) => {
            return Err(invalid(
                &key("center"),
                format!("{center:?}"),
                "give center_km or center, not both",
            ));
        }
        (None, None) => {
            return Err(invalid(
                &key("center_km"),
                "(missing)",
                "a `kill = \"area\"` needs center_km = [x, y, z] or center = \"random-robot\"",
            ));
        }
        (None, Some(center)) if center != "random-robot" => {
            return Err(invalid(
                &key("center"),
                format!("{center:?}"),
                "expected \"random-robot\" (or give center_km = [x, y, z])",
            ));
        }
        _ => {}
    }
    let Some(radius_km) = f.radius_km else {
        return Err(invalid(
            &key("radius_km"),
            "(missing)",
            "a `kill = \"area\"` needs radius_km, the sphere's radius (km)",
        ));
    };
    b.check_sphere(key, f.center_km, radius_km)
}

/// Checks `[[jam]]`, and that failures and jams together fit the schedule.
pub(super) fn validate_jams(
    jams: &[Jam],
    failures: usize,
    b: &Bounds,
) -> Result<(), ScenarioError> {
    for (i, jam) in jams.iter().enumerate() {
        let key = |field: &str| format!("jam[{i}].{field}");
        b.check_start(&key("at_s"), jam.at_s)?;
        let ticks = |t: f64| (t / b.dt_s).round();
        if !jam.until_s.is_finite()
            || jam.until_s > b.max_time_s
            || ticks(jam.until_s) <= ticks(jam.at_s)
        {
            return Err(invalid(
                &key("until_s"),
                jam.until_s,
                format!(
                    "must be at least one step (dt_s = {}) after at_s = {} and at most max_time_s = {}",
                    b.dt_s, jam.at_s, b.max_time_s
                ),
            ));
        }
        b.check_sphere(&key, Some(jam.center_km), jam.radius_km)?;
    }
    let max = swarm_protocol::services::MAX_FAILURES;
    if failures + jams.len() > max {
        return Err(invalid(
            if jams.is_empty() { "failure" } else { "jam" },
            failures + jams.len(),
            format!("at most {max} scheduled failures and jams together"),
        ));
    }
    Ok(())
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
    fn failures_and_agents_are_validated_naming_the_key() {
        // (scenario text, text the error must contain)
        let cases = [
            ("[[failure]]\nat_s = -1.0\nkill = 2\n", "failure[0].at_s"),
            ("[[failure]]\nat_s = 400.0\nkill = 2\n", "failure[0].at_s"),
            ("[[failure]]\nat_s = nan\nkill = 2\n", "failure[0].at_s"),
            ("[[failure]]\nat_s = 5.0\nkill = 11\n", "failure[0].kill"),
            ("[[failure]]\nat_s = 5.0\nkill = \"bridge\"\n", "\"bridge\""),
            (
                "[[failure]]\nat_s = 5.0\nkill = 3\ncount = 2\n",
                "failure[0].count",
            ),
            (
                "[[failure]]\nat_s = 5.0\nkill = \"random\"\ncount = 0\n",
                "failure[0].count",
            ),
            (
                "[[failure]]\nat_s = 5.0\nkill = \"random\"\nfallback = \"random\"\n",
                "failure[0].fallback",
            ),
            (
                "[[failure]]\nat_s = 5.0\nkill = \"cut-vertex\"\nfallback = \"x\"\n",
                "failure[0].fallback",
            ),
            ("[[failure]]\nat_s = 5.0\nkil = 3\n", "kil"),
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
            ("[clock]\nrobot_timeout_ms = 0\n", "clock.robot_timeout_ms"),
            (
                "[[failure]]\nat_s = 5.0\nuntil_s = 4.0\nkill = 2\n",
                "failure[0].until_s",
            ),
        ];
        let area = "[[failure]]\nat_s = 5.0\nkill = \"area\"\n";
        let adversary = "[[failure]]\nat_s = 5.0\nkill = \"cut-vertex\"\n";
        let jam = "[[jam]]\nat_s = 5.0\n";
        let more = [
            (format!("{area}radius_km = 2.0\n"), "failure[0].center_km = (missing)"),
            (format!("{area}center_km = [1.0, 1.0, 1.0]\n"), "failure[0].radius_km = (missing)"),
            (format!("{area}radius_km = 0.0\ncenter_km = [1.0, 1.0, 1.0]\n"), "failure[0].radius_km = 0"),
            (format!("{area}radius_km = -1.0\ncenter = \"random-robot\"\n"), "failure[0].radius_km = -1"),
            (format!("{area}radius_km = 2.0\ncenter_km = [1.0, 21.0, 1.0]\n"), "failure[0].center_km = [1.0, 21.0, 1.0]: must be inside the workspace"),
            (format!("{area}radius_km = 2.0\ncenter_km = [-0.5, 1.0, 1.0]\n"), "failure[0].center_km"),
            (format!("{area}radius_km = 2.0\ncenter = \"anchor\"\n"), "failure[0].center = \"anchor\""),
            (format!("{area}radius_km = 2.0\ncenter = \"random-robot\"\ncenter_km = [1.0, 1.0, 1.0]\n"), "failure[0].center"),
            ("[[failure]]\nat_s = 5.0\nkill = 3\nradius_km = 2.0\n".into(), "failure[0].radius_km"),
            ("[[failure]]\nat_s = 5.0\nkill = \"random\"\ncenter = \"random-robot\"\n".into(), "failure[0].center"),
            (format!("{adversary}repeat = true\n"), "failure[0].repeat = true: a repeated adversary needs `count`"),
            (format!("{adversary}count = 3\n"), "failure[0].count"),
            (format!("{adversary}repeat = false\ncount = 3\n"), "failure[0].count"),
            (format!("{adversary}repeat = true\ncount = 11\n"), "failure[0].count = 11"),
            (format!("{adversary}repeat = true\ncount = 2\nfallback = \"random\"\n"), "failure[0].fallback"),
            ("[[failure]]\nat_s = 5.0\nkill = \"random\"\nrepeat = true\ncount = 2\n".into(), "failure[0].repeat"),
            ("[[failure]]\nat_s = 5.0\nkill = \"explosion\"\n".into(), "failure[0].kill = \"explosion\""),
            (format!("{jam}until_s = 35.0\ncenter_km = [10.0, 10.0, 30.0]\nradius_km = 5.0\n"), "jam[0].center_km = [10.0, 10.0, 30.0]"),
            (format!("{jam}until_s = 35.0\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 0.0\n"), "jam[0].radius_km = 0"),
            (format!("{jam}until_s = 5.0\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 5.0\n"), "jam[0].until_s = 5"),
            (format!("{jam}until_s = 500.0\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 5.0\n"), "jam[0].until_s = 500"),
            ("[[jam]]\nat_s = -1.0\nuntil_s = 5.0\ncenter_km = [1.0, 1.0, 1.0]\nradius_km = 5.0\n".into(), "jam[0].at_s"),
            (format!("{jam}center_km = [10.0, 10.0, 10.0]\nradius_km = 5.0\n"), "until_s"),
            (format!("{jam}until_s = 9.0\ncenter_km = [1.0, 1.0, 1.0]\nradius_km = 5.0\npower = 3\n"), "power"),
        ];
        for (text, needle) in more {
            let err = from_toml_str(&text).expect_err(&text).to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
        let fine = [
            format!("{area}radius_km = 2.0\ncenter_km = [0.0, 20.0, 10.0]\n"),
            format!("{area}radius_km = 30.0\ncenter = \"random-robot\"\nuntil_s = 9.0\n"),
            format!("{adversary}repeat = true\ncount = 10\n"),
            format!("{adversary}repeat = false\n"),
            format!("{jam}until_s = 5.5\ncenter_km = [10.0, 10.0, 10.0]\nradius_km = 5.0\n"),
        ];
        for text in fine {
            from_toml_str(&text).expect(&text);
        }
        for (text, needle) in cases {
            let err = from_toml_str(text).expect_err(text).to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }
}

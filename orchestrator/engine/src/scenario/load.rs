//! Loading a scenario: file → `toml::Table` → `--set` overrides → serde →
//! validation, so an override is checked by exactly the same code as a
//! line of the file.

use std::path::{Path, PathBuf};

use toml::{Table, Value};

use super::{Scenario, ScenarioError};

/// Reads the file (None = paper defaults), applies `--set` overrides in order,
/// then `--seed` (overrides `seed`), then validates. The `[[agent]]`s run in
/// the file's folder ([`folder_of`]); in the working directory without a
/// file, or when a `--set` gives `agent`.
pub fn load(
    path: Option<&Path>,
    sets: &[String],
    seed: Option<u64>,
) -> Result<Scenario, ScenarioError> {
    let text = match path {
        Some(path) => read_text(path)?,
        None => String::new(),
    };
    let file_origin = path.map_or_else(|| "scenario".to_owned(), |p| p.display().to_string());
    let mut table: Table =
        toml::from_str(&text).map_err(|e| ScenarioError::parse(&file_origin, &e))?;
    for arg in sets {
        apply_set(&mut table, arg)?;
    }
    let anchorless = anchorless_task(&table);
    let mut scenario: Scenario = match table.try_into() {
        Ok(scenario) => scenario,
        // Blame the file if it is wrong on its own (its message then has the
        // line), else the overrides.
        Err(merged) => {
            return Err(match toml::from_str::<Scenario>(&text) {
                Err(in_file) => ScenarioError::parse(&file_origin, &in_file),
                Ok(_) => ScenarioError::parse("--set overrides", &merged),
            });
        }
    };
    if anchorless {
        scenario.dynamics.anchor = 0;
    }
    if let Some(seed) = seed {
        scenario.seed = seed;
    }
    // The agents run in the folder of the file that named them; an
    // override names them from the command line.
    let agents_set = sets.iter().any(|arg| {
        arg.split_once('=')
            .is_some_and(|(key, _)| gives_agents(key))
    });
    let agent_dir = match path {
        Some(path) if !agents_set => folder_of(path),
        _ => working_dir(),
    };
    scenario.set_agent_dir(&agent_dir);
    // Likewise a score command given on the command line.
    let score_set = sets.iter().any(|arg| {
        arg.split_once('=')
            .is_some_and(|(key, _)| key.trim().starts_with("task.score"))
    });
    if score_set {
        scenario.task_section.set_dir(&working_dir());
    }
    let origin = if sets.is_empty() {
        file_origin
    } else {
        format!("{file_origin} with --set overrides")
    };
    scenario.validate().map_err(|e| e.with_origin(origin))?;
    Ok(scenario)
}

/// Whether the scenario table names a task other than the rendezvous and
/// no `[dynamics] anchor`: then it has none (`anchor = 0`, written out in
/// its resolved file). The anchor's default follows the task: the paper's
/// static robot 1 belongs to its rendezvous, while flocking and dispersion
/// move every robot. A scenario without `[task]`, every one before tasks,
/// keeps robot 1.
pub fn anchorless_task(table: &Table) -> bool {
    let kind = table
        .get("task")
        .and_then(Value::as_table)
        .and_then(|task| task.get("kind"))
        .and_then(Value::as_str);
    let names_anchor = table
        .get("dynamics")
        .and_then(Value::as_table)
        .is_some_and(|dynamics| dynamics.contains_key("anchor"));
    kind.is_some_and(|kind| kind != swarm_model::task::Task::default().kind()) && !names_anchor
}

/// Whether setting dotted `key` (a `--set`, a campaign axis) gives
/// `[[agent]]`s of its own: the list (`agent`) or one of its elements
/// (`agent.0`), which then run in the working directory (or the campaign
/// file's folder). A key inside one (`agent.0.params.k`) changes an agent
/// the file gave, which still runs in the file's folder.
pub fn gives_agents(key: &str) -> bool {
    let parts: Vec<&str> = key.split('.').map(str::trim).collect();
    parts[0] == "agent" && parts.len() <= 2
}

/// The folder of `file`, absolute (symbolic links resolved when it
/// exists): where the `[[agent]]`s a file names run and find their
/// programs.
pub fn folder_of(file: &Path) -> PathBuf {
    let folder = file
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    folder
        .canonicalize()
        .or_else(|_| std::path::absolute(folder))
        .unwrap_or_else(|_| folder.to_path_buf())
}

/// The orchestrator's working directory (empty if it cannot tell: an
/// agent's folder then falls back to it when it starts).
pub fn working_dir() -> PathBuf {
    std::env::current_dir().unwrap_or_default()
}

/// Reads and parses a scenario file into a table, unvalidated, so that a
/// caller (a campaign) can set keys in it before [`from_table`].
pub fn read_table(path: &Path) -> Result<Table, ScenarioError> {
    let text = read_text(path)?;
    toml::from_str(&text).map_err(|e| ScenarioError::parse(&path.display().to_string(), &e))
}

/// Deserializes and validates a scenario table; every error says `origin`.
/// Its agents' folder is left unset (the working directory): the caller
/// knows which file named them ([`Scenario::set_agent_dir`]).
pub fn from_table(table: Table, origin: &str) -> Result<Scenario, ScenarioError> {
    let anchorless = anchorless_task(&table);
    let mut scenario: Scenario = table
        .try_into()
        .map_err(|e| ScenarioError::parse(origin, &e))?;
    if anchorless {
        scenario.dynamics.anchor = 0;
    }
    scenario
        .validate()
        .map_err(|e| e.with_origin(origin.to_owned()))?;
    Ok(scenario)
}

fn read_text(path: &Path) -> Result<String, ScenarioError> {
    std::fs::read_to_string(path).map_err(|source| ScenarioError::Read {
        path: path.to_owned(),
        source,
    })
}

/// Parses and validates a scenario text, with no overrides; its agents run
/// in the working directory.
pub fn from_toml_str(text: &str) -> Result<Scenario, ScenarioError> {
    let mut scenario: Scenario =
        toml::from_str(text).map_err(|e| ScenarioError::parse("scenario", &e))?;
    let table: Table = toml::from_str(text).map_err(|e| ScenarioError::parse("scenario", &e))?;
    if anchorless_task(&table) {
        scenario.dynamics.anchor = 0;
    }
    scenario.set_agent_dir(&working_dir());
    scenario.validate()?;
    Ok(scenario)
}

/// Applies one `a.b.c=value` with [`set_key`]. The value is TOML (`20`,
/// `0.1`, `true`, `"x"`); anything else is taken as a string, so
/// `controller.kind=R` needs no quotes.
fn apply_set(table: &mut Table, arg: &str) -> Result<(), ScenarioError> {
    let (key, raw) = arg
        .split_once('=')
        .ok_or_else(|| ScenarioError::set(arg, "expected KEY=VALUE"))?;
    let raw = raw.trim();
    let value = raw
        .parse::<Value>()
        .unwrap_or_else(|_| Value::String(raw.to_owned()));
    set_key(table, key, value).map_err(|e| match e {
        ScenarioError::Set { reason, .. } => ScenarioError::set(arg, reason),
        other => other,
    })
}

/// Sets the dotted key `a.b.c` to `value`, creating the tables on the way;
/// a number after a list indexes it from 0 (`agent.0.params.k`: the first
/// `[[agent]]`'s parameter `k`). Refuses (as [`ScenarioError::Set`] with
/// `arg` = the key) an empty part, a path through a key that is a value, in
/// the table or in the defaults, and an index that is not one or is past
/// the list's end; whether the key exists is left to deserialization.
pub fn set_key(table: &mut Table, key: &str, value: Value) -> Result<(), ScenarioError> {
    let parts: Vec<&str> = key.trim().split('.').map(str::trim).collect();
    if parts.iter().any(|part| part.is_empty()) {
        return Err(ScenarioError::set(key, "empty key"));
    }
    let refuse = |reason: String| ScenarioError::set(key, reason);
    let not_a_table = |path: &str| {
        refuse(format!(
            "`{path}` is not a table, so `{}` cannot be set",
            key.trim()
        ))
    };
    // The defaults know which keys are values (and lists), for keys the file
    // leaves out.
    let defaults = Table::try_from(Scenario::default()).expect("defaults serialize to a table");
    let mut default_at = Some(&defaults);
    let mut current = table;
    let mut at = 0;
    while at + 1 < parts.len() {
        let part = parts[at];
        let path = parts[..=at].join(".");
        let default_value = default_at.and_then(|t| t.get(part));
        default_at = default_value.and_then(Value::as_table);
        let list_len = match current.get(part).or(default_value) {
            None | Some(Value::Table(_)) => None,
            Some(Value::Array(_)) => Some(
                current
                    .get(part)
                    .and_then(Value::as_array)
                    .map_or(0, Vec::len),
            ),
            Some(_) => return Err(not_a_table(&path)),
        };
        let Some(len) = list_len else {
            current = current
                .entry(part.to_string())
                .or_insert_with(|| Value::Table(Table::new()))
                .as_table_mut()
                .expect("checked above to be a table");
            at += 1;
            continue;
        };
        let index_part = parts[at + 1];
        let index: usize = index_part.parse().map_err(|_| {
            refuse(format!(
                "`{path}` is a list: name one of its elements by its index from 0, as in `{path}.0`"
            ))
        })?;
        if index >= len {
            let has = match len {
                0 => "none".to_string(),
                1 => "1 (index 0)".to_string(),
                n => format!("{n} (indices 0 to {})", n - 1),
            };
            return Err(refuse(format!(
                "`{path}` has no element {index}: it has {has}"
            )));
        }
        let element = &mut current
            .get_mut(part)
            .and_then(Value::as_array_mut)
            .expect("checked above to be a list")[index];
        if at + 2 == parts.len() {
            *element = value;
            return Ok(());
        }
        current = match element {
            Value::Table(t) => t,
            _ => return Err(not_a_table(&format!("{path}.{index}"))),
        };
        default_at = None;
        at += 2;
    }
    current.insert(parts[at].to_string(), value);
    Ok(())
}

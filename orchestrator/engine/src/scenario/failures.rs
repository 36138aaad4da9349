//! The scenario's failure schedule (`[[failure]]`), its robots' deadline,
//! and hand-picked robot programs (`[[agent]]`): their typed form and
//! validation.

use std::path::PathBuf;

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use super::error::invalid;

/// `kill = 7`, `kill = "cut-vertex"` or `kill = "random"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Kill {
    Robot(u32),
    Named(String),
}

/// One scheduled failure: at `at_s`, kill a robot.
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
    /// How many robots, for `kill = "random"` (default 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub count: Option<u32>,
    /// For `kill = "cut-vertex"`: `"random"` kills a random robot when no
    /// robot splits the graph; `"none"` (the default) kills nobody.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fallback: Option<String>,
}

/// A robot run by another program than `robot-agent`: started with the
/// same arguments (`--domain D --root R --robots N --id I`) and then `args`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Agent {
    pub id: u32,
    pub program: PathBuf,
    #[serde(default)]
    pub args: Vec<String>,
}

/// Checks `[[failure]]` in a run of `n` robots lasting `max_time_s`.
pub(super) fn validate_failures(
    failures: &[Failure],
    n: u32,
    max_time_s: f64,
) -> Result<(), ScenarioError> {
    for (i, f) in failures.iter().enumerate() {
        let key = |field: &str| format!("failure[{i}].{field}");
        if !f.at_s.is_finite() || f.at_s < 0.0 || f.at_s > max_time_s {
            return Err(invalid(
                &key("at_s"),
                f.at_s,
                format!(
                    "must be a time within the run, 0 to max_time_s = {}",
                    max_time_s
                ),
            ));
        }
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
            Kill::Named(name) if name != "cut-vertex" && name != "random" => {
                return Err(invalid(
                    &key("kill"),
                    format!("{name:?}"),
                    "expected a robot id, \"cut-vertex\" or \"random\"",
                ));
            }
            _ => {}
        }
        let is = |name: &str| matches!(&f.kill, Kill::Named(k) if k == name);
        if let Some(count) = f.count {
            if !is("random") {
                return Err(invalid(
                    &key("count"),
                    count,
                    "only a `kill = \"random\"` takes a count",
                ));
            }
            if !(1..=n).contains(&count) {
                return Err(invalid(&key("count"), count, format!("must be 1..={n}")));
            }
        }
        if let Some(fallback) = &f.fallback {
            if !is("cut-vertex") {
                return Err(invalid(
                    &key("fallback"),
                    format!("{fallback:?}"),
                    "only a `kill = \"cut-vertex\"` takes a fallback",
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
    }
    if failures.len() > swarm_protocol::services::MAX_FAILURES {
        return Err(invalid(
            "failure",
            failures.len(),
            format!(
                "at most {} scheduled failures",
                swarm_protocol::services::MAX_FAILURES
            ),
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
        if a.program.as_os_str().is_empty() {
            return Err(invalid(
                &format!("agent[{i}].program"),
                "\"\"",
                "must name a program",
            ));
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use crate::scenario::from_toml_str;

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
            ("[clock]\nrobot_timeout_ms = 0\n", "clock.robot_timeout_ms"),
            (
                "[[failure]]\nat_s = 5.0\nuntil_s = 4.0\nkill = 2\n",
                "failure[0].until_s",
            ),
        ];
        for (text, needle) in cases {
            let err = from_toml_str(text).expect_err(text).to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }
}

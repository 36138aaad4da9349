//! Why a scenario was refused, and the checks that build the refusals.

use std::fmt::Display;
use std::path::PathBuf;

use swarm_results::shown::cut_lines;

/// Why a scenario was refused.
#[derive(Debug, thiserror::Error)]
pub enum ScenarioError {
    #[error("cannot read scenario file {}: {source}", path.display())]
    Read {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// Bad TOML syntax, an unknown key or a wrong type; `detail` is the toml
    /// crate's message, which names the key (and the line, for a file).
    #[error("{origin}: {detail}")]
    Parse { origin: String, detail: String },
    /// A `--set` argument that is not `KEY=VALUE` or cannot be applied.
    #[error("--set `{arg}`: {reason}")]
    Set { arg: String, reason: String },
    /// A `--host NAME=ADDR` that names no host of the scenario, or no address.
    #[error("--host `{arg}`: {reason}")]
    HostOverride { arg: String, reason: String },
    /// A well-typed value out of its range; `key` is a dotted path such as
    /// `radar.initial_range_km` or `robot[2].id` (index in the list, from 0).
    #[error("{origin}: {key} = {value}: {reason}")]
    Invalid {
        origin: String,
        key: String,
        value: String,
        reason: String,
    },
}

impl ScenarioError {
    pub(super) fn parse(origin: &str, error: &toml::de::Error) -> Self {
        Self::Parse {
            origin: cut_lines(origin),
            detail: cut_lines(error.to_string().trim_end()),
        }
    }

    pub(super) fn set(arg: &str, reason: impl Into<String>) -> Self {
        Self::Set {
            arg: cut_lines(arg),
            reason: cut_lines(&reason.into()),
        }
    }

    /// Says where an out-of-range value came from (`validate` cannot know).
    pub(super) fn with_origin(self, new_origin: String) -> Self {
        match self {
            Self::Invalid {
                key, value, reason, ..
            } => Self::Invalid {
                origin: new_origin,
                key,
                value,
                reason,
            },
            other => other,
        }
    }
}

/// The refusal of `value` at `key`, for `reason`; its origin is filled in
/// by whoever knows where the scenario came from.
pub(super) fn invalid(key: &str, value: impl Display, reason: impl Into<String>) -> ScenarioError {
    ScenarioError::Invalid {
        origin: "scenario".to_owned(),
        key: cut_lines(key),
        value: cut_lines(&value.to_string()),
        reason: reason.into(),
    }
}

/// A refusal of `value` at `key` unless `ok`.
pub(super) fn ensure(
    ok: bool,
    key: &str,
    value: impl Display,
    reason: impl Into<String>,
) -> Result<(), ScenarioError> {
    if ok {
        Ok(())
    } else {
        Err(invalid(key, value, reason))
    }
}

pub(super) fn positive(key: &str, value: f64) -> Result<(), ScenarioError> {
    ensure(value > 0.0, key, value, "must be > 0")
}

pub(super) fn non_negative(key: &str, value: f64) -> Result<(), ScenarioError> {
    ensure(value >= 0.0, key, value, "must be >= 0")
}

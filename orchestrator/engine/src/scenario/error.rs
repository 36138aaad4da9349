//! Why a scenario was refused, and the checks that build the refusals.

use std::fmt::Display;
use std::path::PathBuf;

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

/// The longest line of a value a refusal echoes back.
const ECHO_MAX: usize = 300;

/// `text` with every line cut to [`ECHO_MAX`] bytes, saying how much was
/// cut: a 50 MB value is named, not echoed.
pub fn shorten(text: &str) -> String {
    text.lines()
        .map(|line| {
            if line.len() <= ECHO_MAX {
                return line.to_owned();
            }
            let mut end = ECHO_MAX;
            while !line.is_char_boundary(end) {
                end -= 1;
            }
            format!("{}… ({} bytes more)", &line[..end], line.len() - end)
        })
        .collect::<Vec<_>>()
        .join("\n")
}

impl ScenarioError {
    pub(super) fn parse(origin: &str, error: &toml::de::Error) -> Self {
        Self::Parse {
            origin: shorten(origin),
            detail: shorten(error.to_string().trim_end()),
        }
    }

    pub(super) fn set(arg: &str, reason: impl Into<String>) -> Self {
        Self::Set {
            arg: shorten(arg),
            reason: shorten(&reason.into()),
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
        key: shorten(key),
        value: shorten(&value.to_string()),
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

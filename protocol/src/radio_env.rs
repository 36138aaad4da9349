//! The run's radio as every process of it gets it: the environment
//! variable `SWARM_RADIO` (PROTOCOL.md "Environment"), `[radio]` as one
//! JSON object, set at spawn for the processes' life only in a run with a
//! `[radio]` (a pool serves only runs of the same radio). Unset: the run
//! has no radio, and no radio service exists.

use swarm_model::radio::RadioKeys;

/// The environment variable the radio comes in.
pub const RADIO_VARIABLE: &str = "SWARM_RADIO";

/// `SWARM_RADIO` is not the JSON object of `[radio]`.
#[derive(Debug, thiserror::Error)]
#[error("{RADIO_VARIABLE} is not [radio]'s JSON object ({detail}): {text}")]
pub struct RadioEnvError {
    pub detail: String,
    pub text: String,
}

/// The radio in `text` (`SWARM_RADIO`'s value).
pub fn parse_radio(text: &str) -> Result<RadioKeys, RadioEnvError> {
    serde_json::from_str(text).map_err(|e| RadioEnvError {
        detail: e.to_string(),
        text: text.chars().take(200).collect(),
    })
}

/// The radio in `SWARM_RADIO`, or none when it is unset.
pub fn radio_from_env() -> Result<Option<RadioKeys>, RadioEnvError> {
    match std::env::var(RADIO_VARIABLE) {
        Ok(text) => parse_radio(&text).map(Some),
        Err(_) => Ok(None),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_keys_go_through_json_and_garbage_is_named() {
        let keys = RadioKeys {
            range_km: Some(4.0),
            loss_probability: 0.25,
            ..RadioKeys::default()
        };
        let text = serde_json::to_string(&keys).expect("serialises");
        assert_eq!(parse_radio(&text).expect("parses"), keys);
        let e = parse_radio("{\"max_bytes\": \"many\"}").expect_err("a string is no size");
        assert!(e.to_string().contains(RADIO_VARIABLE), "{e}");
    }
}

//! An `[[agent]]`'s parameters (`params = { gain = 2.0, k = 3 }`), as the
//! orchestrator hands them to its program: one JSON object in the
//! environment variable `SWARM_PARAMS` (PROTOCOL.md), read once at start.

use std::collections::BTreeMap;
use std::fmt;

/// The environment variable the parameters come in.
pub const PARAMS_VARIABLE: &str = "SWARM_PARAMS";

/// One parameter's value, typed as the scenario wrote it.
#[derive(Debug, Clone, PartialEq)]
pub enum Param {
    Bool(bool),
    /// A TOML integer (`k = 3`).
    Int(i64),
    /// A TOML float (`gain = 2.0`).
    Float(f64),
    Str(String),
}

impl Param {
    /// The number, integer or float.
    pub fn as_f64(&self) -> Option<f64> {
        match self {
            Self::Int(i) => Some(*i as f64),
            Self::Float(f) => Some(*f),
            _ => None,
        }
    }

    /// The integer (a float is not one: `3.0` was written as a float).
    pub fn as_i64(&self) -> Option<i64> {
        match self {
            Self::Int(i) => Some(*i),
            _ => None,
        }
    }

    pub fn as_bool(&self) -> Option<bool> {
        match self {
            Self::Bool(b) => Some(*b),
            _ => None,
        }
    }

    pub fn as_str(&self) -> Option<&str> {
        match self {
            Self::Str(s) => Some(s),
            _ => None,
        }
    }

    /// What kind of value it is, for messages.
    fn kind(&self) -> &'static str {
        match self {
            Self::Bool(_) => "a boolean",
            Self::Int(_) => "an integer",
            Self::Float(_) => "a float",
            Self::Str(_) => "a string",
        }
    }
}

impl fmt::Display for Param {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Bool(b) => write!(f, "{b}"),
            Self::Int(i) => write!(f, "{i}"),
            Self::Float(x) => write!(f, "{x:?}"),
            Self::Str(s) => write!(f, "{s:?}"),
        }
    }
}

/// Why `SWARM_PARAMS` could not be read.
#[derive(Debug, thiserror::Error)]
pub enum ParamsError {
    #[error("{PARAMS_VARIABLE} is not a JSON object: {0}")]
    NotJson(String),
    #[error("{PARAMS_VARIABLE}: parameter {name:?} is {what}, not a number, a string or a boolean")]
    BadValue { name: String, what: &'static str },
}

/// An agent's parameters by name (in name order). Empty when the
/// `[[agent]]` gives none, or the program was not started by `swarm`.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Params(BTreeMap<String, Param>);

impl Params {
    /// The parameters in `SWARM_PARAMS`; none when it is unset.
    pub fn from_env() -> Result<Self, ParamsError> {
        match std::env::var(PARAMS_VARIABLE) {
            Ok(text) => Self::from_json(&text),
            Err(_) => Ok(Self::default()),
        }
    }

    /// Parameters from their JSON object (`{"gain":2.0,"k":3}`): a number
    /// with a fraction or an exponent is a float, one without an integer.
    pub fn from_json(text: &str) -> Result<Self, ParamsError> {
        let value: serde_json::Value =
            serde_json::from_str(text).map_err(|e| ParamsError::NotJson(e.to_string()))?;
        let serde_json::Value::Object(object) = value else {
            return Err(ParamsError::NotJson(format!("{text:?}")));
        };
        let mut params = BTreeMap::new();
        for (name, value) in object {
            let bad = |what| ParamsError::BadValue {
                name: name.clone(),
                what,
            };
            let param = match value {
                serde_json::Value::Bool(b) => Param::Bool(b),
                serde_json::Value::String(s) => Param::Str(s),
                serde_json::Value::Number(n) if n.is_f64() => {
                    Param::Float(n.as_f64().unwrap_or(0.0))
                }
                serde_json::Value::Number(n) => {
                    Param::Int(n.as_i64().ok_or(bad("an integer beyond i64"))?)
                }
                serde_json::Value::Null => return Err(bad("null")),
                serde_json::Value::Array(_) => return Err(bad("an array")),
                serde_json::Value::Object(_) => return Err(bad("an object")),
            };
            params.insert(name, param);
        }
        Ok(Self(params))
    }

    /// Parameter `name`, if the `[[agent]]` gives it.
    pub fn get(&self, name: &str) -> Option<&Param> {
        self.0.get(name)
    }

    /// Sets parameter `name` (for a controller's own tests).
    pub fn insert(&mut self, name: impl Into<String>, value: Param) {
        self.0.insert(name.into(), value);
    }

    /// Every parameter, in name order.
    pub fn iter(&self) -> impl Iterator<Item = (&str, &Param)> {
        self.0.iter().map(|(name, value)| (name.as_str(), value))
    }

    pub fn len(&self) -> usize {
        self.0.len()
    }

    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Number `name` (an integer or a float), or `default` when it is not
    /// given. Panics, naming it, when it is given as another kind of value:
    /// the scenario and the controller disagree.
    pub fn f64_or(&self, name: &str, default: f64) -> f64 {
        self.typed(name, "a number", Param::as_f64)
            .unwrap_or(default)
    }

    /// Integer `name`, or `default`; panics as [`f64_or`](Self::f64_or).
    pub fn i64_or(&self, name: &str, default: i64) -> i64 {
        self.typed(name, "an integer", Param::as_i64)
            .unwrap_or(default)
    }

    /// Boolean `name`, or `default`; panics as [`f64_or`](Self::f64_or).
    pub fn bool_or(&self, name: &str, default: bool) -> bool {
        self.typed(name, "a boolean", Param::as_bool)
            .unwrap_or(default)
    }

    /// String `name`, or `default`; panics as [`f64_or`](Self::f64_or).
    pub fn str_or<'a>(&'a self, name: &str, default: &'a str) -> &'a str {
        self.typed(name, "a string", Param::as_str)
            .unwrap_or(default)
    }

    fn typed<'a, T>(
        &'a self,
        name: &str,
        wanted: &str,
        read: impl Fn(&'a Param) -> Option<T>,
    ) -> Option<T> {
        let value = self.0.get(name)?;
        match read(value) {
            Some(v) => Some(v),
            None => panic!(
                "parameter {name:?} is {} ({value}), where the controller wants {wanted}",
                value.kind()
            ),
        }
    }
}

impl fmt::Display for Params {
    /// `gain=2.0 k=3 mode="flock"`, in name order.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let mut first = true;
        for (name, value) in &self.0 {
            if !first {
                f.write_str(" ")?;
            }
            first = false;
            write!(f, "{name}={value}")?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_orchestrators_json_reads_back_typed() {
        let params = Params::from_json(
            r#"{"gain":2.0,"k":3,"mode":"flock","on":true,"big":1e300,"neg":-7}"#,
        )
        .unwrap();
        assert_eq!(params.get("gain"), Some(&Param::Float(2.0)));
        assert_eq!(params.get("k"), Some(&Param::Int(3)));
        assert_eq!(params.get("big"), Some(&Param::Float(1e300)));
        assert_eq!(params.get("neg"), Some(&Param::Int(-7)));
        assert_eq!(params.f64_or("k", 0.0), 3.0);
        assert_eq!(params.f64_or("gain", 0.0), 2.0);
        assert_eq!(params.f64_or("missing", 0.5), 0.5);
        assert_eq!(params.i64_or("k", 0), 3);
        assert_eq!(params.str_or("mode", "x"), "flock");
        assert!(params.bool_or("on", false));
        assert_eq!(params.len(), 6);
        assert_eq!(
            params.to_string(),
            "big=1e300 gain=2.0 k=3 mode=\"flock\" neg=-7 on=true"
        );
        assert!(Params::from_json("{}").unwrap().is_empty());
    }

    #[test]
    fn anything_else_is_refused_naming_it() {
        for (text, needle) in [
            ("[1]", "not a JSON object"),
            ("{", "not a JSON object"),
            (r#"{"k":[1]}"#, "\"k\" is an array"),
            (r#"{"k":null}"#, "\"k\" is null"),
            (r#"{"k":{"a":1}}"#, "\"k\" is an object"),
            (r#"{"k":18446744073709551615}"#, "beyond i64"),
        ] {
            let e = Params::from_json(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }

    #[test]
    #[should_panic(
        expected = "parameter \"gain\" is a string (\"high\"), where the controller wants a number"
    )]
    fn a_parameter_of_another_kind_is_named() {
        let mut params = Params::default();
        params.insert("gain", Param::Str("high".into()));
        params.f64_or("gain", 1.0);
    }
}

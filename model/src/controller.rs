//! Which controller a robot runs: the one name used by scenarios, the wire
//! and the robots.

use serde::{Deserialize, Serialize};

/// Serialized "P", "R", "static".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
pub enum ControllerKind {
    /// The paper's proposal: parallel circumcenter plus adaptive range.
    #[default]
    P,
    /// The paper's reference: parallel circumcenter with a fixed range.
    R,
    /// Never moves, never changes its range (the anchor runs it).
    #[serde(rename = "static")]
    Static,
}

/// A controller name that is not one of `P`, `R`, `static`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownController(pub String);

impl std::fmt::Display for UnknownController {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "unknown controller {:?}: expected one of \"P\", \"R\", \"static\"",
            self.0
        )
    }
}

impl std::error::Error for UnknownController {}

impl ControllerKind {
    pub const ALL: [ControllerKind; 3] = [Self::P, Self::R, Self::Static];

    /// The name used in files, records and reports.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::P => "P",
            Self::R => "R",
            Self::Static => "static",
        }
    }

    /// What robot-agent runs on robot `id` when the run's kind is `self`:
    /// the anchor (`anchor`, 0 for none) is static whatever the kind.
    pub fn of_robot(self, id: u32, anchor: u32) -> ControllerKind {
        if id == anchor { Self::Static } else { self }
    }

    /// The code a run config carries (never renumber).
    pub fn code(self) -> u32 {
        match self {
            Self::P => 0,
            Self::R => 1,
            Self::Static => 2,
        }
    }

    pub fn from_code(code: u32) -> Option<Self> {
        Self::ALL.into_iter().find(|k| k.code() == code)
    }
}

impl std::str::FromStr for ControllerKind {
    type Err = UnknownController;

    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|k| k.as_str() == s)
            .ok_or_else(|| UnknownController(s.to_owned()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_and_codes_round_trip() {
        for kind in ControllerKind::ALL {
            assert_eq!(kind.as_str().parse::<ControllerKind>(), Ok(kind));
            assert_eq!(ControllerKind::from_code(kind.code()), Some(kind));
        }
        assert_eq!(ControllerKind::from_code(3), None);
    }

    #[test]
    fn unknown_name_lists_the_accepted_ones() {
        let msg = "p".parse::<ControllerKind>().unwrap_err().to_string();
        for name in ["\"p\"", "\"P\"", "\"R\"", "\"static\""] {
            assert!(msg.contains(name), "{msg}");
        }
    }
}

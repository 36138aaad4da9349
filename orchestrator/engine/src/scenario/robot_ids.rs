//! A list of robots as `[[host]]` and `[[agent]]` name them: ids and
//! ranges, `[1, 2, "11-20"]`. One parser, one check of each entry, and one
//! rule against a robot named by two declarations.

use std::collections::BTreeSet;
use std::fmt;
use std::ops::RangeInclusive;

use serde::{Deserialize, Serialize};

use super::ScenarioError;
use super::error::invalid;

/// One entry of a list of robots: an id, or a range `"A-B"` (both ends in).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum RobotIds {
    One(u32),
    Range(String),
}

impl fmt::Display for RobotIds {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::One(id) => write!(f, "{id}"),
            Self::Range(text) => write!(f, "{text:?}"),
        }
    }
}

impl RobotIds {
    /// The ids this entry names, or why it names none.
    pub(super) fn ids(&self) -> Result<RangeInclusive<u32>, String> {
        match self {
            Self::One(id) => Ok(*id..=*id),
            Self::Range(text) => {
                let (a, b) = text
                    .split_once('-')
                    .ok_or("a range is written \"FIRST-LAST\", such as \"11-20\"")?;
                let parse = |s: &str| {
                    s.trim()
                        .parse::<u32>()
                        .map_err(|_| format!("{:?} is not a robot id", s.trim()))
                };
                let (a, b) = (parse(a)?, parse(b)?);
                if a > b {
                    return Err(format!("the range runs backwards ({a} > {b})"));
                }
                Ok(a..=b)
            }
        }
    }
}

/// The robots a list names, in id order, each once (valid once validated:
/// an entry that names none is left out).
pub(super) fn ids_of(entries: &[RobotIds]) -> Vec<u32> {
    let ids: BTreeSet<u32> = entries
        .iter()
        .filter_map(|r| r.ids().ok())
        .flatten()
        .collect();
    ids.into_iter().collect()
}

/// Whether a list names robot `id`.
pub(super) fn names(entries: &[RobotIds], id: u32) -> bool {
    entries
        .iter()
        .any(|r| r.ids().is_ok_and(|ids| ids.contains(&id)))
}

/// Which declaration (by its index) claimed each robot so far, for one kind
/// of declaration: a robot claimed by two is refused naming both.
pub(super) struct Claims(Vec<Option<usize>>);

impl Claims {
    /// No robot of a run of `n` claimed yet.
    pub(super) fn new(n: u32) -> Self {
        Self(vec![None; n as usize])
    }

    /// Checks one entry of declaration `owner`'s list (at `key`, for
    /// messages; `who`, if not empty, names the declaration in them, e.g.
    /// `host "a"`) against a run
    /// of `n` robots and claims its robots; `clash(id, other)` says why
    /// robot `id`, already declaration `other`'s, cannot be `owner`'s too.
    pub(super) fn claim(
        &mut self,
        key: &str,
        entry: &RobotIds,
        owner: usize,
        who: &str,
        clash: impl Fn(u32, usize) -> String,
    ) -> Result<(), ScenarioError> {
        let n = self.0.len();
        let who = match who {
            "" => String::new(),
            who => format!("{who}: "),
        };
        let ids = entry
            .ids()
            .map_err(|reason| invalid(key, entry, format!("{who}{reason}")))?;
        if *ids.start() < 1 || *ids.end() as usize > n {
            return Err(invalid(
                key,
                entry,
                format!("{who}no such robot: ids are 1..={n}"),
            ));
        }
        for id in ids {
            match self.0[id as usize - 1].replace(owner) {
                Some(other) if other != owner => return Err(invalid(key, entry, clash(id, other))),
                _ => {}
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_ids_name_the_robots_in_order_once() {
        let list = [
            RobotIds::Range("11-13".into()),
            RobotIds::One(2),
            RobotIds::Range(" 12 - 14 ".into()),
        ];
        assert_eq!(ids_of(&list), vec![2, 11, 12, 13, 14]);
        assert!(names(&list, 14) && names(&list, 2) && !names(&list, 3));
    }

    #[test]
    fn bad_entries_say_why() {
        for (entry, why) in [
            (RobotIds::Range("9-3".into()), "backwards"),
            (RobotIds::Range("7".into()), "FIRST-LAST"),
            (RobotIds::Range("a-3".into()), "\"a\" is not a robot id"),
        ] {
            assert!(entry.ids().unwrap_err().contains(why), "{entry}");
        }
        let mut claims = Claims::new(5);
        let clash = |id, other| format!("robot {id} is also declaration {other}'s");
        for (entry, why) in [
            (RobotIds::One(0), "x: no such robot: ids are 1..=5"),
            (RobotIds::Range("4-6".into()), "no such robot"),
        ] {
            let e = claims.claim("k", &entry, 0, "x", clash).unwrap_err();
            assert!(e.to_string().contains(why), "{e}");
        }
        let e = claims
            .claim("k", &RobotIds::One(9), 0, "", clash)
            .unwrap_err();
        assert!(
            e.to_string()
                .ends_with("k = 9: no such robot: ids are 1..=5"),
            "{e}"
        );
        claims
            .claim("k", &RobotIds::Range("1-3".into()), 0, "x", clash)
            .unwrap();
        // The same declaration may name a robot twice.
        claims.claim("k", &RobotIds::One(3), 0, "x", clash).unwrap();
        let e = claims
            .claim("k", &RobotIds::One(3), 1, "y", clash)
            .unwrap_err();
        assert!(
            e.to_string().contains("robot 3 is also declaration 0's"),
            "{e}"
        );
    }
}

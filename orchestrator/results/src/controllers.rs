//! What ran which robots (a summary's `controllers`), and the words the
//! summary's text and the figures name them by.

use serde::{Deserialize, Serialize};
use swarm_model::ControllerKind;

/// What ran a robot.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RanBy {
    /// robot-agent, with this controller (the anchor's is `static`).
    RobotAgent(ControllerKind),
    /// An `[[agent]]`'s program, as the run's logs label it
    /// (`python3 flock.py`).
    Program(String),
}

/// The robots one controller or program ran, in id order.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct ControllerGroup {
    /// `"robot_agent": "P"` or `"program": "python3 flock.py"`.
    #[serde(flatten)]
    pub ran_by: RanBy,
    pub robots: Vec<u32>,
}

/// Robots 1..=`robots` grouped by what ran them (`ran_by(id)`), the groups
/// in the order of their first robot.
pub fn group(robots: u32, ran_by: impl Fn(u32) -> RanBy) -> Vec<ControllerGroup> {
    let mut groups: Vec<ControllerGroup> = Vec::new();
    for id in 1..=robots {
        let ran_by = ran_by(id);
        match groups.iter_mut().find(|g| g.ran_by == ran_by) {
            Some(g) => g.robots.push(id),
            None => groups.push(ControllerGroup {
                ran_by,
                robots: vec![id],
            }),
        }
    }
    groups
}

/// Groups beyond this many are counted, not named.
pub const NAMED_GROUPS: usize = 6;

/// What ran the robots, in words: `[P]` when `groups` is empty (every
/// robot ran robot-agent with `controller`, as a summary without
/// `controllers` says), else each group: `[static] robot 1 (anchor);
/// python3 flock.py robots 2-30`.
pub fn in_words(controller: &str, groups: &[ControllerGroup], anchor: u32) -> String {
    if groups.is_empty() {
        return format!("[{controller}]");
    }
    let mut words: Vec<String> = groups
        .iter()
        .take(NAMED_GROUPS)
        .map(|g| {
            let what = match &g.ran_by {
                RanBy::RobotAgent(kind) => format!("[{}]", kind.as_str()),
                RanBy::Program(label) => label.clone(),
            };
            let anchor = if anchor != 0 && g.robots == [anchor] {
                " (anchor)"
            } else {
                ""
            };
            format!("{what} {}{anchor}", robots_in_words(&g.robots))
        })
        .collect();
    if groups.len() > NAMED_GROUPS {
        words.push(format!(
            "{} more (every one in summary.json)",
            groups.len() - NAMED_GROUPS
        ));
    }
    words.join("; ")
}

/// `robot 3`, or `robots 2-30, 35`: ids in order, runs of consecutive ids
/// as ranges.
pub fn robots_in_words(ids: &[u32]) -> String {
    let mut runs: Vec<(u32, u32)> = Vec::new();
    for &id in ids {
        match runs.last_mut() {
            Some((_, last)) if last.checked_add(1) == Some(id) => *last = id,
            _ => runs.push((id, id)),
        }
    }
    let shown: Vec<String> = runs
        .iter()
        .map(|&(a, b)| match b - a {
            0 => a.to_string(),
            1 => format!("{a}, {b}"),
            _ => format!("{a}-{b}"),
        })
        .collect();
    let noun = if ids.len() == 1 { "robot" } else { "robots" };
    format!("{noun} {}", shown.join(", "))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn program(label: &str) -> RanBy {
        RanBy::Program(label.into())
    }

    #[test]
    fn robots_are_grouped_by_what_ran_them_in_order_of_their_first() {
        let groups = group(6, |id| match id {
            1 => RanBy::RobotAgent(ControllerKind::Static),
            2 | 5 => program("python3 a.py"),
            _ => RanBy::RobotAgent(ControllerKind::P),
        });
        let robots: Vec<&[u32]> = groups.iter().map(|g| &g.robots[..]).collect();
        assert_eq!(robots, [&[1][..], &[2, 5], &[3, 4, 6]]);
        assert_eq!(groups[1].ran_by, program("python3 a.py"));
    }

    #[test]
    fn ids_read_as_ranges() {
        assert_eq!(robots_in_words(&[3]), "robot 3");
        assert_eq!(robots_in_words(&[2, 3]), "robots 2, 3");
        assert_eq!(
            robots_in_words(&[2, 3, 4, 5, 7, 9, 10, 11]),
            "robots 2-5, 7, 9-11"
        );
        assert_eq!(
            robots_in_words(&[u32::MAX - 1, u32::MAX]),
            "robots 4294967294, 4294967295"
        );
    }

    #[test]
    fn the_words_name_each_group_the_anchor_and_count_beyond_the_limit() {
        assert_eq!(in_words("P", &[], 1), "[P]");
        let groups = group(30, |id| match id {
            1 => RanBy::RobotAgent(ControllerKind::Static),
            _ => program("python3 flock.py"),
        });
        assert_eq!(
            in_words("P", &groups, 1),
            "[static] robot 1 (anchor); python3 flock.py robots 2-30"
        );
        // Without an anchor, robot 1 is only robot 1.
        assert_eq!(
            in_words("P", &groups, 0),
            "[static] robot 1; python3 flock.py robots 2-30"
        );
        let many = group(9, |id| program(&format!("agent{id}")));
        let words = in_words("P", &many, 0);
        assert!(
            words.starts_with("agent1 robot 1; agent2 robot 2;"),
            "{words}"
        );
        assert!(
            words.ends_with("; agent6 robot 6; 3 more (every one in summary.json)"),
            "{words}"
        );
    }

    #[test]
    fn a_group_reads_as_json_with_its_kind_or_program_and_back() {
        let groups = vec![
            ControllerGroup {
                ran_by: RanBy::RobotAgent(ControllerKind::Static),
                robots: vec![1],
            },
            ControllerGroup {
                ran_by: program("python3 flock.py"),
                robots: vec![2, 3],
            },
        ];
        let json = serde_json::to_string(&groups).unwrap();
        assert_eq!(
            json,
            r#"[{"robot_agent":"static","robots":[1]},{"program":"python3 flock.py","robots":[2,3]}]"#
        );
        let back: Vec<ControllerGroup> = serde_json::from_str(&json).unwrap();
        assert_eq!(back, groups);
    }
}

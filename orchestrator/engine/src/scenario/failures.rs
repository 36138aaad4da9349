//! The scenario's failure schedule (`[[failure]]`) and its jams
//! (`[[jam]]`): their typed form and validation.

use std::fmt;

use serde::de::{self, Visitor};
use serde::{Deserialize, Deserializer, Serialize, Serializer};

use super::ScenarioError;
use super::error::{ensure, invalid};

/// What a failure destroys: `kill = 7` (a robot id), or a kind the world
/// picks from the true state: `kill = "cut-vertex"`, `"random"`,
/// `"max-degree"` or `"area"`. Typed, so a new kind must be given its arm
/// wherever kinds are told apart.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kill {
    Robot(u32),
    CutVertex,
    Random,
    MaxDegree,
    Area,
}

impl Kill {
    /// Every kind but a robot id, with the word that names it.
    pub const WORDS: [(&'static str, Kill); 4] = [
        ("cut-vertex", Kill::CutVertex),
        ("random", Kill::Random),
        ("max-degree", Kill::MaxDegree),
        ("area", Kill::Area),
    ];

    /// The word a scenario names this kind by (none for a robot id).
    pub fn word(self) -> Option<&'static str> {
        Self::WORDS
            .iter()
            .find(|(_, k)| *k == self)
            .map(|(w, _)| *w)
    }

    fn from_word(word: &str) -> Option<Self> {
        Self::WORDS
            .iter()
            .find(|(w, _)| *w == word)
            .map(|(_, k)| *k)
    }
}

/// What `kill` takes, for messages.
const KILL_EXPECTED: &str =
    "a robot id or one of \"cut-vertex\", \"random\", \"max-degree\", \"area\"";

impl Serialize for Kill {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        match (self, self.word()) {
            (Kill::Robot(id), _) => serializer.serialize_u32(*id),
            (_, Some(word)) => serializer.serialize_str(word),
            (_, None) => unreachable!("every kind but a robot id has a word"),
        }
    }
}

impl<'de> Deserialize<'de> for Kill {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        struct KillVisitor;
        impl Visitor<'_> for KillVisitor {
            type Value = Kill;
            fn expecting(&self, f: &mut fmt::Formatter) -> fmt::Result {
                f.write_str(KILL_EXPECTED)
            }
            fn visit_i64<E: de::Error>(self, id: i64) -> Result<Kill, E> {
                u32::try_from(id)
                    .map(Kill::Robot)
                    .map_err(|_| E::custom(format!("kill = {id}: expected {KILL_EXPECTED}")))
            }
            fn visit_u64<E: de::Error>(self, id: u64) -> Result<Kill, E> {
                u32::try_from(id)
                    .map(Kill::Robot)
                    .map_err(|_| E::custom(format!("kill = {id}: expected {KILL_EXPECTED}")))
            }
            fn visit_str<E: de::Error>(self, word: &str) -> Result<Kill, E> {
                Kill::from_word(word)
                    .ok_or_else(|| E::custom(format!("kill = {word:?}: expected {KILL_EXPECTED}")))
            }
        }
        deserializer.deserialize_any(KillVisitor)
    }
}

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
    /// A cut-vertex kill with `repeat = true`.
    pub fn is_adversary(&self) -> bool {
        self.kill == Kill::CutVertex && self.repeat == Some(true)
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
        if let Kill::Robot(id) = f.kill
            && !(1..=n).contains(&id)
        {
            return Err(invalid(
                &key("kill"),
                id,
                format!("no such robot: ids are 1..={n}"),
            ));
        }
        validate_count_and_repeat(f, n, &key)?;
        if let Some(fallback) = &f.fallback {
            if f.kill != Kill::CutVertex {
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
        if f.kill != Kill::CutVertex {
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
        if !(f.kill == Kill::Random || f.is_adversary()) {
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
    if f.kill != Kill::Area {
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

#[cfg(test)]
mod tests {
    use crate::scenario::from_toml_str;

    #[test]
    fn failures_and_jams_are_validated_naming_the_key() {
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
            ("[[failure]]\nat_s = 5.0\nkill = \"explosion\"\n".into(), "kill = \"explosion\": expected a robot id or one of"),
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

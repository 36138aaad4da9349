//! The result of one run: `swarm run --json` prints exactly a [`Summary`],
//! `--out DIR` writes it as `summary.json`, a recording carries it, and a
//! campaign's `runs.jsonl` holds one per completed run.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use swarm_model::Corrections;
use swarm_model::DVec3;
use swarm_model::area::{Jam, Sphere};

use crate::ResultsError;
use crate::controllers::{self, ControllerGroup};

/// A robot destroyed during the run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct DeathEvent {
    /// The first tick at which it was dead.
    pub tick: u64,
    pub robot: u32,
    /// "scheduled", "cut-vertex", "random", "max-degree", "area" (the
    /// schedule), "died" (its process ended on its own or was killed from
    /// outside), "timeout".
    pub cause: String,
    /// How the process ended, as far as the orchestrator knows.
    pub how: String,
}

/// One jam of the run (`[[jam]]`) and the robots it silenced.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct JamEvent {
    /// Active from this tick up to (not including) `until_tick`.
    pub tick: u64,
    pub until_tick: u64,
    pub center_km: [f64; 3],
    pub radius_km: f64,
    /// Every robot it jammed at some tick, by id.
    pub robots: Vec<u32>,
    /// The most robots it jammed at one tick.
    pub most_at_once: u32,
}

impl JamEvent {
    /// The record of `jam` before it has silenced anyone.
    pub fn new(jam: &Jam) -> Self {
        Self {
            tick: jam.from_tick,
            until_tick: jam.until_tick,
            center_km: jam.sphere.center.to_array(),
            radius_km: jam.sphere.radius_km,
            robots: Vec::new(),
            most_at_once: 0,
        }
    }

    /// The jam as the model applies it.
    pub fn jam(&self) -> Jam {
        Jam {
            from_tick: self.tick,
            until_tick: self.until_tick,
            sphere: Sphere {
                center: DVec3::from_array(self.center_km),
                radius_km: self.radius_km,
            },
        }
    }
}

/// One split: the tick at which the weak components grew, how many there
/// were then, and when (if ever) the live robots were one component again.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Split {
    pub tick: u64,
    pub components: u32,
    pub recovered_tick: Option<u64>,
    pub time_to_recover_s: Option<f64>,
}

/// The paper's anchor, for summaries written before `anchor` was one of
/// their fields.
fn paper_anchor() -> u32 {
    1
}

/// The paper's δ, likewise.
fn paper_rendezvous_km() -> f64 {
    3.0
}

/// Maps are keyed by robot id (as strings, JSON's only key type) and
/// sorted, so the same run serialises to the same bytes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    pub success: bool,
    /// The run was stopped by a signal (Ctrl-C, SIGTERM, SIGHUP, SIGQUIT)
    /// after tick `ticks`: every score is of ticks 0 to `ticks`, and
    /// `success` is false. Absent when the run ended by itself.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub interrupted: bool,
    /// Tr = k·dt at the tick the rendezvous test passed; null on failure.
    pub rendezvous_time_s: Option<f64>,
    /// Control steps executed (the final frame's tick).
    pub ticks: u64,
    pub robots: u32,
    /// Robots alive at the end.
    pub alive: u32,
    /// robot-agent's controller: what every robot no `[[agent]]` names
    /// runs (the anchor `static`).
    pub controller: String,
    /// What ran which robots (robot-agent's kind, or an `[[agent]]`'s
    /// program), when an `[[agent]]` ran some; absent otherwise, since
    /// `controller` then says it all.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub controllers: Vec<ControllerGroup>,
    pub seed: u64,
    /// Tc: wall-clock seconds from the start signal to the final frame.
    pub wall_s: f64,
    /// Wall-clock seconds to start the run's processes until all were ready.
    pub startup_s: f64,
    pub horizon_s: f64,
    /// A planar run (`[dynamics] planar`): every z stayed as it started.
    /// Absent from a 3D run's.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub planar: bool,
    /// δ: the rendezvous threshold the run was tested against.
    #[serde(default = "paper_rendezvous_km")]
    pub rendezvous_km: f64,
    /// The static robot's id (0: none).
    #[serde(default = "paper_anchor")]
    pub anchor: u32,
    /// S_i at the final tick.
    pub final_ranges_km: BTreeMap<String, f64>,
    /// Σ over the ticks sensed of (S_i/S_u)^4.
    pub radar_energy: BTreeMap<String, f64>,
    /// Commands the world corrected, summed over robots.
    pub corrected_commands: Corrections,
    /// The same, for each robot that needed any correction.
    pub corrected_commands_by_robot: BTreeMap<String, Corrections>,
    /// An agent's own values (`context.log`) the orchestrator dropped, by
    /// robot and why; absent when none was.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub dropped_agent_values: BTreeMap<String, crate::DroppedValues>,
    /// Robots destroyed, in order of tick then id.
    pub deaths: Vec<DeathEvent>,
    /// Ticks at which a scheduled cut-vertex kill found no cut vertex.
    pub no_cut_vertex_ticks: Vec<u64>,
    /// Whether the true graph's weak components ever grew.
    pub split: bool,
    /// Whether every split was followed by one component again.
    pub recovered: bool,
    /// The last split's time to recover, null if none or never.
    pub time_to_recover_s: Option<f64>,
    pub splits: Vec<Split>,
    /// How badly and for how long the swarm was split (absent from
    /// summaries written before it: read as never split).
    #[serde(default)]
    pub resilience: Resilience,
    /// The jams and whom they silenced (absent without jams).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub jams: Vec<JamEvent>,
    /// How the run kept time (wall-clock figures; absent from summaries
    /// written before it was measured).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub timing: Option<crate::Timing>,
    /// What was done to the run while it ran (`swarm control`, the live
    /// view's `/control`), in order; absent when nothing was.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interventions: Vec<Intervention>,
    /// The task's own scores (MODEL.md "Tasks"), for a task other than
    /// the paper's rendezvous, whose are the fields above; and a score
    /// command's (`[task] score`) beside them, or its error.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub task: Option<crate::TaskScores>,
    /// The radio's splits over its own graph and its messages (a run with
    /// `[radio]` only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radio: Option<crate::RadioSummary>,
}

/// One steering request the world applied.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Intervention {
    /// The tick it took effect at (the world's choice: its next boundary).
    pub tick: u64,
    /// The request in `swarm control`'s words, e.g. `kill cut-vertex`.
    pub what: String,
    /// Who asked: `swarm control` or the live view's client.
    pub by: String,
    /// A kill: the robots destroyed at this tick.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub destroyed: Option<u32>,
    /// An area kill around a robot: where its centre was.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub center_km: Option<[f64; 3]>,
}

/// What a run's splits cost it, beside `split` and `recovered`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Resilience {
    /// The largest weak component's share of the live robots: its
    /// smallest over the ticks, and its mean (per tick in connectivity.csv).
    pub largest_share_min: f64,
    pub largest_share_mean: f64,
    /// The ticks with more than one weak component, times dt.
    pub time_split_s: f64,
    /// Robots alive at the end but not in the anchor's component (without
    /// a live anchor: not in the largest one).
    pub stranded: u32,
    /// Radar energy (as `radar_energy`) spent by all robots from the tick
    /// of the first death or jam on; null when no robot died and none was
    /// jammed.
    pub energy_after_failure: Option<f64>,
}

impl Default for Resilience {
    fn default() -> Self {
        Self {
            largest_share_min: 1.0,
            largest_share_mean: 1.0,
            time_split_s: 0.0,
            stranded: 0,
            energy_after_failure: None,
        }
    }
}

impl Summary {
    /// The task's own scores (none for the rendezvous).
    pub fn task_summary(&self) -> Option<&swarm_model::task::TaskSummary> {
        self.task.as_ref().and_then(|t| t.builtin.as_ref())
    }

    /// Whether the run met its task's criterion at some tick: the
    /// rendezvous's `success`, or another task's own.
    pub fn task_success(&self) -> bool {
        self.task_summary()
            .map_or(self.success, |task| task.outcome().success)
    }

    /// When it first met it (s): the rendezvous time, or another task's
    /// time to success; none if it never did.
    pub fn time_to_success_s(&self) -> Option<f64> {
        match self.task_summary() {
            Some(task) => task.outcome().time_to_success_s,
            None => self.rendezvous_time_s.filter(|_| self.success),
        }
    }

    /// `summary.json`'s text: pretty JSON and a final newline.
    pub fn to_json_pretty(&self) -> String {
        let mut text = serde_json::to_string_pretty(self).expect("a summary always serialises");
        text.push('\n');
        text
    }

    /// The one line `--json` prints.
    pub fn to_json_line(&self) -> String {
        serde_json::to_string(self).expect("a summary always serialises")
    }

    pub fn from_json(path: &Path, text: &str) -> Result<Self, ResultsError> {
        let summary: Self =
            serde_json::from_str(text).map_err(|e| ResultsError::bad_file(path, e.to_string()))?;
        if let Some(key) = summary
            .final_ranges_km
            .keys()
            .chain(summary.radar_energy.keys())
            .find(|k| k.parse::<u32>().is_err())
        {
            return Err(ResultsError::bad_file(
                path,
                format!("a robot map has the key {key:?}, not a robot id"),
            ));
        }
        Ok(summary)
    }

    /// Reads a `summary.json`.
    pub fn read(path: &Path) -> Result<Self, ResultsError> {
        let text = std::fs::read_to_string(path).map_err(|e| ResultsError::read(path, e))?;
        Self::from_json(path, &text)
    }

    /// What ran the robots, in words: `[P]`, or `[static] robot 1
    /// (anchor); python3 flock.py robots 2-30` (the text's and the
    /// figures' one way to say it).
    pub fn controllers_in_words(&self) -> String {
        controllers::in_words(&self.controller, &self.controllers, self.anchor)
    }

    /// The final ranges by robot id, in id order.
    pub fn final_ranges(&self) -> Vec<(u32, f64)> {
        by_id(&self.final_ranges_km)
    }
}

/// A map keyed by robot ids as (id, value) in id order; keys that are not
/// ids are skipped (a read summary has none).
pub fn by_id<V: Copy>(map: &BTreeMap<String, V>) -> Vec<(u32, V)> {
    let mut v: Vec<(u32, V)> = map
        .iter()
        .filter_map(|(k, v)| Some((k.parse().ok()?, *v)))
        .collect();
    v.sort_by_key(|(id, _)| *id);
    v
}

#[cfg(test)]
pub(crate) mod tests {
    use super::*;

    /// A summary with every field set, for the tests of this crate.
    pub(crate) fn example() -> Summary {
        Summary {
            success: true,
            interrupted: false,
            rendezvous_time_s: Some(42.0),
            ticks: 42,
            robots: 3,
            alive: 2,
            controller: "P".into(),
            controllers: Vec::new(),
            seed: 7,
            wall_s: 0.25,
            startup_s: 0.5,
            horizon_s: 300.0,
            planar: false,
            rendezvous_km: 3.0,
            anchor: 2,
            final_ranges_km: BTreeMap::from([
                ("1".into(), 5.0),
                ("10".into(), 15.0),
                ("2".into(), 10.0),
            ]),
            radar_energy: BTreeMap::from([("1".into(), 0.1)]),
            corrected_commands: Corrections {
                nonfinite: 1,
                ..Corrections::default()
            },
            corrected_commands_by_robot: BTreeMap::new(),
            dropped_agent_values: BTreeMap::new(),
            deaths: vec![DeathEvent {
                tick: 5,
                robot: 3,
                cause: "random".into(),
                how: "killed by the orchestrator (SIGKILL)".into(),
            }],
            no_cut_vertex_ticks: vec![],
            split: true,
            recovered: false,
            time_to_recover_s: None,
            splits: vec![Split {
                tick: 5,
                components: 2,
                recovered_tick: None,
                time_to_recover_s: None,
            }],
            resilience: Resilience {
                largest_share_min: 0.5,
                largest_share_mean: 0.75,
                time_split_s: 3.0,
                stranded: 2,
                energy_after_failure: Some(1.25),
            },
            jams: vec![JamEvent {
                tick: 30,
                until_tick: 60,
                center_km: [10.0, 10.0, 10.0],
                radius_km: 4.0,
                robots: vec![3, 7],
                most_at_once: 2,
            }],
            timing: None,
            interventions: Vec::new(),
            task: None,
            radio: None,
        }
    }

    #[test]
    fn a_summary_reads_back_equal_and_ids_sort_numerically() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("summary.json");
        let s = example();
        std::fs::write(&path, s.to_json_pretty()).unwrap();
        assert_eq!(Summary::read(&path).unwrap(), s);
        assert_eq!(s.final_ranges(), [(1, 5.0), (2, 10.0), (10, 15.0)]);
    }

    #[test]
    fn only_an_interrupted_summary_says_so() {
        let complete = example();
        assert!(!complete.to_json_line().contains("interrupted"));
        let interrupted = Summary {
            success: false,
            interrupted: true,
            ..example()
        };
        let text = interrupted.to_json_pretty();
        assert!(text.contains("\"interrupted\": true"), "{text}");
        let read = Summary::from_json(Path::new("s.json"), &text).unwrap();
        assert_eq!(read, interrupted);
    }

    #[test]
    fn controllers_and_planar_are_written_only_when_they_say_something() {
        let plain = example().to_json_pretty();
        assert!(
            !plain.contains("controllers") && !plain.contains("planar"),
            "{plain}"
        );
        let s = Summary {
            planar: true,
            controllers: controllers::group(3, |id| match id {
                1 => crate::RanBy::RobotAgent(swarm_model::ControllerKind::Static),
                _ => crate::RanBy::Program("python3 a.py".into()),
            }),
            ..example()
        };
        let text = s.to_json_pretty();
        assert!(text.contains("\"planar\": true"), "{text}");
        assert!(text.contains("\"program\": \"python3 a.py\""), "{text}");
        assert_eq!(Summary::from_json(Path::new("s.json"), &text).unwrap(), s);
        // The anchor is robot 2 here: robot 1 is not marked.
        assert_eq!(
            s.controllers_in_words(),
            "[static] robot 1; python3 a.py robots 2, 3"
        );
        assert_eq!(example().controllers_in_words(), "[P]");
    }

    #[test]
    fn an_older_summary_without_anchor_or_delta_reads_with_the_papers() {
        let mut json: serde_json::Value = serde_json::to_value(example()).unwrap();
        let obj = json.as_object_mut().unwrap();
        obj.remove("anchor");
        obj.remove("rendezvous_km");
        let s = Summary::from_json(Path::new("old.json"), &json.to_string()).unwrap();
        assert_eq!((s.anchor, s.rendezvous_km), (1, 3.0));
    }

    #[test]
    fn a_bad_summary_is_named() {
        for text in ["{", "{\"success\": true}"] {
            let err = Summary::from_json(Path::new("x/summary.json"), text).unwrap_err();
            assert!(err.to_string().contains("x/summary.json"), "{err}");
        }
        let mut json = serde_json::to_value(example()).unwrap();
        json["final_ranges_km"]["robot"] = 1.0.into();
        let err = Summary::from_json(Path::new("s.json"), &json.to_string()).unwrap_err();
        assert!(err.to_string().contains("\"robot\""), "{err}");
    }
}

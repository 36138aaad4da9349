//! The connectivity timeline of one run and its split/recovery scores
//! (MODEL.md "Connectivity under failures"), from the recorded frames alone:
//! pure, like `score.rs`, so they can be re-derived from `trajectory.csv`.

use std::fmt::Write as _;

use swarm_model::graph;

use crate::score::Frame;

/// The true graph's components at one tick, among its live robots.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Connectivity {
    pub tick: u64,
    pub alive: u32,
    pub weak: u32,
    pub strong: u32,
}

/// Components of each frame's true graph among its live robots.
pub fn timeline(frames: &[Frame]) -> Vec<Connectivity> {
    frames
        .iter()
        .map(|frame| {
            let alive: Vec<bool> = frame.bodies.iter().map(|b| b.is_alive()).collect();
            let adj = frame.adjacency();
            Connectivity {
                tick: frame.tick,
                alive: alive.iter().filter(|&&a| a).count() as u32,
                weak: graph::weak_components(&adj, &alive) as u32,
                strong: graph::strong_components(&adj, &alive) as u32,
            }
        })
        .collect()
}

/// One split: the tick at which the weak components grew, how many there
/// were then, and when (if ever) the live robots were one component again.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Split {
    pub tick: u64,
    pub components: u32,
    pub recovered_tick: Option<u64>,
    pub time_to_recover_s: Option<f64>,
}

/// A run's splits and whether it recovered from them.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize, Default)]
pub struct SplitScores {
    pub splits: Vec<Split>,
    /// Any split happened.
    pub split: bool,
    /// Every split recovered (false when there was none).
    pub recovered: bool,
    /// The last split's time to recover (None if none or not recovered).
    pub time_to_recover_s: Option<f64>,
}

/// MODEL.md: a split is a tick at which the number of weak components of
/// the live robots GROWS compared with the previous tick (so the first
/// tick, with nothing before it, is never one: a deployment that starts
/// split has no split); recovery is the first later tick with ONE
/// component. Times are ticks × `dt_s`.
pub fn split_scores(timeline: &[Connectivity], dt_s: f64) -> SplitScores {
    let splits: Vec<Split> = timeline
        .windows(2)
        .enumerate()
        .filter(|(_, w)| w[1].weak > w[0].weak)
        .map(|(k, w)| {
            let at = w[1];
            let recovered_tick = timeline[k + 2..]
                .iter()
                .find(|c| c.weak == 1)
                .map(|c| c.tick);
            Split {
                tick: at.tick,
                components: at.weak,
                recovered_tick,
                time_to_recover_s: recovered_tick.map(|r| (r - at.tick) as f64 * dt_s),
            }
        })
        .collect();
    SplitScores {
        split: !splits.is_empty(),
        recovered: !splits.is_empty() && splits.iter().all(|s| s.recovered_tick.is_some()),
        time_to_recover_s: splits.last().and_then(|s| s.time_to_recover_s),
        splits,
    }
}

/// connectivity.csv: header `tick,alive,weak_components,strong_components`,
/// one row per tick.
pub fn connectivity_csv(timeline: &[Connectivity]) -> String {
    let mut out = String::with_capacity(24 * timeline.len() + 48);
    out.push_str("tick,alive,weak_components,strong_components\n");
    for c in timeline {
        let _ = writeln!(out, "{},{},{},{}", c.tick, c.alive, c.weak, c.strong);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;
    use swarm_model::{Body, Corrections};
    use swarm_protocol::{BodyState, RunStatus};

    fn frame(tick: u64, bodies: &[Body]) -> Frame {
        Frame {
            tick,
            published_ns: 0,
            status: RunStatus::Running,
            no_cut_vertex: 0,
            bodies: bodies
                .iter()
                .map(|b| BodyState::new(b, &Corrections::default()))
                .collect(),
        }
    }

    fn at_x(x: f64) -> Body {
        Body::new(DVec3::new(x, 0.0, 0.0), 5.0)
    }

    fn dead(mut body: Body) -> Body {
        body.destroy(swarm_model::DeathCause::Random);
        body
    }

    /// A timeline from weak counts alone, ticks 0, 1, ...
    fn weak(counts: &[u32]) -> Vec<Connectivity> {
        counts
            .iter()
            .enumerate()
            .map(|(tick, &weak)| Connectivity {
                tick: tick as u64,
                alive: 5,
                weak,
                strong: weak,
            })
            .collect()
    }

    #[test]
    fn timeline_counts_live_robots_and_components() {
        // A path 0-4-8 km; then its middle dies; then robot 1 sees robot 3
        // one way only (range 9 km) with robot 2 still dead.
        let path = [at_x(0.0), at_x(4.0), at_x(8.0)];
        let cut = [path[0], dead(path[1]), path[2]];
        let mut one_way = cut;
        one_way[0].range_km = 9.0;
        let t = timeline(&[frame(0, &path), frame(1, &cut), frame(2, &one_way)]);
        let row = |tick, alive, weak, strong| Connectivity {
            tick,
            alive,
            weak,
            strong,
        };
        assert_eq!(t, vec![row(0, 3, 1, 1), row(1, 2, 2, 2), row(2, 2, 1, 2)]);
    }

    #[test]
    fn no_split() {
        let s = split_scores(&weak(&[1, 1, 1]), 1.0);
        assert_eq!(s, SplitScores::default());
        assert!(!s.split && !s.recovered && s.time_to_recover_s.is_none());
        assert_eq!(split_scores(&[], 1.0), SplitScores::default());
    }

    #[test]
    fn split_then_recovery_is_timed_in_seconds() {
        let s = split_scores(&weak(&[1, 1, 2, 2, 2, 1, 1]), 0.5);
        assert_eq!(
            s.splits,
            vec![Split {
                tick: 2,
                components: 2,
                recovered_tick: Some(5),
                time_to_recover_s: Some(1.5),
            }]
        );
        assert!(s.split && s.recovered);
        assert_eq!(s.time_to_recover_s, Some(1.5));
    }

    #[test]
    fn split_never_recovered() {
        let s = split_scores(&weak(&[1, 2, 2, 2]), 1.0);
        assert_eq!(s.splits.len(), 1);
        assert_eq!(s.splits[0].recovered_tick, None);
        assert!(s.split && !s.recovered);
        assert_eq!(s.time_to_recover_s, None);
    }

    #[test]
    fn two_splits_each_recover_and_the_last_is_reported() {
        let s = split_scores(&weak(&[1, 2, 1, 1, 2, 2, 2, 1]), 1.0);
        let recoveries: Vec<_> = s
            .splits
            .iter()
            .map(|x| (x.tick, x.recovered_tick, x.time_to_recover_s))
            .collect();
        assert_eq!(
            recoveries,
            vec![(1, Some(2), Some(1.0)), (4, Some(7), Some(3.0))]
        );
        assert!(s.recovered);
        assert_eq!(s.time_to_recover_s, Some(3.0));
        // The first recovered, the second did not: not recovered.
        let s = split_scores(&weak(&[1, 2, 1, 2, 2]), 1.0);
        assert_eq!(s.splits.len(), 2);
        assert!(s.split && !s.recovered);
        assert_eq!(s.time_to_recover_s, None);
    }

    #[test]
    fn only_growth_is_a_split() {
        // 2 → 1 is a recovery; 1 → 3 is one split with 3 components; 3 → 2
        // is no split, and recovery waits for 1.
        let s = split_scores(&weak(&[2, 1, 3, 2, 1]), 1.0);
        assert_eq!(
            s.splits,
            vec![Split {
                tick: 2,
                components: 3,
                recovered_tick: Some(4),
                time_to_recover_s: Some(2.0),
            }]
        );
        // Growing again before recovery is a second split, same recovery.
        let s = split_scores(&weak(&[1, 2, 3, 1]), 1.0);
        let ticks: Vec<_> = s.splits.iter().map(|x| (x.tick, x.components)).collect();
        assert_eq!(ticks, vec![(1, 2), (2, 3)]);
        assert!(s.splits.iter().all(|x| x.recovered_tick == Some(3)));
    }

    #[test]
    fn a_lone_edge_robot_dying_is_not_a_split() {
        // 0-4-8-12 km path; the end robot dies and the rest stay connected.
        let line = [at_x(0.0), at_x(4.0), at_x(8.0), at_x(12.0)];
        let mut after = line;
        after[3] = dead(after[3]);
        let t = timeline(&[frame(0, &line), frame(1, &after)]);
        assert_eq!((t[1].alive, t[1].weak), (3, 1));
        assert!(!split_scores(&t, 1.0).split);
        // Its middle robot dying is.
        let mut cut = line;
        cut[1] = dead(cut[1]);
        let t = timeline(&[frame(0, &line), frame(1, &cut)]);
        assert_eq!(split_scores(&t, 1.0).splits[0].components, 2);
    }

    #[test]
    fn csv_has_a_header_and_one_row_per_tick() {
        let t = vec![
            Connectivity {
                tick: 0,
                alive: 9,
                weak: 1,
                strong: 1,
            },
            Connectivity {
                tick: 1,
                alive: 8,
                weak: 2,
                strong: 3,
            },
        ];
        assert_eq!(
            connectivity_csv(&t),
            "tick,alive,weak_components,strong_components\n0,9,1,1\n1,8,2,3\n"
        );
    }
}

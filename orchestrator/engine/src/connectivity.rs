//! The connectivity of one run (the model's "Connectivity under failures"):
//! each tick's true graph and its components, and the splits and
//! recoveries, followed tick by tick as frames arrive.

use swarm_model::{Body, graph};
use swarm_results::{ConnectivityRow, Split};

/// The true graph at `tick` (out-neighbours by index) and its components
/// among the live robots.
pub fn of_tick(tick: u64, bodies: &[Body]) -> (ConnectivityRow, Vec<Vec<usize>>) {
    let adjacency = graph::adjacency(bodies);
    let jammed = bodies.iter().filter(|b| b.jammed).count() as u32;
    (row_of(tick, bodies, &adjacency, jammed), adjacency)
}

/// The components of a graph (`adjacency`, out-neighbours by index) among
/// the live robots at `tick`, with `jammed` robots silenced: the sensing
/// graph's row, or the radio graph's ([`crate::radio`]).
pub fn row_of(
    tick: u64,
    bodies: &[Body],
    adjacency: &[Vec<usize>],
    jammed: u32,
) -> ConnectivityRow {
    let alive: Vec<bool> = bodies.iter().map(Body::is_alive).collect();
    let labels = graph::weak_labels(adjacency, &alive);
    ConnectivityRow {
        tick,
        alive: alive.iter().filter(|&&a| a).count() as u32,
        weak_components: graph::component_count(&labels) as u32,
        strong_components: graph::strong_components(adjacency, &alive) as u32,
        largest_share: graph::largest_component_share(&labels),
        jammed,
    }
}

/// A run's splits and whether it recovered from them.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct SplitScores {
    pub splits: Vec<Split>,
    /// Any split happened.
    pub split: bool,
    /// Every split recovered (false when there was none).
    pub recovered: bool,
    /// The last split's time to recover (None if none or not recovered).
    pub time_to_recover_s: Option<f64>,
}

/// Follows the splits of a run: a split is a tick at which the number of
/// weak components of the live robots GROWS compared with the previous
/// tick; recovery is the first later tick with ONE component. The first
/// tick has nothing before it but the deployment: a deployment that starts
/// split has no split, while failures or jams at tick 0 that split it are
/// one (see [`SplitTracker::before_first_tick`]). It keeps only the
/// splits, not the timeline.
#[derive(Debug, Clone)]
pub struct SplitTracker {
    dt_s: f64,
    previous_weak: Option<u32>,
    splits: Vec<Split>,
}

impl SplitTracker {
    /// Times are ticks × `dt_s`.
    pub fn new(dt_s: f64) -> Self {
        Self {
            dt_s,
            previous_weak: None,
            splits: Vec::new(),
        }
    }

    /// The weak components of the deployment before tick 0's failures and
    /// jams, which the first row is compared with.
    pub fn before_first_tick(&mut self, weak: u32) {
        self.previous_weak = Some(weak);
    }

    /// The next tick's row.
    pub fn observe(&mut self, row: &ConnectivityRow) {
        let weak = row.weak_components;
        if self.previous_weak.is_some_and(|previous| weak > previous) {
            self.splits.push(Split {
                tick: row.tick,
                components: weak,
                recovered_tick: None,
                time_to_recover_s: None,
            });
        } else if weak == 1 {
            for split in self
                .splits
                .iter_mut()
                .filter(|s| s.recovered_tick.is_none())
            {
                split.recovered_tick = Some(row.tick);
                split.time_to_recover_s = Some((row.tick - split.tick) as f64 * self.dt_s);
            }
        }
        self.previous_weak = Some(weak);
    }

    /// Whether a split is open: one the swarm has not recovered from (yet).
    pub fn is_open(&self) -> bool {
        self.splits.iter().any(|s| s.recovered_tick.is_none())
    }

    pub fn scores(self) -> SplitScores {
        let splits = self.splits;
        SplitScores {
            split: !splits.is_empty(),
            recovered: !splits.is_empty() && splits.iter().all(|s| s.recovered_tick.is_some()),
            time_to_recover_s: splits.last().and_then(|s| s.time_to_recover_s),
            splits,
        }
    }
}

/// The scores of a whole timeline at once.
pub fn split_scores(timeline: &[ConnectivityRow], dt_s: f64) -> SplitScores {
    let mut tracker = SplitTracker::new(dt_s);
    for row in timeline {
        tracker.observe(row);
    }
    tracker.scores()
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::{DVec3, DeathCause};

    fn at_x(x: f64) -> Body {
        Body::new(DVec3::new(x, 0.0, 0.0), 5.0)
    }

    fn dead(mut body: Body) -> Body {
        body.destroy(DeathCause::Random);
        body
    }

    fn timeline(ticks: &[&[Body]]) -> Vec<ConnectivityRow> {
        (0..)
            .zip(ticks)
            .map(|(tick, bodies)| of_tick(tick, bodies).0)
            .collect()
    }

    /// A timeline from weak counts alone, ticks 0, 1, ...
    fn weak(counts: &[u32]) -> Vec<ConnectivityRow> {
        (0..)
            .zip(counts)
            .map(|(tick, &weak)| ConnectivityRow {
                tick,
                alive: 5,
                weak_components: weak,
                strong_components: weak,
                largest_share: 1.0 / f64::from(weak.max(1)),
                jammed: 0,
            })
            .collect()
    }

    #[test]
    fn rows_count_live_robots_and_components() {
        // A path 0-4-8 km; then its middle dies; then robot 1 sees robot 3
        // one way only (range 9 km) with robot 2 still dead.
        let path = [at_x(0.0), at_x(4.0), at_x(8.0)];
        let cut = [path[0], dead(path[1]), path[2]];
        let mut one_way = cut;
        one_way[0].range_km = 9.0;
        let t = timeline(&[&path, &cut, &one_way]);
        let row =
            |tick, alive, weak_components, strong_components, largest_share| ConnectivityRow {
                tick,
                alive,
                weak_components,
                strong_components,
                largest_share,
                jammed: 0,
            };
        assert_eq!(
            t,
            vec![
                row(0, 3, 1, 1, 1.0),
                row(1, 2, 2, 2, 0.5),
                row(2, 2, 1, 2, 1.0)
            ]
        );
        let (_, adjacency) = of_tick(2, &one_way);
        assert_eq!(adjacency, vec![vec![2], vec![], vec![]]);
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
        let t = timeline(&[&line, &after]);
        assert_eq!((t[1].alive, t[1].weak_components), (3, 1));
        assert!(!split_scores(&t, 1.0).split);
        // Its middle robot dying is.
        let mut cut = line;
        cut[1] = dead(cut[1]);
        let t = timeline(&[&line, &cut]);
        assert_eq!(split_scores(&t, 1.0).splits[0].components, 2);
    }
}

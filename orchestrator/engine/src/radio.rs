//! The radio of one run (`[radio]` only), scored tick by tick as frames
//! arrive: each tick's radio graph (the model's [`Medium::graph`], the
//! same rule the radar delivers by) and its components, the splits and
//! recoveries over it, and the medium's tallies joined to their tick. Pure:
//! frames and tallies in, rows and a [`RadioSummary`] out.

use std::collections::VecDeque;

use swarm_model::Body;
use swarm_model::radio::Medium;
use swarm_protocol::RadioTally;
use swarm_results::{ConnectivityRow, RadioCounts, RadioRow, RadioSummary};

use crate::connectivity::{SplitTracker, row_of};

/// Tallies of ticks not yet joined to their row: the radar publishes a
/// tick's before the world steps, so at most a couple wait.
const WAITING_TALLIES: usize = 64;

#[derive(Debug, Clone)]
pub struct RadioScorer {
    medium: Medium,
    dt_s: f64,
    splits: SplitTracker,
    share_min: f64,
    share_sum: f64,
    observed: u64,
    split_ticks: u64,
    /// This tick's radio graph when it is not the sensing graph (none: it
    /// is, and the scorer's sensing graph serves for both).
    graph: Option<Vec<Vec<usize>>>,
    /// The last tick's row, waiting for its tally.
    pending: Option<RadioRow>,
    tallies: VecDeque<(u64, Vec<RadioTally>)>,
    by_robot: Vec<RadioCounts>,
    completed: Vec<RadioRow>,
}

impl RadioScorer {
    pub fn new(medium: Medium, robots: usize, dt_s: f64) -> Self {
        Self {
            medium,
            dt_s,
            splits: SplitTracker::new(dt_s),
            share_min: 1.0,
            share_sum: 0.0,
            observed: 0,
            split_ticks: 0,
            graph: None,
            pending: None,
            tallies: VecDeque::new(),
            by_robot: vec![RadioCounts::default(); robots],
            completed: Vec::new(),
        }
    }

    /// The radar's tally of `tick`.
    pub fn take_tally(&mut self, tick: u64, tallies: &[RadioTally]) {
        if self.tallies.len() == WAITING_TALLIES {
            self.tallies.pop_front();
        }
        self.tallies.push_back((tick, tallies.to_vec()));
    }

    /// The rows the last frame completed.
    pub fn completed(&self) -> &[RadioRow] {
        &self.completed
    }

    /// This tick's radio graph (out-neighbours by index), given the tick's
    /// sensing graph.
    pub fn graph<'a>(&'a self, sensing: &'a [Vec<usize>]) -> &'a [Vec<usize>] {
        self.graph.as_deref().unwrap_or(sensing)
    }

    /// The radio graph's components at `tick` (as the sensing graph's,
    /// its silenced robots as the jammed), and its row; `sensing`, the
    /// sensing graph's, when the radio graph is that graph.
    fn row(
        &self,
        tick: u64,
        bodies: &[Body],
        adjacency: &[Vec<usize>],
        sensing: Option<&ConnectivityRow>,
    ) -> (ConnectivityRow, RadioRow) {
        let silenced = (0..bodies.len())
            .filter(|&i| bodies[i].is_alive() && !self.medium.is_on(tick, bodies, i))
            .count() as u32;
        let c = match sensing {
            Some(row) => ConnectivityRow {
                jammed: silenced,
                ..*row
            },
            None => row_of(tick, bodies, adjacency, silenced),
        };
        let row = RadioRow {
            tick,
            alive: c.alive,
            links: adjacency.iter().map(|out| out.len() as u32).sum(),
            weak_components: c.weak_components,
            strong_components: c.strong_components,
            largest_share: c.largest_share,
            silenced,
            sent: 0,
            heard: 0,
            lost: 0,
            refused: 0,
            late: 0,
        };
        (c, row)
    }

    /// Takes the frame of `tick` (`running`: not the final one) and its
    /// sensing graph's row and adjacency; returns the rows it completed:
    /// the last tick's, its tally joined, and at the final tick that one
    /// too (no message is sent at it).
    pub fn observe(
        &mut self,
        tick: u64,
        bodies: &[Body],
        running: bool,
        sensing: (&ConnectivityRow, &[Vec<usize>]),
    ) -> &[RadioRow] {
        self.observe_tick(tick, bodies, running, sensing);
        &self.completed
    }

    fn observe_tick(
        &mut self,
        tick: u64,
        bodies: &[Body],
        running: bool,
        sensing: (&ConnectivityRow, &[Vec<usize>]),
    ) {
        self.completed.clear();
        if let Some(mut row) = self.pending.take() {
            while self.tallies.front().is_some_and(|(t, _)| *t < row.tick) {
                self.tallies.pop_front();
            }
            if let Some((t, tallies)) = self.tallies.front()
                && *t == row.tick
            {
                for (counts, tally) in self.by_robot.iter_mut().zip(tallies) {
                    counts.add(&counts_of(tally));
                    row.sent += tally.sent;
                    row.heard += tally.heard;
                    row.lost += tally.lost;
                    row.refused += tally.refused;
                    row.late += tally.late;
                }
                self.tallies.pop_front();
            }
            self.completed.push(row);
        }
        // Following the radar with no blackout at the tick, the radio graph
        // is the sensing graph (the same rule, MODEL.md "The radio"): taken,
        // not computed again, with its components.
        let same_as_sensing = self.medium.is_sensing_graph_at(tick);
        self.graph = (!same_as_sensing).then(|| self.medium.graph(tick, bodies));
        if tick == 0 && (0..bodies.len()).any(|i| !self.medium.is_on(0, bodies, i)) {
            // Tick 0's failures, jams or blackouts struck the deployment
            // itself: compare with it, every radio on.
            let deployed: Vec<Body> = bodies
                .iter()
                .map(|b| Body::new(b.position, b.range_km))
                .collect();
            let plain = Medium {
                blackouts: Vec::new(),
                ..self.medium.clone()
            };
            let (before, _) = self.row(0, &deployed, &plain.graph(0, &deployed), None);
            self.splits.before_first_tick(before.weak_components);
        }
        let (connectivity, row) = self.row(
            tick,
            bodies,
            self.graph(sensing.1),
            same_as_sensing.then_some(sensing.0),
        );
        self.splits.observe(&connectivity);
        self.share_min = self.share_min.min(row.largest_share);
        self.share_sum += row.largest_share;
        self.observed += 1;
        self.split_ticks += u64::from(running && self.splits.is_open());
        match running {
            true => self.pending = Some(row),
            false => self.completed.push(row),
        }
    }

    pub fn finish(self) -> RadioSummary {
        let scores = self.splits.scores();
        let mut messages = RadioCounts::default();
        let mut by_robot = std::collections::BTreeMap::new();
        for (index, counts) in self.by_robot.iter().enumerate() {
            messages.add(counts);
            if *counts != RadioCounts::default() {
                by_robot.insert((index + 1).to_string(), *counts);
            }
        }
        RadioSummary {
            split: scores.split,
            recovered: scores.recovered,
            time_to_recover_s: scores.time_to_recover_s,
            splits: scores.splits,
            largest_share_min: self.share_min,
            largest_share_mean: match self.observed {
                0 => 1.0,
                n => self.share_sum / n as f64,
            },
            time_split_s: self.split_ticks as f64 * self.dt_s,
            messages,
            by_robot,
        }
    }
}

fn counts_of(tally: &RadioTally) -> RadioCounts {
    RadioCounts {
        sent: tally.sent.into(),
        heard: tally.heard.into(),
        lost: tally.lost.into(),
        refused: tally.refused.into(),
        late: tally.late.into(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::DVec3;
    use swarm_model::radio::RadioRange;

    fn chain(dead_middle: bool) -> Vec<Body> {
        let mut bodies: Vec<Body> = (0..3)
            .map(|i| Body::new(DVec3::new(f64::from(i) * 2.0, 0.0, 0.0), 5.0))
            .collect();
        if dead_middle {
            bodies[1].death = Some(swarm_model::DeathCause::Scheduled);
        }
        bodies
    }

    /// Observes `bodies` at `tick` as the scorer does, with its sensing graph.
    fn observe(
        scorer: &mut RadioScorer,
        tick: u64,
        bodies: &[Body],
        running: bool,
    ) -> Vec<RadioRow> {
        let (row, adjacency) = crate::connectivity::of_tick(tick, bodies);
        scorer
            .observe(tick, bodies, running, (&row, &adjacency))
            .to_vec()
    }

    #[test]
    fn following_the_radar_the_radio_rows_are_the_sensing_graphs_unless_a_blackout_holds() {
        use swarm_model::radio::Blackout;
        // Robot 3 reaches nobody (range 1), 1 and 2 reach each other.
        let mut bodies = chain(false);
        bodies[2].range_km = 1.0;
        bodies[2].position.x = 9.0;
        let blackout = Blackout {
            from_tick: 1,
            until_tick: 2,
            robots: vec![1],
            sphere: None,
        };
        let medium = Medium {
            blackouts: vec![blackout],
            ..Medium::default()
        };
        let mut scorer = RadioScorer::new(medium, 3, 1.0);
        for tick in 0..3 {
            observe(&mut scorer, tick, &bodies, true);
            let graph = scorer.medium.graph(tick, &bodies);
            let sensing = swarm_model::graph::adjacency(&bodies);
            assert_eq!(scorer.graph(&sensing), &graph[..], "tick {tick}");
            let (_, row) = scorer.row(tick, &bodies, &graph, None);
            assert_eq!(scorer.pending.as_ref(), Some(&row), "tick {tick}");
        }
        // Taken from the sensing graph but at the blackout's tick (robot 1
        // off), where it is computed: the same graphs and rows either way.
        assert!(scorer.medium.is_sensing_graph_at(0));
        assert!(!scorer.medium.is_sensing_graph_at(1));
        assert!(scorer.medium.is_sensing_graph_at(2));
    }

    #[test]
    fn rows_wait_for_their_tally_and_a_split_of_the_radio_graph_is_scored() {
        let medium = Medium {
            range: RadioRange::Fixed(2.5),
            ..Medium::default()
        };
        let mut scorer = RadioScorer::new(medium, 3, 1.0);
        assert!(observe(&mut scorer, 0, &chain(false), true).is_empty());
        let tally = RadioTally {
            sent: 1,
            heard: 2,
            ..RadioTally::default()
        };
        scorer.take_tally(0, &[tally; 3]);
        let rows = observe(&mut scorer, 1, &chain(true), true);
        assert_eq!(rows.len(), 1);
        assert_eq!(
            (rows[0].tick, rows[0].links, rows[0].weak_components),
            (0, 4, 1)
        );
        assert_eq!((rows[0].sent, rows[0].heard), (3, 6));
        // The final tick: the last row without a tally, and its own.
        let rows = observe(&mut scorer, 2, &chain(true), false);
        assert_eq!(rows.iter().map(|r| r.tick).collect::<Vec<_>>(), [1, 2]);
        assert_eq!((rows[0].weak_components, rows[0].sent), (2, 0));
        let summary = scorer.finish();
        assert!(summary.split && !summary.recovered);
        assert_eq!(summary.splits[0].tick, 1);
        assert_eq!(summary.messages.sent, 3);
        assert_eq!(summary.by_robot.len(), 3);
        assert_eq!(summary.time_split_s, 1.0);
    }
}

//! The agents' own values (`swarm/agents/values`), kept or dropped: the
//! orchestrator is the authority on them, since an agent in any language
//! can send anything. [`ValueBook`] is the pure part: it takes each sample
//! as it comes, checks every value, holds a tick's values until the frame
//! after the tick has come (a robot sends its values before its command,
//! so by then every value of the tick is in), and hands them out in the
//! order of `agent_values.csv`: by tick, robot, then the order logged.
//!
//! A value is dropped, and counted for its robot, when (first that
//! applies): its name is empty, longer than
//! [`MAX_NAME_BYTES`](swarm_protocol::agent_to_orchestrator::MAX_NAME_BYTES) or not UTF-8;
//! it is NaN or infinite; its name was given already in that tick (the
//! first is kept); it is under a name beyond the robot's first
//! [`MAX_NAMES_PER_ROBOT`] of the run. A whole sample is dropped when it is
//! for a tick already handed out (`late`: realtime, after the tick's
//! cutoff) or one the run cannot have reached (`wrong_tick`); one of
//! another run or of no robot of the run is ignored.

use std::collections::BTreeMap;

use swarm_protocol::agent_to_orchestrator::MAX_NAMES_PER_ROBOT;
use swarm_protocol::services::FRAME_BUFFER;
use swarm_protocol::{AgentValue, AgentValuesHeader};
use swarm_results::{AgentValueRow, DroppedValues};

/// One run's values, as they come.
#[derive(Debug)]
pub struct ValueBook {
    robots: u32,
    run: u64,
    /// Each robot's names this run (index = id − 1), in the order first kept.
    names: Vec<Vec<String>>,
    /// Values of ticks not yet complete, by (tick, robot), in the order
    /// logged.
    pending: BTreeMap<(u64, u32), Vec<(String, f64)>>,
    /// Every tick before this one was handed out.
    next_tick: u64,
    dropped: BTreeMap<u32, DroppedValues>,
    rows: Vec<AgentValueRow>,
}

impl ValueBook {
    pub fn new(robots: u32, run: u64) -> Self {
        Self {
            robots,
            run,
            names: vec![Vec::new(); robots as usize],
            pending: BTreeMap::new(),
            next_tick: 0,
            dropped: BTreeMap::new(),
            rows: Vec::new(),
        }
    }

    fn drop_for(&mut self, robot: u32, count: impl FnOnce(&mut DroppedValues)) {
        count(self.dropped.entry(robot).or_default());
    }

    /// Takes one sample; `newest` is the tick of the newest frame seen.
    pub fn take(&mut self, header: &AgentValuesHeader, values: &[AgentValue], newest: u64) {
        let robot = header.robot;
        if header.run != self.run || robot == 0 || robot > self.robots {
            return;
        }
        if header.unsent > 0 {
            self.drop_for(robot, |d| d.too_many_names += u64::from(header.unsent));
        }
        let all = values.len() as u64;
        if header.tick < self.next_tick {
            return self.drop_for(robot, |d| d.late += all);
        }
        // The world cannot be further ahead of the orchestrator than its
        // frame buffer: a tick beyond that is not one a robot was sent.
        if header.tick > newest + FRAME_BUFFER as u64 + 1 {
            return self.drop_for(robot, |d| d.wrong_tick += all);
        }
        let names = &mut self.names[robot as usize - 1];
        let kept = self.pending.entry((header.tick, robot)).or_default();
        let mut dropped = DroppedValues::default();
        for v in values {
            let Ok(name) = v.name() else {
                dropped.bad_name += 1;
                continue;
            };
            if !v.value.is_finite() {
                dropped.nonfinite += 1;
                continue;
            }
            if kept.iter().any(|(n, _)| n == name) {
                dropped.repeated_name += 1;
                continue;
            }
            if !names.iter().any(|n| n == name) {
                if names.len() >= MAX_NAMES_PER_ROBOT {
                    dropped.too_many_names += 1;
                    continue;
                }
                names.push(name.to_string());
            }
            kept.push((name.to_string(), v.value));
        }
        if kept.is_empty() {
            self.pending.remove(&(header.tick, robot));
        }
        if dropped.total() > 0 {
            self.drop_for(robot, |d| add(d, &dropped));
        }
    }

    /// Frame `tick` has come: the rows of every tick before it, in order.
    pub fn complete(&mut self, tick: u64) -> &[AgentValueRow] {
        self.rows.clear();
        while let Some(entry) = self.pending.first_entry()
            && entry.key().0 < tick
        {
            let ((tick, robot), values) = entry.remove_entry();
            self.rows
                .extend(values.into_iter().map(|(name, value)| AgentValueRow {
                    tick,
                    robot,
                    name,
                    value,
                }));
        }
        self.next_tick = self.next_tick.max(tick);
        &self.rows
    }

    /// What was dropped, by robot id. Values still held are of ticks the
    /// run did not complete: for a run that ended by itself (its final
    /// frame is never sensed, so no robot logs at it) they are counted as
    /// `wrong_tick`; an interrupted run leaves its last tick's values
    /// unwritten, as its velocities.
    pub fn finish(mut self, completed: bool) -> BTreeMap<String, DroppedValues> {
        if completed {
            for ((_, robot), values) in std::mem::take(&mut self.pending) {
                self.drop_for(robot, |d| d.wrong_tick += values.len() as u64);
            }
        }
        self.dropped
            .into_iter()
            .filter(|(_, d)| d.total() > 0)
            .map(|(robot, d)| (robot.to_string(), d))
            .collect()
    }
}

fn add(to: &mut DroppedValues, more: &DroppedValues) {
    to.nonfinite += more.nonfinite;
    to.bad_name += more.bad_name;
    to.repeated_name += more.repeated_name;
    to.too_many_names += more.too_many_names;
    to.late += more.late;
    to.wrong_tick += more.wrong_tick;
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_protocol::agent_to_orchestrator::MAX_NAME_BYTES;

    fn header(robot: u32, tick: u64) -> AgentValuesHeader {
        AgentValuesHeader {
            run: 1,
            tick,
            robot,
            unsent: 0,
        }
    }

    fn v(name: &str, value: f64) -> AgentValue {
        AgentValue::new(name.as_bytes(), value)
    }

    fn rows(book: &mut ValueBook, tick: u64) -> Vec<(u64, u32, String, f64)> {
        book.complete(tick)
            .iter()
            .map(|r| (r.tick, r.robot, r.name.clone(), r.value))
            .collect()
    }

    #[test]
    fn a_tick_is_handed_out_by_robot_in_the_order_logged_once_the_next_frame_came() {
        let mut book = ValueBook::new(3, 1);
        // Robot 3 answers before robot 1; tick 1's values of robot 1 are
        // already in (the world ran ahead).
        book.take(&header(3, 0), &[v("b", 1.0), v("a", 2.0)], 0);
        book.take(&header(1, 0), &[v("z", 3.0)], 0);
        book.take(&header(1, 1), &[v("z", 4.0)], 0);
        assert!(
            rows(&mut book, 0).is_empty(),
            "tick 0 is not complete at frame 0"
        );
        assert_eq!(
            rows(&mut book, 1),
            [
                (0, 1, "z".into(), 3.0),
                (0, 3, "b".into(), 1.0),
                (0, 3, "a".into(), 2.0)
            ]
        );
        assert_eq!(rows(&mut book, 2), [(1, 1, "z".into(), 4.0)]);
        assert!(book.finish(true).is_empty());
    }

    #[test]
    fn bad_values_are_dropped_and_counted_for_their_robot() {
        let mut book = ValueBook::new(2, 1);
        let long = "x".repeat(MAX_NAME_BYTES + 1);
        book.take(
            &header(2, 0),
            &[
                v("ok", 1.0),
                v("nan", f64::NAN),
                v("inf", f64::NEG_INFINITY),
                v(&long, 1.0),
                v("", 1.0),
                AgentValue::new(b"\xc3\x28", 1.0),
                v("ok", 2.0),
            ],
            0,
        );
        // A name at the limit is kept.
        let at_limit = "y".repeat(MAX_NAME_BYTES);
        book.take(&header(1, 0), &[v(&at_limit, 5.0)], 0);
        assert_eq!(
            rows(&mut book, 1),
            [(0, 1, at_limit, 5.0), (0, 2, "ok".into(), 1.0)]
        );
        let dropped = book.finish(true);
        assert_eq!(dropped.len(), 1, "robot 1 dropped nothing");
        assert_eq!(
            dropped["2"],
            DroppedValues {
                nonfinite: 2,
                bad_name: 3,
                repeated_name: 1,
                ..DroppedValues::default()
            }
        );
    }

    #[test]
    fn a_robot_keeps_its_first_names_of_the_run_and_counts_what_did_not_fit() {
        let mut book = ValueBook::new(1, 1);
        let first: Vec<AgentValue> = (0..MAX_NAMES_PER_ROBOT)
            .map(|i| v(&format!("n{i}"), 1.0))
            .collect();
        book.take(&header(1, 0), &first, 0);
        let mut more = header(1, 1);
        more.unsent = 4;
        book.take(&more, &[v("n0", 2.0), v("new", 2.0)], 0);
        assert_eq!(rows(&mut book, 1).len(), MAX_NAMES_PER_ROBOT);
        assert_eq!(rows(&mut book, 2), [(1, 1, "n0".into(), 2.0)]);
        assert_eq!(book.finish(true)["1"].too_many_names, 1 + 4);
    }

    #[test]
    fn late_wrong_and_foreign_samples_never_reach_the_rows() {
        let mut book = ValueBook::new(2, 7);
        let at = |robot, tick| AgentValuesHeader {
            run: 7,
            tick,
            robot,
            unsent: 0,
        };
        book.take(&at(1, 0), &[v("a", 1.0)], 0);
        assert_eq!(rows(&mut book, 1).len(), 1);
        // After its tick was written; far beyond what the world can have
        // reached; another run's; no robot of the run.
        book.take(&at(1, 0), &[v("a", 1.0), v("b", 1.0)], 1);
        book.take(&at(2, 1 + FRAME_BUFFER as u64 + 1), &[v("a", 1.0)], 0);
        book.take(&AgentValuesHeader { run: 6, ..at(1, 1) }, &[v("a", 1.0)], 1);
        book.take(&at(3, 1), &[v("a", 1.0)], 1);
        book.take(&at(0, 1), &[v("a", 1.0)], 1);
        // Held at the end of a completed run: a tick it never sensed.
        book.take(&at(2, 3), &[v("a", 1.0)], 2);
        assert!(rows(&mut book, 3).is_empty());
        let dropped = book.finish(true);
        assert_eq!(dropped["1"].late, 2);
        assert_eq!(dropped["2"].wrong_tick, 2);
        assert_eq!(dropped.len(), 2);
        // An interrupted run does not count its unfinished tick.
        let mut book = ValueBook::new(1, 7);
        book.take(&at(1, 4), &[v("a", 1.0)], 4);
        assert!(book.finish(false).is_empty());
    }
}

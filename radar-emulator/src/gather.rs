//! Gathering one tick's commands, as pure state machines: which robots
//! still owe a command, what each sent (the one for this tick; late ones
//! for a tick that went without them; floods; wrong ticks), who died
//! meanwhile, and what the world is told at the deadline or, in realtime,
//! at the tick's cutoff. The radar's server only moves samples in and out.

use std::collections::VecDeque;

use swarm_protocol::{Command, CommandStatus, ForwardedCommand};

/// How many of a robot's last ticks the ledger remembers (a command older
/// than that is still late, its latency unknown).
const REMEMBERED_TICKS: usize = 16;

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Outcome {
    Pending,
    Answered,
    Missed,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
struct Sent {
    tick: u64,
    sent_ns: u64,
    outcome: Outcome,
}

#[derive(Debug, Clone, Default, PartialEq, Eq)]
struct RobotLedger {
    recent: VecDeque<Sent>,
    /// When the robot was first sent detections it has not answered since
    /// its last command (of any tick).
    silent_since: Option<u64>,
}

/// What the radar remembers of each robot across the ticks of a run.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Ledger {
    robots: Vec<RobotLedger>,
}

impl Ledger {
    pub fn new(robots: usize) -> Self {
        Self {
            robots: vec![RobotLedger::default(); robots],
        }
    }

    /// Robot `index` was sent detections of `tick` at `now_ns`.
    pub fn sent(&mut self, index: usize, tick: u64, now_ns: u64) {
        let robot = &mut self.robots[index];
        if robot.recent.len() == REMEMBERED_TICKS {
            robot.recent.pop_front();
        }
        robot.recent.push_back(Sent {
            tick,
            sent_ns: now_ns,
            outcome: Outcome::Pending,
        });
        robot.silent_since.get_or_insert(now_ns);
    }

    /// Since when robot `index` has been silent, if it has.
    pub fn silent_since(&self, index: usize) -> Option<u64> {
        self.robots.get(index).and_then(|r| r.silent_since)
    }

    fn entry(&mut self, index: usize, tick: u64) -> Option<&mut Sent> {
        self.robots[index]
            .recent
            .iter_mut()
            .find(|s| s.tick == tick)
    }
}

/// The commands of tick `tick` of run `run`, as they arrive.
#[derive(Debug)]
pub struct Gathering<'a> {
    ledger: &'a mut Ledger,
    run: u64,
    tick: u64,
    commands: Vec<ForwardedCommand>,
    owed: Vec<bool>,
    remaining: usize,
}

fn micros(ns: u64) -> u32 {
    (ns / 1000).min(u64::from(u32::MAX)) as u32
}

impl<'a> Gathering<'a> {
    /// `owed[i]`: robot i (id − 1) was sent detections and owes a command.
    pub fn new(ledger: &'a mut Ledger, run: u64, tick: u64, owed: Vec<bool>) -> Self {
        let n = owed.len();
        Self {
            ledger,
            run,
            tick,
            commands: vec![ForwardedCommand::MISSING; n],
            remaining: owed.iter().filter(|o| **o).count(),
            owed,
        }
    }

    pub fn is_owed(&self, index: usize) -> bool {
        self.owed.get(index).copied().unwrap_or(false)
    }

    /// The robots (by index) that still owe their command.
    pub fn owed(&self) -> impl Iterator<Item = usize> + '_ {
        (0..self.owed.len()).filter(|&i| self.owed[i])
    }

    /// Every robot has answered or is accounted for.
    pub fn is_complete(&self) -> bool {
        self.remaining == 0
    }

    /// What one look at robot `index`'s queue found at `now_ns`, oldest
    /// first; returns whether it answered this tick. A command for this
    /// tick answers it (of several, the newest counts and the others are a
    /// flood); one for an earlier tick that went without it is late,
    /// counted and ignored (never applied to a later tick); a copy of a
    /// command already applied is a flood; one for a later tick or another
    /// run is counted as a wrong tick. Any command of the run shows the
    /// robot is not silent.
    pub fn answer(
        &mut self,
        index: usize,
        sent: impl IntoIterator<Item = Command>,
        now_ns: u64,
    ) -> bool {
        let owed = self.is_owed(index);
        let mut found = None;
        let entry = &mut self.commands[index];
        for command in sent {
            if command.run != self.run || command.tick > self.tick {
                entry.wrong_tick += 1;
                continue;
            }
            self.ledger.robots[index].silent_since = None;
            if command.tick == self.tick && owed {
                if found.is_some() {
                    entry.extra += 1;
                }
                found = Some(command);
                continue;
            }
            match self.ledger.entry(index, command.tick) {
                Some(s) if s.outcome == Outcome::Missed => {
                    // The first copy of a missed tick's command is late.
                    s.outcome = Outcome::Answered;
                    entry.late += 1;
                    let latency = micros(now_ns.saturating_sub(s.sent_ns));
                    entry.late_latency_us = entry.late_latency_us.max(latency);
                }
                Some(_) => entry.extra += 1,
                // Too old to remember: it did not answer in time.
                None => entry.late += 1,
            }
        }
        let Some(command) = found else {
            return false;
        };
        let (wrong_tick, extra, late, late_latency_us) = (
            entry.wrong_tick,
            entry.extra,
            entry.late,
            entry.late_latency_us,
        );
        let sent_ns = self.ledger.entry(index, self.tick).map(|s| {
            s.outcome = Outcome::Answered;
            s.sent_ns
        });
        *entry = ForwardedCommand {
            wrong_tick,
            extra,
            late,
            late_latency_us,
            latency_us: sent_ns.map_or(0, |t| micros(now_ns.saturating_sub(t)).max(1)),
            ..ForwardedCommand::received(command.velocity_km_s, command.next_range_km)
        };
        self.settle(index);
        true
    }

    /// Robot `index`'s process died (the orchestrator said so): it owes
    /// nothing, and the world destroys it.
    pub fn died(&mut self, index: usize) {
        self.without(index, CommandStatus::Died);
    }

    /// Robot `index`'s host was lost (the orchestrator said so): it owes
    /// nothing, and the world destroys it.
    pub fn host_lost(&mut self, index: usize) {
        self.without(index, CommandStatus::HostLost);
    }

    /// Lockstep's deadline passed: every robot still silent is reported
    /// so, and the world destroys it.
    pub fn expire(&mut self) {
        for index in 0..self.owed.len() {
            if self.owed[index] {
                self.without(index, CommandStatus::TimedOut);
            }
        }
    }

    /// Realtime's cutoff at `now_ns`: a robot still owing its command has
    /// missed the tick (the world applies the late policy), or, silent for
    /// `timeout_ns` already, is reported so and destroyed.
    pub fn cutoff(&mut self, now_ns: u64, timeout_ns: u64) {
        for index in 0..self.owed.len() {
            if !self.owed[index] {
                continue;
            }
            let silent = self.ledger.silent_since(index);
            if silent.is_some_and(|since| now_ns.saturating_sub(since) >= timeout_ns) {
                self.without(index, CommandStatus::TimedOut);
            } else {
                if let Some(s) = self.ledger.entry(index, self.tick) {
                    s.outcome = Outcome::Missed;
                }
                self.without(index, CommandStatus::Late);
            }
        }
    }

    /// Robot `index` gets no command this tick, for `status`; what it was
    /// counted for stays.
    fn without(&mut self, index: usize, status: CommandStatus) {
        let Some(entry) = self.commands.get_mut(index) else {
            return;
        };
        *entry = ForwardedCommand {
            wrong_tick: entry.wrong_tick,
            extra: entry.extra,
            late: entry.late,
            late_latency_us: entry.late_latency_us,
            ..ForwardedCommand::without_command(status)
        };
        self.settle(index);
    }

    fn settle(&mut self, index: usize) {
        if std::mem::replace(&mut self.owed[index], false) {
            self.remaining -= 1;
        }
    }

    /// What the world is sent: one entry per robot.
    pub fn finish(self) -> Vec<ForwardedCommand> {
        self.commands
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn command(run: u64, tick: u64, vx: f64) -> Command {
        Command {
            run,
            tick,
            velocity_km_s: [vx, 0.0, 0.0],
            next_range_km: 5.0,
        }
    }

    fn status(c: &ForwardedCommand) -> Option<CommandStatus> {
        c.status()
    }

    /// A ledger of `n` robots, each sent detections of `tick` at 1 ms·tick.
    fn sent(ledger: &mut Ledger, n: usize, tick: u64) {
        for i in 0..n {
            ledger.sent(i, tick, tick * 1_000_000);
        }
    }

    #[test]
    fn complete_once_every_owed_robot_answered() {
        let mut ledger = Ledger::new(3);
        sent(&mut ledger, 3, 7);
        let mut g = Gathering::new(&mut ledger, 1, 7, vec![true, false, true]);
        assert_eq!(g.owed().collect::<Vec<_>>(), [0, 2]);
        assert!(g.answer(0, [command(1, 7, 0.1)], 7_250_000));
        assert!(!g.is_complete());
        g.answer(2, [command(1, 7, 0.2)], 7_300_000);
        assert!(g.is_complete());
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.1);
        assert_eq!(out[2].velocity_km_s[0], 0.2);
        // From detections sent at 7 ms to the command read.
        assert_eq!((out[0].latency_us, out[2].latency_us), (250, 300));
        // Not sent detections (already dead): missing, owed nothing.
        assert_eq!(status(&out[1]), Some(CommandStatus::Missing));
    }

    #[test]
    fn commands_for_a_later_tick_or_another_run_are_wrong_ticks() {
        let mut ledger = Ledger::new(1);
        sent(&mut ledger, 1, 7);
        let mut g = Gathering::new(&mut ledger, 2, 7, vec![true]);
        g.answer(0, [command(2, 8, 0.1), command(1, 7, 0.1)], 0);
        assert!(g.is_owed(0), "no answer among them");
        g.answer(0, [command(2, 7, 0.3)], 0);
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.3);
        assert_eq!((out[0].wrong_tick, out[0].extra, out[0].late), (2, 0, 0));
    }

    #[test]
    fn of_a_flood_the_newest_counts_and_copies_of_applied_ticks_are_counted() {
        let mut ledger = Ledger::new(1);
        sent(&mut ledger, 1, 7);
        let mut g = Gathering::new(&mut ledger, 1, 7, vec![true]);
        g.answer(
            0,
            [command(1, 7, 0.1), command(1, 7, 0.2), command(1, 7, 0.3)],
            0,
        );
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.3);
        assert_eq!((out[0].extra, out[0].wrong_tick), (2, 0));
        // The next tick finds more copies of tick 7's: a flood, not late.
        sent(&mut ledger, 1, 8);
        let mut g = Gathering::new(&mut ledger, 1, 8, vec![true]);
        g.answer(0, [command(1, 7, 0.4), command(1, 8, 0.5)], 0);
        let out = g.finish();
        assert_eq!(
            (out[0].extra, out[0].late, out[0].velocity_km_s[0]),
            (1, 0, 0.5)
        );
    }

    #[test]
    fn a_robot_that_died_owes_nothing_even_after_answering() {
        let mut ledger = Ledger::new(3);
        sent(&mut ledger, 2, 7);
        let mut g = Gathering::new(&mut ledger, 1, 7, vec![true, true, false]);
        g.answer(0, [command(1, 7, 0.1)], 0);
        g.died(0);
        g.died(1);
        // Dead before the tick, not sent detections: reported dead too.
        g.died(2);
        g.died(9);
        assert!(g.is_complete());
        let out = g.finish();
        assert!(out.iter().all(|c| status(c) == Some(CommandStatus::Died)));
    }

    #[test]
    fn at_the_lockstep_deadline_the_silent_are_timed_out_and_the_others_kept() {
        let mut ledger = Ledger::new(2);
        sent(&mut ledger, 2, 7);
        let mut g = Gathering::new(&mut ledger, 1, 7, vec![true, true]);
        g.answer(1, [command(1, 7, 0.2)], 0);
        g.expire();
        assert!(g.is_complete());
        let out = g.finish();
        assert_eq!(status(&out[0]), Some(CommandStatus::TimedOut));
        assert_eq!(status(&out[1]), Some(CommandStatus::Received));
    }

    #[test]
    fn a_command_after_its_tick_s_cutoff_is_late_once_and_never_applied() {
        let ms = 1_000_000;
        let mut ledger = Ledger::new(1);
        ledger.sent(0, 7, 700 * ms);
        let mut g = Gathering::new(&mut ledger, 1, 7, vec![true]);
        g.cutoff(790 * ms, 1000 * ms);
        assert!(g.is_complete());
        assert_eq!(status(&g.finish()[0]), Some(CommandStatus::Late));
        // Tick 8: tick 7's command arrives, twice, before tick 8's.
        ledger.sent(0, 8, 800 * ms);
        let mut g = Gathering::new(&mut ledger, 1, 8, vec![true]);
        assert!(!g.answer(0, [command(1, 7, 0.1), command(1, 7, 0.1)], 850 * ms));
        assert!(g.answer(0, [command(1, 8, 0.2)], 860 * ms));
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.2, "tick 8's own command");
        assert_eq!((out[0].late, out[0].extra), (1, 1));
        assert_eq!(
            out[0].late_latency_us, 150_000,
            "sent at 700 ms, read at 850"
        );
        assert_eq!(out[0].latency_us, 60_000);
    }

    #[test]
    fn at_the_cutoff_a_robot_silent_past_its_deadline_is_timed_out() {
        let ms = 1_000_000;
        let mut ledger = Ledger::new(2);
        // Silent since 0 ms: its cutoffs at 90, 190, 290 ms are misses,
        // the one at 390 ms is past its 350 ms deadline.
        for tick in 0..4 {
            ledger.sent(0, tick, tick * 100 * ms);
            ledger.sent(1, tick, tick * 100 * ms);
            let mut g = Gathering::new(&mut ledger, 1, tick, vec![true, true]);
            // Robot 2 answers every tick, late or not; robot 1 never.
            g.answer(1, [command(1, tick, 0.0)], tick * 100 * ms + 10 * ms);
            g.cutoff(tick * 100 * ms + 90 * ms, 350 * ms);
            let out = g.finish();
            let expected = if tick < 3 {
                CommandStatus::Late
            } else {
                CommandStatus::TimedOut
            };
            assert_eq!(status(&out[0]), Some(expected), "tick {tick}");
            assert_eq!(status(&out[1]), Some(CommandStatus::Received));
        }
        assert_eq!(ledger.silent_since(0), Some(0));
        assert_eq!(ledger.silent_since(1), None);
    }
}

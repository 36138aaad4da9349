//! Gathering one tick's commands, as a pure state machine: which robots
//! still owe a command, what each sent (the one for this tick, others
//! counted), who died meanwhile, and what the world is told when the
//! deadline passes. The radar's server only moves samples in and out.

use swarm_protocol::{Command, CommandStatus, ForwardedCommand};

/// The commands of tick `tick` of run `run`, as they arrive.
#[derive(Debug, Clone, PartialEq)]
pub struct Gathering {
    run: u64,
    tick: u64,
    commands: Vec<ForwardedCommand>,
    owed: Vec<bool>,
    remaining: usize,
    wrong_tick: Vec<u32>,
    extra: Vec<u32>,
}

impl Gathering {
    /// `owed[i]`: robot i (id − 1) was sent detections and owes a command.
    pub fn new(run: u64, tick: u64, owed: Vec<bool>) -> Self {
        let n = owed.len();
        Self {
            run,
            tick,
            commands: vec![ForwardedCommand::MISSING; n],
            remaining: owed.iter().filter(|o| **o).count(),
            owed,
            wrong_tick: vec![0; n],
            extra: vec![0; n],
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

    /// What one look at robot `index`'s queue found, oldest first. A
    /// command for another run or tick is ignored and counted: a late or
    /// confused robot cannot make the world apply a stale decision. Of
    /// several for this tick the newest counts and the others are counted
    /// as a flood.
    pub fn answer(&mut self, index: usize, sent: impl IntoIterator<Item = Command>) {
        if !self.is_owed(index) {
            return;
        }
        let mut found = None;
        for command in sent {
            if command.run == self.run && command.tick == self.tick {
                if found.is_some() {
                    self.extra[index] += 1;
                }
                found = Some(command);
            } else {
                self.wrong_tick[index] += 1;
            }
        }
        if let Some(command) = found {
            self.commands[index] =
                ForwardedCommand::received(command.velocity_km_s, command.next_range_km);
            self.settle(index);
        }
    }

    /// Robot `index`'s process died (the orchestrator said so): it owes
    /// nothing, and the world destroys it.
    pub fn died(&mut self, index: usize) {
        if let Some(command) = self.commands.get_mut(index) {
            *command = ForwardedCommand::without_command(CommandStatus::Died);
            self.settle(index);
        }
    }

    /// The deadline passed: every robot still silent is reported so, and
    /// the world destroys it.
    pub fn expire(&mut self) {
        for index in 0..self.owed.len() {
            if self.owed[index] {
                self.commands[index] = ForwardedCommand::without_command(CommandStatus::TimedOut);
                self.settle(index);
            }
        }
    }

    fn settle(&mut self, index: usize) {
        if std::mem::replace(&mut self.owed[index], false) {
            self.remaining -= 1;
        }
    }

    /// What the world is sent: one entry per robot, with the commands the
    /// radar ignored counted.
    pub fn finish(self) -> Vec<ForwardedCommand> {
        let mut commands = self.commands;
        for (index, command) in commands.iter_mut().enumerate() {
            command.wrong_tick = self.wrong_tick[index];
            command.extra = self.extra[index];
        }
        commands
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

    #[test]
    fn complete_once_every_owed_robot_answered() {
        let mut g = Gathering::new(1, 7, vec![true, false, true]);
        assert_eq!(g.owed().collect::<Vec<_>>(), [0, 2]);
        g.answer(0, [command(1, 7, 0.1)]);
        assert!(!g.is_complete());
        g.answer(2, [command(1, 7, 0.2)]);
        assert!(g.is_complete());
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.1);
        assert_eq!(out[2].velocity_km_s[0], 0.2);
        // Not sent detections (already dead): missing, owed nothing.
        assert_eq!(status(&out[1]), Some(CommandStatus::Missing));
    }

    #[test]
    fn commands_for_another_tick_or_run_are_ignored_and_counted() {
        let mut g = Gathering::new(2, 7, vec![true]);
        g.answer(0, [command(2, 6, 0.1), command(1, 7, 0.1)]);
        assert!(g.is_owed(0), "a stale command is no answer");
        g.answer(0, [command(2, 8, 0.1), command(2, 7, 0.3)]);
        assert!(g.is_complete());
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.3);
        assert_eq!((out[0].wrong_tick, out[0].extra), (3, 0));
    }

    #[test]
    fn of_a_flood_the_newest_counts_and_the_rest_are_counted() {
        let mut g = Gathering::new(1, 7, vec![true]);
        g.answer(
            0,
            [command(1, 7, 0.1), command(1, 7, 0.2), command(1, 7, 0.3)],
        );
        // Answered: what comes later is not looked at this tick.
        g.answer(0, [command(1, 7, 0.9)]);
        let out = g.finish();
        assert_eq!(out[0].velocity_km_s[0], 0.3);
        assert_eq!((out[0].extra, out[0].wrong_tick), (2, 0));
    }

    #[test]
    fn a_robot_that_died_owes_nothing_even_after_answering() {
        let mut g = Gathering::new(1, 7, vec![true, true, false]);
        g.answer(0, [command(1, 7, 0.1)]);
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
    fn at_the_deadline_the_silent_are_timed_out_and_the_others_kept() {
        let mut g = Gathering::new(1, 7, vec![true, true]);
        g.answer(1, [command(1, 7, 0.2)]);
        g.expire();
        assert!(g.is_complete());
        let out = g.finish();
        assert_eq!(status(&out[0]), Some(CommandStatus::TimedOut));
        assert_eq!(status(&out[1]), Some(CommandStatus::Received));
    }
}

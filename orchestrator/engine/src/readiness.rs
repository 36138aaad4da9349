//! Whether a run's processes are all ready to start: every one of them
//! says so once (an event on `run/ready`), and robots may die meanwhile.
//! Kept as sets of ids, never counters, so that a ready event read after
//! its robot was reaped cannot stand in for a robot still starting.

use std::collections::BTreeSet;

use swarm_protocol::services::{radar_ready_id, world_ready_id};

use crate::progress::Startup;

#[derive(Debug, Clone)]
pub struct Readiness {
    robots: u32,
    /// Event ids seen: robot ids, world, radar.
    ready: BTreeSet<usize>,
    /// Robots whose processes ended before the start.
    dead: BTreeSet<u32>,
}

impl Readiness {
    pub fn new(robots: u32) -> Self {
        Self {
            robots,
            ready: BTreeSet::new(),
            dead: BTreeSet::new(),
        }
    }

    /// A ready event with this id arrived (unknown ids are ignored).
    pub fn ready(&mut self, id: usize) {
        if (1..=radar_ready_id(self.robots)).contains(&id) {
            self.ready.insert(id);
        }
    }

    pub fn is_ready(&self, robot: u32) -> bool {
        self.ready.contains(&(robot as usize))
    }

    /// Robot `robot`'s process ended before the start.
    pub fn died(&mut self, robot: u32) {
        self.dead.insert(robot);
    }

    /// The world and the radar are ready, and every robot is ready or dead.
    pub fn complete(&self) -> bool {
        self.missing().is_empty()
    }

    /// Where the start-up stands once every process has been spawned.
    pub fn startup(&self) -> Startup {
        Startup {
            processes: self.robots + 2,
            started: self.robots + 2,
            ready: self.ready.len() as u32,
        }
    }

    /// The processes not ready yet, by name.
    pub fn missing(&self) -> Vec<String> {
        let mut missing: Vec<String> = (1..=self.robots)
            .filter(|id| !self.ready.contains(&(*id as usize)) && !self.dead.contains(id))
            .map(|id| format!("robot-agent {id}"))
            .collect();
        if !self.ready.contains(&world_ready_id(self.robots)) {
            missing.push("world-server".into());
        }
        if !self.ready.contains(&radar_ready_id(self.robots)) {
            missing.push("radar-emulator".into());
        }
        missing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn everyone_but_robot(readiness: &mut Readiness, skip: u32) {
        for id in (1..=3).filter(|id| *id != skip) {
            readiness.ready(id as usize);
        }
        readiness.ready(world_ready_id(3));
        readiness.ready(radar_ready_id(3));
    }

    #[test]
    fn complete_when_every_process_is_ready() {
        let mut r = Readiness::new(3);
        everyone_but_robot(&mut r, 2);
        assert_eq!(r.missing(), ["robot-agent 2"]);
        r.ready(2);
        r.ready(2);
        r.ready(99);
        assert!(r.complete());
        assert_eq!(r.startup().ready, 5, "an unknown id is not counted");
    }

    #[test]
    fn a_dead_robot_is_not_waited_for() {
        let mut r = Readiness::new(3);
        everyone_but_robot(&mut r, 2);
        r.died(2);
        assert!(r.complete());
    }

    #[test]
    fn a_ready_event_read_after_its_robot_died_does_not_stand_in_for_another() {
        // Robot 3 said it was ready and died; its process was reaped before
        // its event was read. Robot 2 is still starting.
        let mut r = Readiness::new(3);
        r.died(3);
        r.ready(3);
        r.ready(1);
        r.ready(world_ready_id(3));
        r.ready(radar_ready_id(3));
        assert!(!r.complete());
        assert_eq!(r.missing(), ["robot-agent 2"]);
    }
}

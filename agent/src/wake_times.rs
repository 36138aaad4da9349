//! Each tick's time from wake-up to command, kept when asked.

use std::time::Instant;

use swarm_protocol::RobotId;

/// With `SWARM_AGENT_TIMES=DIR` in the environment, each tick's time from
/// the wake-up that brought its detections to its command sent, in ns, one
/// line per tick, written to `DIR/ID.txt` when the robot is told to stop
/// (the Python package does the same): what `scripts/python_agents_bench.py`
/// compares between agents. Off, and free, otherwise.
pub(crate) struct WakeTimes {
    dir: Option<std::path::PathBuf>,
    ns: Vec<u64>,
}

impl WakeTimes {
    pub(crate) fn from_env() -> Self {
        Self {
            dir: std::env::var_os("SWARM_AGENT_TIMES").map(Into::into),
            ns: Vec::new(),
        }
    }

    pub(crate) fn record(&mut self, woke: Instant) {
        if self.dir.is_some() {
            self.ns.push(woke.elapsed().as_nanos() as u64);
        }
    }

    pub(crate) fn write(&self, id: RobotId) {
        if let Some(dir) = &self.dir {
            let lines: String = self.ns.iter().map(|ns| format!("{ns}\n")).collect();
            if let Err(e) = std::fs::write(dir.join(format!("{id}.txt")), lines) {
                eprintln!(
                    "robot {id}: cannot write its wake times into {}: {e}",
                    dir.display()
                );
            }
        }
    }
}

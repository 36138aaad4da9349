//! A host's injected network faults, applied at home on both ways of its
//! link: each message's fate drawn from the run's seed ([`NetworkFault`]),
//! and the delayed ones held in a [`DelayLine`] that keeps their order.

use std::collections::VecDeque;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use swarm_engine::scenario::NetworkConfig;
use swarm_model::network::{Direction, Fate, NetworkFault};
use swarm_protocol::RunConfig;

/// The faults of one host's link for the run under way, shared by its two
/// bridge threads.
#[derive(Clone)]
pub struct LinkFaults {
    /// The host's number in the scenario, from 1 (its streams' key).
    host: u32,
    config: Option<NetworkConfig>,
    /// The run's seed and its faults in ticks, from its settings.
    now: Arc<Mutex<Option<(u64, NetworkFault)>>>,
}

impl LinkFaults {
    pub fn new(host: u32, config: Option<NetworkConfig>) -> Self {
        Self {
            host,
            config,
            now: Arc::default(),
        }
    }

    /// A new run's settings: its seed and tick length.
    pub fn start_run(&self, run: &RunConfig) {
        if let Some(config) = &self.config {
            *self.now.lock().expect("not poisoned") = Some((run.seed, config.fault(run.dt_s)));
        }
    }

    /// What happens to the message of `tick` going `direction`.
    pub fn fate(&self, direction: Direction, tick: u64) -> Fate {
        match *self.now.lock().expect("not poisoned") {
            Some((seed, fault)) => fault.at(seed, self.host, direction, tick),
            None => Fate::Delivered { delay_ms: 0.0 },
        }
    }
}

/// Messages held back until they are due, in the order they came: one
/// delayed more than the next holds the next back too.
pub struct DelayLine<T> {
    queue: VecDeque<(Instant, T)>,
}

impl<T> Default for DelayLine<T> {
    fn default() -> Self {
        Self {
            queue: VecDeque::new(),
        }
    }
}

impl<T> DelayLine<T> {
    /// Holds `item` for `delay_ms`, or until the one before it goes.
    pub fn push(&mut self, delay_ms: f64, item: T) {
        let due = Instant::now() + Duration::from_secs_f64(delay_ms.max(0.0) / 1e3);
        let due = self.queue.back().map_or(due, |(last, _)| due.max(*last));
        self.queue.push_back((due, item));
    }

    /// The items due by now, in order.
    pub fn due(&mut self) -> Vec<T> {
        let now = Instant::now();
        let mut out = Vec::new();
        while self.queue.front().is_some_and(|(due, _)| *due <= now) {
            out.push(self.queue.pop_front().expect("looked at").1);
        }
        out
    }

    /// Everything held, at once.
    pub fn drain(&mut self) -> Vec<T> {
        self.queue.drain(..).map(|(_, item)| item).collect()
    }

    /// How long until the next item is due (none: nothing held).
    pub fn wait(&self) -> Option<Duration> {
        self.queue
            .front()
            .map(|(due, _)| due.saturating_duration_since(Instant::now()))
    }

    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_delay_line_keeps_the_order() {
        let mut line = DelayLine::default();
        line.push(10_000.0, 1);
        line.push(0.0, 2);
        assert!(line.due().is_empty(), "the second waits for the first");
        assert!(line.wait().unwrap() <= Duration::from_secs(10));
        let mut now = DelayLine::default();
        now.push(0.0, 3);
        now.push(0.0, 4);
        assert_eq!(now.due(), vec![3, 4]);
        assert!(now.is_empty() && now.wait().is_none());
    }
}

//! Injected network faults on a host's link: each message (a tick's
//! detections down to the host, its commands back up) is delayed by a
//! draw of a [`Delay`] or lost, from tick `from_tick` until `until_tick`,
//! drawn from a keyed stream of (seed, host, direction, tick), so a timing
//! study sweeps the network as it sweeps controller delays, and two runs
//! with one seed inject the same faults whatever the scheduling.

use rand::RngExt;

use crate::delay::Delay;
use crate::streams::{Purpose, stream};

/// Which way a message goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Direction {
    /// Home to the host: detections, settings.
    Down = 0,
    /// The host to home: commands.
    Up = 1,
}

/// What happens to one message.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Fate {
    Delivered { delay_ms: f64 },
    Lost,
}

/// One host's injected faults, each way.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct NetworkFault {
    /// Added to each message, each way (its own `from_tick` unused).
    pub delay: Delay,
    /// A message is lost with this probability.
    pub loss_probability: f64,
    pub from_tick: u64,
    /// The faults end before this tick (none: never).
    pub until_tick: Option<u64>,
}

impl NetworkFault {
    /// What happens to the message of `tick` going `direction` on host
    /// `host`'s link (hosts numbered from 1 in the scenario's order).
    pub fn at(&self, seed: u64, host: u32, direction: Direction, tick: u64) -> Fate {
        let active = tick >= self.from_tick && self.until_tick.is_none_or(|u| tick < u);
        if !active {
            return Fate::Delivered { delay_ms: 0.0 };
        }
        let mut rng = stream(seed, Purpose::NetworkFault, host, direction as u32, tick);
        if rng.random::<f64>() < self.loss_probability {
            return Fate::Lost;
        }
        Fate::Delivered {
            delay_ms: self.delay.draw(&mut rng),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::delay::RandomDelay;

    fn fault() -> NetworkFault {
        NetworkFault {
            delay: Delay {
                fixed_ms: 5.0,
                random: RandomDelay::Exponential { mean_ms: 2.0 },
                ..Delay::default()
            },
            loss_probability: 0.1,
            from_tick: 10,
            until_tick: Some(1_000),
        }
    }

    #[test]
    fn faults_are_keyed_and_only_in_their_window() {
        let f = fault();
        assert_eq!(
            f.at(1, 1, Direction::Down, 9),
            Fate::Delivered { delay_ms: 0.0 }
        );
        assert_eq!(
            f.at(1, 1, Direction::Up, 1_000),
            Fate::Delivered { delay_ms: 0.0 }
        );
        let draws = |seed, host, direction| -> Vec<Fate> {
            (10..1_000)
                .map(|t| f.at(seed, host, direction, t))
                .collect()
        };
        assert_eq!(draws(1, 1, Direction::Down), draws(1, 1, Direction::Down));
        assert_ne!(draws(1, 1, Direction::Down), draws(1, 2, Direction::Down));
        assert_ne!(draws(1, 1, Direction::Down), draws(1, 1, Direction::Up));
        assert_ne!(draws(1, 1, Direction::Down), draws(2, 1, Direction::Down));
        let all = draws(3, 1, Direction::Up);
        let lost = all.iter().filter(|f| **f == Fate::Lost).count();
        assert!((60..140).contains(&lost), "{lost} of 990 lost at p = 0.1");
        assert!(all.iter().all(|f| match f {
            Fate::Delivered { delay_ms } => *delay_ms >= 5.0,
            Fate::Lost => true,
        }));
    }
}

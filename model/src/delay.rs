//! Injected controller delays: how long a robot's controller takes to
//! answer at a tick, drawn from a keyed stream of (seed, robot, tick), so
//! two runs with one seed inject the same delays whatever the scheduling.
//! The delay is spent inside the robot process, between its detections and
//! its command; in lockstep it costs only wall time, in realtime it can
//! make the command late.

use rand::RngExt;
use rand_distr::{Distribution, Exp1, StandardNormal};

use crate::streams::{Purpose, stream};

/// The longest delay a tick (ms): an hour. Validation refuses delays that
/// could reach it; a draw beyond it (a lognormal's tail) is cut to it, so
/// that no wait overflows.
pub const MAX_DELAY_MS: f64 = 3_600_000.0;

/// The random part of a delay (ms).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub enum RandomDelay {
    #[default]
    None,
    /// Normal, negative draws count as 0.
    Normal { mean_ms: f64, std_ms: f64 },
    /// Log-normal: exp of a normal, given by its median and shape.
    LogNormal { median_ms: f64, sigma: f64 },
    /// Exponential with this mean.
    Exponential { mean_ms: f64 },
}

/// How a robot spends its delay.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Spend {
    /// The process sleeps (frees its core).
    #[default]
    Sleep,
    /// The process spins on its core, so the OS really schedules it.
    Busy,
}

/// One robot's controller delay: fixed + random + a rare spike, from
/// tick `from_tick` on.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Delay {
    pub fixed_ms: f64,
    pub random: RandomDelay,
    pub spike_probability: f64,
    pub spike_ms: f64,
    pub from_tick: u64,
    pub spend: Spend,
}

impl Delay {
    /// Whether this delay never delays anything.
    pub fn is_none(&self) -> bool {
        let random = match self.random {
            RandomDelay::None => 0.0,
            RandomDelay::Normal { mean_ms, std_ms } => mean_ms.abs() + std_ms,
            RandomDelay::LogNormal { median_ms, .. } => median_ms,
            RandomDelay::Exponential { mean_ms } => mean_ms,
        };
        self.fixed_ms == 0.0
            && random == 0.0
            && (self.spike_probability == 0.0 || self.spike_ms == 0.0)
    }

    /// Robot `robot`'s delay at `tick` (ms, ≥ 0): the same for the same
    /// seed, robot and tick, from stream(seed, ControllerDelay, robot, 0,
    /// tick).
    pub fn at(&self, seed: u64, robot: u32, tick: u64) -> f64 {
        if tick < self.from_tick || self.is_none() {
            return 0.0;
        }
        self.draw(&mut stream(seed, Purpose::ControllerDelay, robot, 0, tick))
    }

    /// One draw of this delay from `rng` (ms, ≥ 0), whatever `from_tick`.
    pub fn draw<R: rand::Rng + ?Sized>(&self, rng: &mut R) -> f64 {
        let random = match self.random {
            RandomDelay::None => 0.0,
            RandomDelay::Normal { mean_ms, std_ms } => {
                let z: f64 = StandardNormal.sample(rng);
                mean_ms + std_ms * z
            }
            RandomDelay::LogNormal { median_ms, sigma } => {
                let z: f64 = StandardNormal.sample(rng);
                median_ms * (sigma * z).exp()
            }
            RandomDelay::Exponential { mean_ms } => {
                let e: f64 = Exp1.sample(rng);
                mean_ms * e
            }
        };
        let spike = if rng.random::<f64>() < self.spike_probability {
            self.spike_ms
        } else {
            0.0
        };
        // `random.max(0.0)` turns a NaN (0 × ∞ of a lognormal) into 0.
        (self.fixed_ms + random.max(0.0) + spike).clamp(0.0, MAX_DELAY_MS)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_draw_beyond_an_hour_is_cut_to_an_hour() {
        let delay = Delay {
            random: RandomDelay::LogNormal {
                median_ms: 1e300,
                sigma: 1e300,
            },
            ..Delay::default()
        };
        for tick in 0..20 {
            let ms = delay.at(1, 1, tick);
            assert!((0.0..=MAX_DELAY_MS).contains(&ms), "tick {tick}: {ms}");
        }
    }

    fn mean(delay: &Delay, ticks: u64) -> f64 {
        (0..ticks).map(|t| delay.at(7, 3, t)).sum::<f64>() / ticks as f64
    }

    #[test]
    fn no_delay_is_zero_and_fixed_is_fixed() {
        assert_eq!(Delay::default().at(1, 1, 5), 0.0);
        assert!(Delay::default().is_none());
        let fixed = Delay {
            fixed_ms: 12.5,
            ..Delay::default()
        };
        assert_eq!(fixed.at(1, 1, 5), 12.5);
        let later = Delay {
            from_tick: 10,
            ..fixed
        };
        assert_eq!((later.at(1, 1, 9), later.at(1, 1, 10)), (0.0, 12.5));
    }

    #[test]
    fn draws_are_keyed_by_seed_robot_and_tick() {
        let d = Delay {
            random: RandomDelay::Exponential { mean_ms: 10.0 },
            ..Delay::default()
        };
        assert_eq!(d.at(7, 3, 11), d.at(7, 3, 11));
        assert_ne!(d.at(7, 3, 11), d.at(7, 3, 12));
        assert_ne!(d.at(7, 3, 11), d.at(7, 4, 11));
        assert_ne!(d.at(7, 3, 11), d.at(8, 3, 11));
    }

    #[test]
    fn each_distribution_has_its_mean() {
        let n = 20_000;
        let normal = Delay {
            random: RandomDelay::Normal {
                mean_ms: 20.0,
                std_ms: 2.0,
            },
            ..Delay::default()
        };
        assert!((mean(&normal, n) - 20.0).abs() < 0.1);
        let exponential = Delay {
            random: RandomDelay::Exponential { mean_ms: 5.0 },
            ..Delay::default()
        };
        assert!((mean(&exponential, n) - 5.0).abs() < 0.2);
        // Log-normal: mean = median · exp(σ²/2).
        let lognormal = Delay {
            random: RandomDelay::LogNormal {
                median_ms: 4.0,
                sigma: 0.5,
            },
            ..Delay::default()
        };
        let expected = 4.0 * (0.125f64).exp();
        assert!((mean(&lognormal, n) - expected).abs() < 0.1);
        // A normal that would go negative is cut at zero.
        let wide = Delay {
            random: RandomDelay::Normal {
                mean_ms: 0.0,
                std_ms: 5.0,
            },
            ..Delay::default()
        };
        assert!((0..1000).all(|t| wide.at(1, 1, t) >= 0.0));
    }

    #[test]
    fn spikes_come_with_their_probability() {
        let d = Delay {
            spike_probability: 0.1,
            spike_ms: 100.0,
            ..Delay::default()
        };
        let spikes = (0..10_000).filter(|&t| d.at(3, 2, t) == 100.0).count();
        assert!((900..1100).contains(&spikes), "{spikes}");
        assert!((0..10_000).all(|t| [0.0, 100.0].contains(&d.at(3, 2, t))));
    }
}

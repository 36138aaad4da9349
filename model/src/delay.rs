//! Injected controller delays: how long a robot's controller takes to
//! answer at a tick, drawn from a keyed stream of (seed, robot, tick), so
//! two runs with one seed inject the same delays whatever the scheduling.
//! The delay is spent inside the robot process, between its detections and
//! its command; in lockstep it costs only wall time, in realtime it can
//! make the command late.

use rand::RngExt;
use rand_distr::{Distribution, Exp1, StandardNormal};
use serde::{Deserialize, Serialize};

use crate::streams::{Purpose, stream};

/// The longest delay a tick (ms): an hour. Validation refuses delays that
/// could reach it; a draw beyond it (a lognormal's tail) is cut to it, so
/// that no wait overflows.
pub const MAX_DELAY_MS: f64 = 3_600_000.0;

/// The largest lognormal delay shape (`sigma`): e^(10·z) already spans the
/// hour every delay is capped at.
pub const MAX_DELAY_SIGMA: f64 = 10.0;

/// A delay as a scenario gives it (`[delay]`, `[[robot_delay]]`, a host's
/// `delay`, `[radio.latency]`): fixed + random + a rare spike, from
/// `from_s` on.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DelayKeys {
    /// Only in `[[robot_delay]]`: the robot this delay is for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub id: Option<u32>,
    /// "sleep" (the process sleeps) or "busy" (it spins on its core).
    pub how: DelaySpend,
    pub fixed_ms: f64,
    /// "none", "normal" (mean_ms, std_ms), "lognormal" (median_ms, sigma)
    /// or "exponential" (mean_ms).
    pub distribution: DelayDistribution,
    pub mean_ms: f64,
    pub std_ms: f64,
    pub median_ms: f64,
    pub sigma: f64,
    /// A spike of `spike_ms` at a tick with this probability.
    pub spike_probability: f64,
    pub spike_ms: f64,
    /// Delays start at this time (s).
    pub from_s: f64,
}

impl Default for DelayKeys {
    fn default() -> Self {
        Self {
            id: None,
            how: DelaySpend::Sleep,
            fixed_ms: 0.0,
            distribution: DelayDistribution::None,
            mean_ms: 0.0,
            std_ms: 0.0,
            median_ms: 0.0,
            sigma: 0.0,
            spike_probability: 0.0,
            spike_ms: 0.0,
            from_s: 0.0,
        }
    }
}

/// Serialized "sleep", "busy".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DelaySpend {
    #[default]
    Sleep,
    Busy,
}

/// Serialized "none", "normal", "lognormal", "exponential".
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum DelayDistribution {
    #[default]
    None,
    Normal,
    Lognormal,
    Exponential,
}

/// A delay key out of its bounds: its name within the delay's table, the
/// value as shown, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct DelayKeyError {
    pub name: &'static str,
    pub value: String,
    pub reason: String,
}

/// A number as an error shows it: plain, or in exponent form when far from 1.
pub fn shown(value: f64) -> String {
    if value != 0.0 && !(1e-6..1e6).contains(&value.abs()) {
        format!("{value:e}")
    } else {
        value.to_string()
    }
}

impl DelayKeys {
    /// The model's delay, its start in ticks of `dt_s`.
    pub fn delay(&self, dt_s: f64) -> Delay {
        let random = match self.distribution {
            DelayDistribution::None => RandomDelay::None,
            DelayDistribution::Normal => RandomDelay::Normal {
                mean_ms: self.mean_ms,
                std_ms: self.std_ms,
            },
            DelayDistribution::Lognormal => RandomDelay::LogNormal {
                median_ms: self.median_ms,
                sigma: self.sigma,
            },
            DelayDistribution::Exponential => RandomDelay::Exponential {
                mean_ms: self.mean_ms,
            },
        };
        Delay {
            fixed_ms: self.fixed_ms,
            random,
            spike_probability: self.spike_probability,
            spike_ms: self.spike_ms,
            from_tick: (self.from_s / dt_s).round() as u64,
            spend: match self.how {
                DelaySpend::Sleep => Spend::Sleep,
                DelaySpend::Busy => Spend::Busy,
            },
        }
    }

    /// The parameters within their bounds (finite, not negative, a
    /// probability within [0, 1], a start within `max_time_s`, at most an
    /// hour a tick), or the first that is not.
    pub fn check(&self, max_time_s: f64) -> Result<(), DelayKeyError> {
        let refuse = |name, value: String, reason: String| {
            Err(DelayKeyError {
                name,
                value,
                reason,
            })
        };
        let durations = [
            ("fixed_ms", self.fixed_ms),
            ("mean_ms", self.mean_ms),
            ("std_ms", self.std_ms),
            ("median_ms", self.median_ms),
            ("sigma", self.sigma),
            ("spike_ms", self.spike_ms),
            ("from_s", self.from_s),
        ];
        for (name, value) in durations {
            if !(value.is_finite() && value >= 0.0) {
                return refuse(
                    name,
                    value.to_string(),
                    "must be a finite number >= 0".into(),
                );
            }
        }
        if !(0.0..=1.0).contains(&self.spike_probability) {
            return refuse(
                "spike_probability",
                self.spike_probability.to_string(),
                "a probability is within [0, 1]".into(),
            );
        }
        if self.from_s > max_time_s {
            return refuse(
                "from_s",
                self.from_s.to_string(),
                format!("must be a time within the run, 0 to max_time_s = {max_time_s}"),
            );
        }
        if self.sigma > MAX_DELAY_SIGMA {
            return refuse(
                "sigma",
                self.sigma.to_string(),
                format!("a lognormal's shape must be at most {MAX_DELAY_SIGMA}"),
            );
        }
        // An hour a tick is no delay, and the wait would overflow. Named by
        // the part that weighs most (the std counts ten times).
        let parts = [
            ("fixed_ms", self.fixed_ms, self.fixed_ms),
            ("mean_ms", self.mean_ms, self.mean_ms),
            ("median_ms", self.median_ms, self.median_ms),
            ("std_ms", self.std_ms, 10.0 * self.std_ms),
            ("spike_ms", self.spike_ms, self.spike_ms),
        ];
        let largest: f64 = parts.iter().map(|p| p.2).sum();
        let (name, value, _) = parts
            .into_iter()
            .max_by(|a, b| a.2.total_cmp(&b.2))
            .expect("five parts");
        match largest <= MAX_DELAY_MS {
            true => Ok(()),
            false => refuse(
                name,
                shown(value),
                "a controller delay of more than an hour a tick is not one".into(),
            ),
        }
    }
}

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
        self.at_with(seed, Purpose::ControllerDelay, robot, tick)
    }

    /// Robot `robot`'s delay at `tick` for `purpose` (ms, ≥ 0), from
    /// stream(seed, purpose, robot, 0, tick).
    pub fn at_with(&self, seed: u64, purpose: Purpose, robot: u32, tick: u64) -> f64 {
        if tick < self.from_tick || self.is_none() {
            return 0.0;
        }
        self.draw(&mut stream(seed, purpose, robot, 0, tick))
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

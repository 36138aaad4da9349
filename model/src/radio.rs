//! The radio medium (issue 29's first part, not yet wired to processes):
//! who can hear a robot's broadcast at a tick, and which of its messages
//! get through. Pure: the process that will act as the medium calls it
//! with the tick's true state.
//!
//! A link i → j can carry a message at tick k when both robots are alive,
//! neither is jammed, and ‖u_j − u_i‖ ≤ R_i, the sender's radio range: a
//! fixed `range_km`, or its radar range S_i(k) (the paper's power setting
//! then decides who hears, as ARGoS's range-and-bearing sender does). A
//! message over a link that can carry it is lost with `loss_probability`
//! (a Bernoulli draw per link and tick) and, with a path-loss model, when
//! the power it arrives with is under the receiver's sensitivity
//! (log-normal shadowing, gz-sim's RF model). Every draw comes from a
//! keyed stream (sender, receiver, tick), so what gets through never
//! depends on which process was faster, and a receiver hears its
//! messages in the senders' id order.

use glam::DVec3;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::Body;
use crate::streams::{Purpose, gaussian3, stream};

/// A message's payload limit when the scenario sets none (bytes): ARGoS's
/// 10 bytes are too few for the swarm algorithms it carries (its Buzz
/// users raise them to about 100); 128 holds a 16-number state of f64s.
pub const DEFAULT_MAX_BYTES: usize = 128;

/// The largest payload limit a scenario may set (bytes): a tick's inbox
/// of N − 1 such messages must fit a shared-memory sample.
pub const MAX_MAX_BYTES: usize = 1024;

/// Whose range decides who hears a sender.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RadioRange {
    /// The same radio range for every robot (km).
    Fixed(f64),
    /// The sender's radar range S_i(k) at the tick.
    Radar,
}

/// Log-normal path loss: the power a message arrives with at distance d
/// is P_tx − L₀ − 10·n·log10(d / 1 km) + σ·Z (dBm), Z a standard normal
/// per link and tick; it is heard when that is at least the sensitivity.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathLoss {
    pub tx_power_dbm: f64,
    /// L₀, the loss at the reference distance of 1 km (dB).
    pub reference_loss_db: f64,
    /// n, the fading exponent (2 in free space).
    pub exponent: f64,
    /// σ of the shadowing (dB); 0 makes the model a sharp range.
    pub sigma_db: f64,
    pub sensitivity_dbm: f64,
}

impl PathLoss {
    /// The power (dBm) a message sent over `distance_km` arrives with, for
    /// a standard-normal shadowing draw `z`. Below 1 m the distance counts
    /// as 1 m, so that coincident robots do not receive infinite power.
    pub fn received_dbm(&self, distance_km: f64, z: f64) -> f64 {
        let d = distance_km.max(1e-3);
        self.tx_power_dbm - self.reference_loss_db - 10.0 * self.exponent * d.log10()
            + self.sigma_db * z
    }
}

/// The medium's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct Medium {
    pub range: RadioRange,
    /// A payload longer than this is refused, not cut (bytes).
    pub max_bytes: usize,
    pub loss_probability: f64,
    pub path_loss: Option<PathLoss>,
    /// The standard deviation (km, per axis) of the sender's relative
    /// position a receiver gets with its message, as the radar's noise.
    pub position_noise_km: f64,
}

impl Default for Medium {
    fn default() -> Self {
        Self {
            range: RadioRange::Radar,
            max_bytes: DEFAULT_MAX_BYTES,
            loss_probability: 0.0,
            path_loss: None,
            position_noise_km: 0.0,
        }
    }
}

/// One message heard: from whom (an index) and where it seemed to come
/// from (the sender's noisy position relative to the receiver, km).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heard {
    pub sender: usize,
    pub relative_km: DVec3,
}

/// Why a payload was not sent.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Refused {
    /// Longer than the medium's `max_bytes` (its length).
    TooLong(usize),
}

impl Medium {
    /// The sender's radio range at this tick (km).
    pub fn range_of(&self, sender: &Body) -> f64 {
        match self.range {
            RadioRange::Fixed(km) => km,
            RadioRange::Radar => sender.range_km,
        }
    }

    /// Whether the link `from` → `to` (distinct robots) can carry a
    /// message at this tick: the radio graph's rule.
    pub fn can_carry(&self, from: &Body, to: &Body) -> bool {
        from.is_alive()
            && to.is_alive()
            && !from.jammed
            && !to.jammed
            && (to.position - from.position).length() <= self.range_of(from)
    }

    /// The radio graph: for each robot the robots its broadcast can reach
    /// at this tick, in index order.
    pub fn graph(&self, bodies: &[Body]) -> Vec<Vec<usize>> {
        (0..bodies.len())
            .map(|i| {
                (0..bodies.len())
                    .filter(|&j| j != i && self.can_carry(&bodies[i], &bodies[j]))
                    .collect()
            })
            .collect()
    }

    /// A payload the medium accepts, or why not: the medium never cuts a
    /// message (a cut message would be a different one).
    pub fn check_payload(&self, payload: &[u8]) -> Result<(), Refused> {
        match payload.len() <= self.max_bytes {
            true => Ok(()),
            false => Err(Refused::TooLong(payload.len())),
        }
    }

    /// What `receiver` hears at `tick` of the robots that broadcast
    /// (`sent[i]`), in the senders' index order. Robot ids are indices + 1
    /// in the streams' keys, as everywhere in the model.
    pub fn heard_by(
        &self,
        seed: u64,
        tick: u64,
        bodies: &[Body],
        sent: &[bool],
        receiver: usize,
    ) -> Vec<Heard> {
        let Some(to) = bodies.get(receiver) else {
            return Vec::new();
        };
        (0..bodies.len())
            .filter(|&i| i != receiver && sent.get(i) == Some(&true))
            .filter(|&i| self.can_carry(&bodies[i], to))
            .filter(|&i| self.gets_through(seed, tick, &bodies[i], to, i, receiver))
            .map(|i| {
                let (a, b) = (id(i), id(receiver));
                let mut noise = stream(seed, Purpose::RadioPosition, b, a, tick);
                let e = gaussian3(&mut noise, self.position_noise_km);
                Heard {
                    sender: i,
                    relative_km: bodies[i].position - to.position + DVec3::from_array(e),
                }
            })
            .collect()
    }

    /// The loss draws of one link at one tick: the Bernoulli loss, then
    /// the path loss, each from the link's own stream.
    fn gets_through(
        &self,
        seed: u64,
        tick: u64,
        from: &Body,
        to: &Body,
        i: usize,
        j: usize,
    ) -> bool {
        let mut draws = stream(seed, Purpose::RadioLoss, id(i), id(j), tick);
        let lost = draws.random::<f64>() < self.loss_probability;
        let faded = self.path_loss.is_some_and(|model| {
            let z: f64 = StandardNormal.sample(&mut draws);
            let d = (to.position - from.position).length();
            model.received_dbm(d, z) < model.sensitivity_dbm
        });
        !lost && !faded
    }
}

fn id(index: usize) -> u32 {
    u32::try_from(index + 1).expect("robot ids fit u32")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::DeathCause;

    fn at(x: f64, range_km: f64) -> Body {
        Body::new(DVec3::new(x, 0.0, 0.0), range_km)
    }

    fn senders(heard: &[Heard]) -> Vec<usize> {
        heard.iter().map(|h| h.sender).collect()
    }

    #[test]
    fn the_senders_range_decides_who_hears() {
        // Robot 0 reaches 5 km, robot 1 only 1 km: 0 → 1 at 3 km carries,
        // 1 → 0 does not; robot 2 at 10 km is out of both.
        let bodies = [at(0.0, 5.0), at(3.0, 1.0), at(10.0, 5.0)];
        let radar = Medium::default();
        assert_eq!(radar.graph(&bodies), vec![vec![1], vec![], vec![]]);
        let fixed = Medium {
            range: RadioRange::Fixed(7.5),
            ..Medium::default()
        };
        assert_eq!(fixed.graph(&bodies), vec![vec![1], vec![0, 2], vec![1]]);
    }

    #[test]
    fn the_dead_and_the_jammed_neither_send_nor_hear() {
        let mut bodies = [at(0.0, 5.0), at(1.0, 5.0), at(2.0, 5.0)];
        bodies[1].death = Some(DeathCause::Scheduled);
        bodies[2].jammed = true;
        let medium = Medium::default();
        assert_eq!(medium.graph(&bodies), vec![Vec::<usize>::new(); 3]);
        let all = [true; 3];
        for receiver in 0..3 {
            assert!(medium.heard_by(1, 0, &bodies, &all, receiver).is_empty());
        }
    }

    #[test]
    fn a_receiver_hears_in_sender_order_only_those_that_sent() {
        let bodies = [at(0.0, 5.0), at(1.0, 5.0), at(2.0, 5.0), at(3.0, 5.0)];
        let medium = Medium::default();
        let sent = [true, false, true, true];
        assert_eq!(
            senders(&medium.heard_by(1, 0, &bodies, &sent, 1)),
            [0, 2, 3]
        );
        assert_eq!(senders(&medium.heard_by(1, 0, &bodies, &sent, 2)), [0, 3]);
        // Without noise the position is the true relative one.
        let heard = medium.heard_by(1, 0, &bodies, &sent, 1);
        assert_eq!(heard[0].relative_km, DVec3::new(-1.0, 0.0, 0.0));
    }

    #[test]
    fn loss_is_a_draw_per_link_and_tick_whatever_the_order_asked() {
        let bodies: Vec<Body> = (0..8).map(|i| at(f64::from(i) * 0.1, 5.0)).collect();
        let medium = Medium {
            loss_probability: 0.5,
            position_noise_km: 0.01,
            ..Medium::default()
        };
        let sent = vec![true; 8];
        let forward: Vec<Vec<Heard>> = (0..8)
            .map(|r| medium.heard_by(9, 4, &bodies, &sent, r))
            .collect();
        let backward: Vec<Vec<Heard>> = (0..8)
            .rev()
            .map(|r| medium.heard_by(9, 4, &bodies, &sent, r))
            .collect();
        assert!(forward.iter().eq(backward.iter().rev()));
        // Half of the 56 links, near enough, and another tick draws anew.
        let got: usize = forward.iter().map(Vec::len).sum();
        assert!((14..=42).contains(&got), "{got} of 56");
        let later: Vec<Vec<Heard>> = (0..8)
            .map(|r| medium.heard_by(9, 5, &bodies, &sent, r))
            .collect();
        assert_ne!(forward, later);
        let none = Medium {
            loss_probability: 1.0,
            ..medium.clone()
        };
        assert!((0..8).all(|r| none.heard_by(9, 4, &bodies, &sent, r).is_empty()));
    }

    #[test]
    fn path_loss_without_shadowing_is_a_sharp_range() {
        // 0 dBm sent, 40 dB at 1 km, n = 2, sensitivity -60 dBm: heard up
        // to 10 km (-40 - 20·log10(10) = -60), not beyond.
        let model = PathLoss {
            tx_power_dbm: 0.0,
            reference_loss_db: 40.0,
            exponent: 2.0,
            sigma_db: 0.0,
            sensitivity_dbm: -60.0,
        };
        assert!((model.received_dbm(10.0, 0.0) + 60.0).abs() < 1e-12);
        assert_eq!(model.received_dbm(0.0, 0.0), model.received_dbm(1e-3, 0.0));
        let medium = Medium {
            range: RadioRange::Fixed(50.0),
            path_loss: Some(model),
            ..Medium::default()
        };
        let bodies = [at(0.0, 5.0), at(9.9, 5.0), at(10.1, 5.0)];
        assert_eq!(senders(&medium.heard_by(1, 0, &bodies, &[true; 3], 0)), [1]);
    }

    #[test]
    fn a_payload_over_the_limit_is_refused_never_cut() {
        let medium = Medium::default();
        assert_eq!(medium.check_payload(&[0; DEFAULT_MAX_BYTES]), Ok(()));
        assert_eq!(
            medium.check_payload(&[0; DEFAULT_MAX_BYTES + 1]),
            Err(Refused::TooLong(DEFAULT_MAX_BYTES + 1))
        );
        assert_eq!(medium.check_payload(&[]), Ok(()));
    }
}

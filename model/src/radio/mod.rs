//! The radio medium (MODEL.md "The radio"): who can hear a robot's
//! broadcast at a tick, and which of its messages get through. Pure: the
//! radar emulator, which acts as the medium, calls it with the tick's true
//! state, and the orchestrator draws the same radio graph from the frames.
//!
//! A link i → j can carry a message at tick k when both robots are alive,
//! neither is jammed or blacked out, and ‖u_j − u_i‖ ≤ R_i, the sender's
//! radio range: a fixed `range_km`, or its radar range S_i(k) (the paper's
//! power setting then decides who hears, as ARGoS's range-and-bearing
//! sender does). A message is judged at the tick it arrives: sent at tick
//! s, it arrives at s + 1 + `delay_ticks` + ⌊L / P⌋, over the links of
//! that tick, where L is the message's latency drawn from `[radio.latency]`
//! (ms; none by default) and P the tick's length, dt_s / time_scale.
//! Over a link that can carry it, it is lost with `loss_probability` (a
//! Bernoulli draw per link and message) and, with a path-loss model, when
//! the power it arrives with is under the receiver's sensitivity
//! (log-normal shadowing, gz-sim's RF model). Every draw comes from a
//! keyed stream (sender, receiver, tick sent), so what gets through never
//! depends on which process was faster, and a receiver hears its messages
//! in the order (tick sent, sender id).

mod air;
mod keys;

pub use air::{Air, InFlight};
pub use keys::{BlackoutKeys, PathLossKeys, RadioBounds, RadioError, RadioKeys};

use glam::DVec3;
use rand::RngExt;
use rand_distr::{Distribution, StandardNormal};

use crate::Body;
use crate::area::Sphere;
use crate::streams::{Purpose, gaussian3, stream};

/// A message's payload limit when the scenario sets none (bytes): ARGoS's
/// 10 bytes are too few for the swarm algorithms it carries (its Buzz
/// users raise them to about 100); 128 holds a 16-number state of f64s.
pub const DEFAULT_MAX_BYTES: usize = 128;

/// The largest payload limit a scenario may set (bytes): the robot's
/// outgoing sample is sized for it.
pub const MAX_MAX_BYTES: usize = 1024;

/// The longest delivery delay a scenario may set (ticks): the medium holds
/// every message in flight, so this bounds its memory.
pub const MAX_DELAY_TICKS: u64 = 1000;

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
/// per link and message; it is heard when that is at least the
/// sensitivity.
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

/// A radio outage: from tick `from_tick` up to (not including)
/// `until_tick`, the listed robots' radios, and those of the robots inside
/// `sphere`, neither send nor hear (their radar is untouched).
#[derive(Debug, Clone, PartialEq)]
pub struct Blackout {
    pub from_tick: u64,
    pub until_tick: u64,
    /// Robot ids.
    pub robots: Vec<u32>,
    pub sphere: Option<Sphere>,
}

impl Blackout {
    /// Whether robot `index`, at `position`, is blacked out at `tick`.
    pub fn holds(&self, tick: u64, index: usize, position: DVec3) -> bool {
        (self.from_tick..self.until_tick).contains(&tick)
            && (self.robots.contains(&id(index)) || self.sphere.is_some_and(|s| s.holds(position)))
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
    /// Ticks a message spends in flight beyond the next tick.
    pub delay_ticks: u64,
    /// A message's latency (ms, drawn per message), when it has one.
    pub latency: Option<crate::Delay>,
    /// A tick's length in ms, dt_s / time_scale: the latency's unit of
    /// delivery.
    pub tick_ms: f64,
    /// Planar mode: the position noise keeps to the plane, as the radar's.
    pub planar: bool,
    pub blackouts: Vec<Blackout>,
}

impl Default for Medium {
    fn default() -> Self {
        Self {
            range: RadioRange::Radar,
            max_bytes: DEFAULT_MAX_BYTES,
            loss_probability: 0.0,
            path_loss: None,
            position_noise_km: 0.0,
            delay_ticks: 0,
            latency: None,
            tick_ms: 1000.0,
            planar: false,
            blackouts: Vec::new(),
        }
    }
}

/// One message heard: which of the tick's arrivals (an index into them)
/// and where its sender seemed to be (relative to the receiver, km).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Heard {
    pub message: usize,
    pub relative_km: DVec3,
}

/// What one receiver got of a tick's arrivals.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Reception {
    pub heard: Vec<Heard>,
    /// Arrivals over a link that could carry them, lost to the loss draws.
    pub lost: u32,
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

    /// Whether robot `index`'s radio is on at `tick`: alive, not jammed,
    /// not blacked out.
    pub fn is_on(&self, tick: u64, bodies: &[Body], index: usize) -> bool {
        let body = &bodies[index];
        body.is_alive()
            && !body.jammed
            && !self
                .blackouts
                .iter()
                .any(|b| b.holds(tick, index, body.position))
    }

    /// Whether the link `from` → `to` (distinct robots, by index) can carry
    /// a message at `tick`: the radio graph's rule.
    pub fn can_carry(&self, tick: u64, bodies: &[Body], from: usize, to: usize) -> bool {
        self.carries(bodies, &self.radios_on(tick, bodies), from, to)
    }

    /// The link rule given the tick's radios (`on`, [`Medium::radios_on`]):
    /// distinct robots, both radios on, the receiver in the sender's range.
    fn carries(&self, bodies: &[Body], on: &[bool], from: usize, to: usize) -> bool {
        from != to
            && on.get(from) == Some(&true)
            && on.get(to) == Some(&true)
            && (bodies[to].position - bodies[from].position).length()
                <= self.range_of(&bodies[from])
    }

    /// Which robots' radios are on at `tick` ([`Medium::is_on`] of each).
    pub fn radios_on(&self, tick: u64, bodies: &[Body]) -> Vec<bool> {
        (0..bodies.len())
            .map(|i| self.is_on(tick, bodies, i))
            .collect()
    }

    /// Whether the radio graph at `tick` is the sensing graph: a sender
    /// reaches as far as its radar and no blackout holds, so a link is
    /// exactly a detection (the same pairs, the same comparison).
    pub fn is_sensing_graph_at(&self, tick: u64) -> bool {
        self.range == RadioRange::Radar
            && !self
                .blackouts
                .iter()
                .any(|b| (b.from_tick..b.until_tick).contains(&tick))
    }

    /// The radio graph at `tick`: for each robot the robots its broadcast
    /// can reach, in index order.
    pub fn graph(&self, tick: u64, bodies: &[Body]) -> Vec<Vec<usize>> {
        let on = self.radios_on(tick, bodies);
        (0..bodies.len())
            .map(|i| {
                (0..bodies.len())
                    .filter(|&j| self.carries(bodies, &on, i, j))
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

    /// The tick the message robot `sender` (by index) sent at `sent_tick`
    /// arrives at: the next, plus `delay_ticks`, plus the ticks its latency
    /// spans whole (a latency under a tick still arrives at the next, as a
    /// tick's messages go out at its start), at most [`MAX_DELAY_TICKS`]
    /// after the next in all.
    pub fn arrival_tick(&self, seed: u64, sender: usize, sent_tick: u64) -> u64 {
        let latency_ticks = match &self.latency {
            Some(latency) => {
                let ms = latency.at_with(seed, Purpose::RadioLatency, id(sender), sent_tick);
                (ms / self.tick_ms).floor().min(MAX_DELAY_TICKS as f64) as u64
            }
            None => 0,
        };
        sent_tick + 1 + (self.delay_ticks + latency_ticks).min(MAX_DELAY_TICKS)
    }

    /// What `receiver` gets at `tick` of the messages arriving then
    /// (`arrivals`, in the order (tick sent, sender)): the ones its links
    /// carry and the loss draws let through, in that order, into
    /// `reception` (cleared first, its buffer serving every receiver of a
    /// tick). `on` is the tick's [`Medium::radios_on`], computed once for
    /// every receiver.
    #[allow(clippy::too_many_arguments)]
    pub fn receive_into(
        &self,
        seed: u64,
        tick: u64,
        bodies: &[Body],
        on: &[bool],
        arrivals: &[InFlight],
        receiver: usize,
        reception: &mut Reception,
    ) {
        reception.heard.clear();
        reception.lost = 0;
        if on.get(receiver) != Some(&true) {
            return;
        }
        let to = &bodies[receiver];
        for (message, arrival) in arrivals.iter().enumerate() {
            let i = arrival.sender;
            if i >= bodies.len() || !self.carries(bodies, on, i, receiver) {
                continue;
            }
            if !self.gets_through(seed, arrival.sent_tick, &bodies[i], to, i, receiver) {
                reception.lost += 1;
                continue;
            }
            let mut noise = stream(seed, Purpose::RadioPosition, id(receiver), id(i), tick);
            let mut e = DVec3::from_array(gaussian3(&mut noise, self.position_noise_km));
            if self.planar {
                e = crate::in_plane(e);
            }
            reception.heard.push(Heard {
                message,
                relative_km: bodies[i].position - to.position + e,
            });
        }
    }

    /// The loss draws of one link for the message sent at `sent_tick`: the
    /// Bernoulli loss, then the path loss, each from the link's own stream.
    fn gets_through(
        &self,
        seed: u64,
        sent_tick: u64,
        from: &Body,
        to: &Body,
        i: usize,
        j: usize,
    ) -> bool {
        if self.loss_probability == 0.0 && self.path_loss.is_none() {
            return true;
        }
        let mut draws = stream(seed, Purpose::RadioLoss, id(i), id(j), sent_tick);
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

    impl Medium {
        /// [`Medium::receive_into`] a reception of its own.
        fn receive(
            &self,
            seed: u64,
            tick: u64,
            bodies: &[Body],
            on: &[bool],
            arrivals: &[InFlight],
            receiver: usize,
        ) -> Reception {
            let mut reception = Reception::default();
            self.receive_into(seed, tick, bodies, on, arrivals, receiver, &mut reception);
            reception
        }
    }

    fn at(x: f64, range_km: f64) -> Body {
        Body::new(DVec3::new(x, 0.0, 0.0), range_km)
    }

    /// One message from each of `senders`, sent at tick 0.
    fn from(senders: &[usize]) -> Vec<InFlight> {
        senders
            .iter()
            .map(|&sender| InFlight {
                sender,
                sent_tick: 0,
                payload: vec![sender as u8],
            })
            .collect()
    }

    proptest::proptest! {
        /// The rule the orchestrator relies on to take the sensing graph as
        /// the radio graph: following the radar, with no blackout, a link
        /// is exactly a detection, whoever is dead or jammed.
        #[test]
        fn following_the_radar_the_radio_graph_is_the_sensing_graph(
            robots in proptest::collection::vec(
                (0.0..20.0f64, 0.0..20.0f64, 0.0..12.0f64, 0u8..6),
                1..12,
            )
        ) {
            let bodies: Vec<Body> = robots
                .iter()
                .map(|&(x, y, range, state)| {
                    let mut body = Body::new(DVec3::new(x, y, 5.0), range);
                    body.jammed = state == 1;
                    if state == 2 {
                        body.death = Some(DeathCause::Scheduled);
                    }
                    body
                })
                .collect();
            let medium = Medium::default();
            proptest::prop_assert!(medium.is_sensing_graph_at(3));
            proptest::prop_assert_eq!(medium.graph(3, &bodies), crate::graph::adjacency(&bodies));
        }
    }

    #[test]
    fn a_latency_adds_the_ticks_it_spans_whole_seeded_and_capped() {
        let fixed = |ms: f64| Medium {
            latency: Some(crate::Delay {
                fixed_ms: ms,
                ..crate::Delay::default()
            }),
            tick_ms: 10.0,
            delay_ticks: 2,
            ..Medium::default()
        };
        // Under a tick: the next tick (plus delay_ticks), as without one.
        assert_eq!(fixed(9.9).arrival_tick(1, 0, 5), 8);
        assert_eq!(fixed(10.0).arrival_tick(1, 0, 5), 9);
        assert_eq!(fixed(35.0).arrival_tick(1, 0, 5), 11);
        // An hour at 10 ms a tick: capped, delay_ticks included.
        assert_eq!(
            fixed(3_600_000.0).arrival_tick(1, 0, 5),
            5 + 1 + MAX_DELAY_TICKS
        );
        let random = Medium {
            latency: Some(crate::Delay {
                random: crate::RandomDelay::Exponential { mean_ms: 20.0 },
                ..crate::Delay::default()
            }),
            tick_ms: 10.0,
            ..Medium::default()
        };
        let arrivals: Vec<u64> = (0..200).map(|t| random.arrival_tick(3, 4, t) - t).collect();
        // The same seed, sender and tick: the same draw; another seed: others.
        let again: Vec<u64> = (0..200).map(|t| random.arrival_tick(3, 4, t) - t).collect();
        let other: Vec<u64> = (0..200).map(|t| random.arrival_tick(4, 4, t) - t).collect();
        assert_eq!(arrivals, again);
        assert_ne!(arrivals, other);
        // Exponential, mean two ticks: about e^-1 of them within a tick of
        // the next, and some far later.
        let next = arrivals.iter().filter(|&&d| d == 1).count();
        assert!((40..=120).contains(&next), "{next} of 200 at the next tick");
        assert!(arrivals.iter().any(|&d| d >= 5), "{arrivals:?}");
    }

    fn heard_from(medium: &Medium, bodies: &[Body], arrivals: &[InFlight], r: usize) -> Vec<usize> {
        medium
            .receive(1, 1, bodies, &medium.radios_on(1, bodies), arrivals, r)
            .heard
            .iter()
            .map(|h| arrivals[h.message].sender)
            .collect()
    }

    #[test]
    fn the_senders_range_decides_who_hears() {
        // Robot 0 reaches 5 km, robot 1 only 1 km: 0 → 1 at 3 km carries,
        // 1 → 0 does not; robot 2 at 10 km is out of both.
        let bodies = [at(0.0, 5.0), at(3.0, 1.0), at(10.0, 5.0)];
        let radar = Medium::default();
        assert_eq!(radar.graph(0, &bodies), vec![vec![1], vec![], vec![]]);
        let fixed = Medium {
            range: RadioRange::Fixed(7.5),
            ..Medium::default()
        };
        assert_eq!(fixed.graph(0, &bodies), vec![vec![1], vec![0, 2], vec![1]]);
        for i in 0..3 {
            for j in 0..3 {
                let in_graph = fixed.graph(0, &bodies)[i].contains(&j);
                assert_eq!(fixed.can_carry(0, &bodies, i, j), in_graph);
            }
        }
    }

    #[test]
    fn the_dead_the_jammed_and_the_blacked_out_neither_send_nor_hear() {
        let mut bodies = [at(0.0, 5.0), at(1.0, 5.0), at(2.0, 5.0), at(3.0, 5.0)];
        bodies[1].death = Some(DeathCause::Scheduled);
        bodies[2].jammed = true;
        let medium = Medium {
            blackouts: vec![Blackout {
                from_tick: 1,
                until_tick: 3,
                robots: vec![4],
                sphere: None,
            }],
            ..Medium::default()
        };
        assert_eq!(medium.graph(1, &bodies), vec![Vec::<usize>::new(); 4]);
        assert_eq!(medium.graph(0, &bodies)[0], [3]);
        assert_eq!(medium.graph(3, &bodies)[3], [0]);
        let arrivals = from(&[0, 1, 2, 3]);
        for receiver in 0..4 {
            assert!(heard_from(&medium, &bodies, &arrivals, receiver).is_empty());
        }
    }

    #[test]
    fn a_blackout_over_an_area_takes_the_robots_inside_at_the_tick() {
        let bodies = [at(0.0, 5.0), at(1.0, 5.0), at(4.0, 5.0)];
        let medium = Medium {
            blackouts: vec![Blackout {
                from_tick: 0,
                until_tick: 10,
                robots: Vec::new(),
                sphere: Some(Sphere {
                    center: DVec3::new(4.0, 0.0, 0.0),
                    radius_km: 0.5,
                }),
            }],
            ..Medium::default()
        };
        assert_eq!(medium.graph(5, &bodies), vec![vec![1], vec![0], vec![]]);
        assert_eq!(medium.graph(10, &bodies)[2], [0, 1]);
    }

    #[test]
    fn a_receiver_hears_in_arrival_order_only_those_that_sent() {
        let bodies = [at(0.0, 5.0), at(1.0, 5.0), at(2.0, 5.0), at(3.0, 5.0)];
        let medium = Medium::default();
        let arrivals = from(&[0, 2, 3]);
        assert_eq!(heard_from(&medium, &bodies, &arrivals, 1), [0, 2, 3]);
        assert_eq!(heard_from(&medium, &bodies, &arrivals, 2), [0, 3]);
        // Without noise the position is the true relative one.
        let got = medium.receive(1, 1, &bodies, &medium.radios_on(1, &bodies), &arrivals, 1);
        assert_eq!(got.heard[0].relative_km, DVec3::new(-1.0, 0.0, 0.0));
    }

    #[test]
    fn loss_is_a_draw_per_link_and_message_whatever_the_order_asked() {
        let bodies: Vec<Body> = (0..8).map(|i| at(f64::from(i) * 0.1, 5.0)).collect();
        let medium = Medium {
            loss_probability: 0.5,
            position_noise_km: 0.01,
            ..Medium::default()
        };
        let arrivals = from(&[0, 1, 2, 3, 4, 5, 6, 7]);
        let forward: Vec<Reception> = (0..8)
            .map(|r| medium.receive(9, 4, &bodies, &[true; 8], &arrivals, r))
            .collect();
        let backward: Vec<Reception> = (0..8)
            .rev()
            .map(|r| medium.receive(9, 4, &bodies, &[true; 8], &arrivals, r))
            .collect();
        assert!(forward.iter().eq(backward.iter().rev()));
        // Half of the 56 links, near enough; every link is heard or lost.
        let got: usize = forward.iter().map(|r| r.heard.len()).sum();
        let lost: u32 = forward.iter().map(|r| r.lost).sum();
        assert!((14..=42).contains(&got), "{got} of 56");
        assert_eq!(got + lost as usize, 56);
        // Messages sent at another tick draw anew.
        let later: Vec<InFlight> = arrivals
            .iter()
            .map(|m| InFlight {
                sent_tick: 1,
                ..m.clone()
            })
            .collect();
        let again: Vec<Reception> = (0..8)
            .map(|r| medium.receive(9, 4, &bodies, &[true; 8], &later, r))
            .collect();
        assert_ne!(forward, again);
        let none = Medium {
            loss_probability: 1.0,
            ..medium.clone()
        };
        assert!((0..8).all(|r| {
            none.receive(9, 4, &bodies, &[true; 8], &arrivals, r)
                .heard
                .is_empty()
        }));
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
        assert_eq!(heard_from(&medium, &bodies, &from(&[1, 2]), 0), [1]);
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

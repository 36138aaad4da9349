//! The radar as the radio medium (`[radio]` only), pure: what each robot
//! hears at a tick (its inbox's bytes), what it sent with its command, and
//! the tick's tally per robot. The radar acts as the medium because it
//! already holds every robot's true position and range at the tick and
//! takes every command: the messages ride with the commands and the
//! inboxes with the detections, so the radio adds no process, no wake-up
//! and no hop. The server moves the samples.

use swarm_model::Body;
use swarm_model::radio::{Air, InFlight, Medium, RadioKeys, Reception};
use swarm_protocol::{MessageHeader, RadioHeader, RadioTally, inbox};

/// The medium of one run.
#[derive(Debug)]
pub struct RadioMedium {
    keys: RadioKeys,
    medium: Medium,
    seed: u64,
    run: u64,
    air: Air,
    /// The messages arriving at the tick being served.
    arriving: Vec<InFlight>,
    /// Per robot, the tick being served.
    tallies: Vec<RadioTally>,
    /// Per robot, whether it has sent its message of the tick.
    sent: Vec<bool>,
    /// Per robot, whether its radio is on at the tick being served.
    on: Vec<bool>,
    /// One receiver's reception, its buffer reused for every receiver.
    reception: Reception,
    /// Payload buffers of messages delivered, reused for messages sent.
    spare: Vec<Vec<u8>>,
}

impl RadioMedium {
    pub fn new(keys: RadioKeys, robots: usize) -> Self {
        Self {
            medium: keys.medium(1.0, 1000.0, 0.0, false),
            keys,
            seed: 0,
            run: 0,
            air: Air::default(),
            arriving: Vec::new(),
            tallies: vec![RadioTally::default(); robots],
            sent: vec![false; robots],
            on: Vec::new(),
            reception: Reception::default(),
            spare: Vec::new(),
        }
    }

    /// A new run: its seed, tick (dt_s, and its length in ms, dt_s /
    /// time_scale), radar noise and whether it is planar; nothing in flight.
    pub fn start_run(
        &mut self,
        run: u64,
        seed: u64,
        tick: (f64, f64),
        radar_noise_km: f64,
        planar: bool,
    ) {
        let (dt_s, tick_ms) = tick;
        self.medium = self.keys.medium(dt_s, tick_ms, radar_noise_km, planar);
        self.seed = seed;
        self.run = run;
        self.air.clear();
    }

    /// Tick `tick` begins, with the robots in `bodies`: the messages
    /// arriving now are taken out of the air, and every robot's tally
    /// starts at zero.
    pub fn begin_tick(&mut self, tick: u64, bodies: &[Body]) {
        let delivered = std::mem::replace(&mut self.arriving, self.air.arriving(tick));
        self.spare.extend(delivered.into_iter().map(|m| m.payload));
        self.on = self.medium.radios_on(tick, bodies);
        self.tallies.fill(RadioTally::default());
        self.sent.fill(false);
    }

    /// Robot `receiver`'s inbox at `tick`: its records written to `out`
    /// (cleared first); returns how many messages it heard.
    pub fn inbox(&mut self, tick: u64, bodies: &[Body], receiver: usize, out: &mut Vec<u8>) -> u32 {
        out.clear();
        let reception = &mut self.reception;
        self.medium.receive_into(
            self.seed,
            tick,
            bodies,
            &self.on,
            &self.arriving,
            receiver,
            reception,
        );
        for heard in &reception.heard {
            let message = &self.arriving[heard.message];
            let header = MessageHeader {
                sender: message.sender as u32 + 1,
                len: message.payload.len() as u32,
                sent_tick: message.sent_tick,
                relative_km: heard.relative_km.to_array(),
            };
            inbox::push(out, &header, &message.payload);
        }
        let tally = &mut self.tallies[receiver];
        tally.heard = reception.heard.len() as u32;
        tally.lost = reception.lost;
        tally.heard
    }

    /// Robot `index`'s outgoing samples, oldest first, taken at `tick`.
    /// At most one message of a robot goes in flight a tick: its message of
    /// this tick (at most `max_bytes`), or else the newest of an earlier
    /// tick that came after that tick's cutoff (realtime, or a robot that
    /// sent after its command), which goes out as if sent now, counted
    /// late; every other is refused. Samples of another run, or of a tick
    /// not yet served, are ignored.
    pub fn take<'a>(
        &mut self,
        index: usize,
        tick: u64,
        samples: impl IntoIterator<Item = (RadioHeader, &'a [u8])>,
    ) {
        let mut on_time: Option<&[u8]> = None;
        let mut late: Option<(u64, &[u8])> = None;
        let tally = &mut self.tallies[index];
        for (header, payload) in samples {
            if header.run != self.run || header.tick > tick {
                continue;
            }
            if header.tick < tick {
                tally.late += 1;
            }
            let accepted = self.medium.check_payload(payload).is_ok()
                && match header.tick == tick {
                    true => !self.sent[index] && on_time.is_none(),
                    false => true,
                };
            match (accepted, header.tick == tick) {
                (false, _) => tally.refused += 1,
                (true, true) => on_time = Some(payload),
                (true, false) => {
                    // A newer late one replaces an older.
                    if late.replace((header.tick, payload)).is_some() {
                        tally.refused += 1;
                    }
                }
            }
        }
        let chosen = match (on_time, late) {
            (Some(payload), late) => {
                tally.refused += u32::from(late.is_some());
                Some((tick, payload))
            }
            (None, Some(late)) if !self.sent[index] => Some(late),
            (None, Some(_)) => {
                tally.refused += 1;
                None
            }
            (None, None) => None,
        };
        if let Some((sent_tick, payload)) = chosen {
            self.sent[index] = true;
            tally.sent = 1;
            let mut buffer = self.spare.pop().unwrap_or_default();
            buffer.clear();
            buffer.extend_from_slice(payload);
            let message = InFlight {
                sender: index,
                sent_tick,
                payload: buffer,
            };
            // From the tick it goes out: a late one goes out now.
            let arrival = self.medium.arrival_tick(self.seed, index, tick);
            self.air.send(arrival, message);
        }
    }

    /// `[radio] max_bytes`.
    pub fn max_bytes(&self) -> usize {
        self.keys.max_bytes
    }

    /// The tick's tally, robot by robot.
    pub fn tallies(&self) -> &[RadioTally] {
        &self.tallies
    }

    /// Messages in flight and their payload bytes.
    pub fn in_flight(&self) -> (usize, usize) {
        (self.air.len(), self.air.payload_bytes())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use swarm_model::DVec3;

    fn header(run: u64, tick: u64) -> RadioHeader {
        RadioHeader { run, tick }
    }

    fn bodies() -> Vec<Body> {
        (0..3)
            .map(|i| Body::new(DVec3::new(f64::from(i), 0.0, 0.0), 5.0))
            .collect()
    }

    fn heard(radio: &mut RadioMedium, tick: u64, receiver: usize) -> Vec<(u32, u64, Vec<u8>)> {
        let mut out = Vec::new();
        radio.inbox(tick, &bodies(), receiver, &mut out);
        inbox::records(&out)
            .map(|(h, p)| (h.sender, h.sent_tick, p.to_vec()))
            .collect()
    }

    #[test]
    fn a_message_sent_at_a_tick_is_heard_at_the_next_stamped_with_its_sender() {
        let mut radio = RadioMedium::new(RadioKeys::default(), 3);
        radio.start_run(1, 7, (1.0, 1000.0), 0.0, false);
        radio.begin_tick(0, &bodies());
        radio.take(2, 0, [(header(1, 0), &b"hi"[..])]);
        assert_eq!(radio.tallies()[2].sent, 1);
        assert!(heard(&mut radio, 0, 0).is_empty());
        radio.begin_tick(1, &bodies());
        assert_eq!(heard(&mut radio, 1, 0), [(3, 0, b"hi".to_vec())]);
        assert_eq!(heard(&mut radio, 1, 1), [(3, 0, b"hi".to_vec())]);
        // Not to itself.
        assert!(heard(&mut radio, 1, 2).is_empty());
        assert_eq!(radio.tallies()[0].heard, 1);
        radio.begin_tick(2, &bodies());
        assert!(heard(&mut radio, 2, 0).is_empty());
    }

    #[test]
    fn over_the_limit_beyond_one_and_another_runs_are_refused_or_ignored() {
        let keys = RadioKeys {
            max_bytes: 4,
            ..RadioKeys::default()
        };
        let mut radio = RadioMedium::new(keys, 3);
        radio.start_run(2, 7, (1.0, 1000.0), 0.0, false);
        radio.begin_tick(5, &bodies());
        radio.take(
            0,
            5,
            [
                (header(1, 5), &b"old run"[..]),
                (header(2, 5), &b"too long"[..]),
                (header(2, 5), &b"ok"[..]),
                (header(2, 5), &b"more"[..]),
                (header(2, 6), &b"future"[..]),
            ],
        );
        let tally = radio.tallies()[0];
        assert_eq!((tally.sent, tally.refused, tally.late), (1, 2, 0));
        radio.begin_tick(6, &bodies());
        assert_eq!(heard(&mut radio, 6, 1), [(1, 5, b"ok".to_vec())]);
    }

    #[test]
    fn a_late_message_goes_out_a_tick_later_unless_one_of_the_tick_does() {
        let mut radio = RadioMedium::new(RadioKeys::default(), 3);
        radio.start_run(1, 7, (1.0, 1000.0), 0.0, false);
        radio.begin_tick(4, &bodies());
        radio.take(1, 4, [(header(1, 3), &b"late"[..])]);
        let tally = radio.tallies()[1];
        assert_eq!((tally.sent, tally.late, tally.refused), (1, 1, 0));
        // One of the tick and a late one: the tick's goes, the late one is
        // refused; one a tick, in flight or not.
        radio.take(
            2,
            4,
            [(header(1, 2), &b"old"[..]), (header(1, 4), &b"now"[..])],
        );
        let tally = radio.tallies()[2];
        assert_eq!((tally.sent, tally.late, tally.refused), (1, 1, 1));
        radio.begin_tick(5, &bodies());
        assert_eq!(
            heard(&mut radio, 5, 0),
            [(2, 3, b"late".to_vec()), (3, 4, b"now".to_vec())]
        );
    }

    #[test]
    fn a_delay_holds_messages_in_flight_and_memory_stays_bounded() {
        let keys = RadioKeys {
            delay_ticks: 2,
            ..RadioKeys::default()
        };
        let mut radio = RadioMedium::new(keys, 3);
        radio.start_run(1, 7, (1.0, 1000.0), 0.0, false);
        for tick in 0..50 {
            radio.begin_tick(tick, &bodies());
            let got = heard(&mut radio, tick, 0);
            match tick {
                0..=2 => assert!(got.is_empty()),
                _ => assert_eq!(got, [(2, tick - 3, vec![tick as u8 - 3])]),
            }
            radio.take(1, tick, [(header(1, tick), &[tick as u8][..])]);
            assert!(radio.in_flight().0 <= 3);
        }
    }
}

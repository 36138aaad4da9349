//! The messages in flight: what the medium holds between the tick a
//! message is sent and the tick it arrives. At most `delay_ticks + 1`
//! ticks' messages, one per robot and tick, so its memory is bounded by
//! the run's N and the medium's settings, never by the run's length.

use std::collections::VecDeque;

/// One message on its way.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct InFlight {
    /// The sender's index (its id − 1), stamped by the medium.
    pub sender: usize,
    pub sent_tick: u64,
    pub payload: Vec<u8>,
}

/// The medium's messages in flight, in the order they arrive.
#[derive(Debug, Clone, Default)]
pub struct Air {
    /// (arrival tick, message), kept sorted by (arrival, tick sent, sender).
    flying: VecDeque<(u64, InFlight)>,
}

impl Air {
    /// Puts `message` in flight, to arrive at `arrival`.
    pub fn send(&mut self, arrival: u64, message: InFlight) {
        let key = |a: u64, m: &InFlight| (a, m.sent_tick, m.sender);
        let new = key(arrival, &message);
        // Messages come in nearly in order: look from the back.
        let at = self
            .flying
            .iter()
            .rposition(|(a, m)| key(*a, m) <= new)
            .map_or(0, |i| i + 1);
        self.flying.insert(at, (arrival, message));
    }

    /// The messages arriving at `tick` (and any that were due before it),
    /// in the order (tick sent, sender), taken out of the air.
    pub fn arriving(&mut self, tick: u64) -> Vec<InFlight> {
        let mut due = Vec::new();
        while self.flying.front().is_some_and(|(a, _)| *a <= tick) {
            due.push(self.flying.pop_front().expect("just looked").1);
        }
        due
    }

    /// Messages in flight.
    pub fn len(&self) -> usize {
        self.flying.len()
    }

    pub fn is_empty(&self) -> bool {
        self.flying.is_empty()
    }

    /// Bytes of payload in flight.
    pub fn payload_bytes(&self) -> usize {
        self.flying.iter().map(|(_, m)| m.payload.len()).sum()
    }

    /// Forgets everything (a new run).
    pub fn clear(&mut self) {
        self.flying.clear();
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn message(sender: usize, sent_tick: u64) -> InFlight {
        InFlight {
            sender,
            sent_tick,
            payload: vec![sender as u8],
        }
    }

    #[test]
    fn messages_arrive_in_tick_then_sender_order_whatever_order_they_were_sent() {
        let mut air = Air::default();
        air.send(3, message(2, 2));
        air.send(3, message(0, 2));
        air.send(5, message(1, 2));
        air.send(3, message(1, 1));
        assert!(air.arriving(2).is_empty());
        let got: Vec<(usize, u64)> = air
            .arriving(3)
            .iter()
            .map(|m| (m.sender, m.sent_tick))
            .collect();
        assert_eq!(got, [(1, 1), (0, 2), (2, 2)]);
        assert_eq!(air.len(), 1);
        assert_eq!(air.arriving(9).len(), 1);
        assert!(air.is_empty());
    }
}

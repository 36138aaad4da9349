//! A robot's radio (`[radio]` only, MODEL.md "The radio"): the messages it
//! heard this tick and the one it sends with its command.

use glam::DVec3;
use swarm_model::radio::RadioKeys;
use swarm_protocol::RobotId;

/// One message heard.
#[derive(Debug, Clone, PartialEq)]
pub struct Message {
    /// Who sent it, stamped by the medium (never by the sender).
    pub sender: RobotId,
    pub payload: Vec<u8>,
    /// The tick it was sent at.
    pub tick: u64,
    /// Where its sender seemed to be at this tick, relative to this robot
    /// (km, noisy like a detection): it ties a message to a detection.
    pub position: DVec3,
}

/// Why [`Context::send`](crate::Context::send) did not send.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum SendError {
    #[error("this run has no radio: the scenario has no [radio]")]
    NoRadio,
    #[error("a message of {len} bytes is over the run's radio.max_bytes = {max}")]
    TooLong { len: usize, max: usize },
    #[error("one message a tick: this tick's is already sent")]
    AlreadySent,
}

/// The radio as the agent's context holds it.
#[derive(Debug, Clone, Default)]
pub(crate) struct Radio {
    /// `[radio]`'s keys, when the run has a radio.
    pub keys: Option<RadioKeys>,
    /// What this tick's decision sends.
    pub outgoing: Option<Vec<u8>>,
}

impl Radio {
    pub fn send(&mut self, payload: &[u8]) -> Result<(), SendError> {
        let keys = self.keys.as_ref().ok_or(SendError::NoRadio)?;
        if payload.len() > keys.max_bytes {
            return Err(SendError::TooLong {
                len: payload.len(),
                max: keys.max_bytes,
            });
        }
        if self.outgoing.is_some() {
            return Err(SendError::AlreadySent);
        }
        self.outgoing = Some(payload.to_vec());
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn send_refuses_without_radio_over_the_limit_and_twice() {
        let mut radio = Radio::default();
        assert_eq!(radio.send(b"x"), Err(SendError::NoRadio));
        radio.keys = Some(RadioKeys {
            max_bytes: 3,
            ..RadioKeys::default()
        });
        assert_eq!(
            radio.send(b"four"),
            Err(SendError::TooLong { len: 4, max: 3 })
        );
        assert_eq!(radio.send(b"abc"), Ok(()));
        assert_eq!(radio.send(b"a"), Err(SendError::AlreadySent));
        assert_eq!(radio.outgoing.as_deref(), Some(&b"abc"[..]));
    }
}

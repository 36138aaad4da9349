//! robot → orchestrator: an agent's own values (`context.log(name,
//! value)`), one sample per robot per tick on `swarm/agents/values`,
//! published just before the tick's command. Nothing here reaches the
//! world or the radar: the values are the agent's, for the outputs only
//! (`agent_values.csv`, the recording's `/agents/ID/values`).
//!
//! The orchestrator is the authority on what it keeps: an agent in any
//! language can send anything, so every sample is checked there
//! ([`AgentValue::name`], a finite value, the bounds below), and what fails
//! is dropped and counted per robot.

use iceoryx2::prelude::*;
use iceoryx2::service::Service as ServiceType;

use crate::RobotId;
use crate::services::{AgentValuesPublisher, Ipc, ServiceError, Services};

/// The most values one sample carries (the service's slice length); a
/// robot that logs more in a tick sends these and counts the rest in
/// [`AgentValuesHeader::unsent`].
pub const MAX_VALUES_PER_TICK: usize = 16;

/// The most names one robot may use in a run: values under a further
/// name are dropped (and counted).
pub const MAX_NAMES_PER_ROBOT: usize = 16;

/// The longest name, in bytes of UTF-8.
pub const MAX_NAME_BYTES: usize = 32;

/// Header of an agent-values sample; the payload is a slice of
/// [`AgentValue`], in the order the agent logged them.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::AgentValuesHeader")]
pub struct AgentValuesHeader {
    /// The run and tick the values were logged at (its detections').
    pub run: u64,
    pub tick: u64,
    /// The robot that logged them (the sender's own id).
    pub robot: u32,
    /// Values logged at this tick beyond the [`MAX_VALUES_PER_TICK`] the
    /// sample carries.
    pub unsent: u32,
}

/// One named value: `name_len` bytes of UTF-8 in `name` (the first
/// [`MAX_NAME_BYTES`] of them when it is longer, which the orchestrator
/// drops), the rest of `name` zero.
#[derive(Debug, Clone, Copy, PartialEq, ZeroCopySend)]
#[repr(C)]
#[type_name("swarm::AgentValue")]
pub struct AgentValue {
    pub value: f64,
    /// The name's whole length in bytes, even beyond `name`'s.
    pub name_len: u32,
    pub _reserved: u32,
    pub name: [u8; MAX_NAME_BYTES],
}

/// Why a value's name is not kept.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum BadName {
    Empty,
    /// Longer than [`MAX_NAME_BYTES`]: its length.
    TooLong(u32),
    NotUtf8,
}

impl AgentValue {
    /// `name` (cut to what fits; its whole length kept) and `value`.
    pub fn new(name: &[u8], value: f64) -> Self {
        let mut bytes = [0; MAX_NAME_BYTES];
        let kept = name.len().min(MAX_NAME_BYTES);
        bytes[..kept].copy_from_slice(&name[..kept]);
        Self {
            value,
            name_len: u32::try_from(name.len()).unwrap_or(u32::MAX),
            _reserved: 0,
            name: bytes,
        }
    }

    /// The name, if it is one the orchestrator keeps: 1 to
    /// [`MAX_NAME_BYTES`] bytes of UTF-8.
    pub fn name(&self) -> Result<&str, BadName> {
        let len = self.name_len as usize;
        if len == 0 {
            return Err(BadName::Empty);
        }
        if len > MAX_NAME_BYTES {
            return Err(BadName::TooLong(self.name_len));
        }
        std::str::from_utf8(&self.name[..len]).map_err(|_| BadName::NotUtf8)
    }

    /// Whether this is `name` (the bytes the sample holds and the length).
    fn is_named(&self, name: &[u8]) -> bool {
        let kept = name.len().min(MAX_NAME_BYTES);
        self.name_len as usize == name.len() && self.name[..kept] == name[..kept]
    }
}

/// A robot's own values, collected over one tick as its controller logs
/// them and published just before the tick's command ([`AgentLog::publish`]).
/// The publisher is opened at the first tick that has values, so a robot
/// that never logs opens nothing. An agent library holds one per robot.
pub struct AgentLog<S: ServiceType = Ipc> {
    values: Vec<AgentValue>,
    unsent: u32,
    publisher: Option<AgentValuesPublisher<S>>,
}

impl<S: ServiceType> Default for AgentLog<S> {
    fn default() -> Self {
        Self {
            values: Vec::with_capacity(MAX_VALUES_PER_TICK),
            unsent: 0,
            publisher: None,
        }
    }
}

impl<S: ServiceType + 'static> AgentLog<S> {
    pub fn new() -> Self {
        Self::default()
    }

    /// Logs `value` under `name` for this tick. A name logged again in the
    /// same tick replaces its value (keeping its place); beyond
    /// [`MAX_VALUES_PER_TICK`] names a tick's values are counted, not sent.
    /// Nothing is checked here: the orchestrator drops what it does not
    /// keep (NaN, a bad name, too many names) and counts it.
    pub fn log(&mut self, name: &str, value: f64) {
        self.log_bytes(name.as_bytes(), value);
    }

    /// [`AgentLog::log`] with the name's bytes as they are, UTF-8 or not.
    pub fn log_bytes(&mut self, name: &[u8], value: f64) {
        if let Some(v) = self.values.iter_mut().find(|v| v.is_named(name)) {
            v.value = value;
        } else if self.values.len() < MAX_VALUES_PER_TICK {
            self.values.push(AgentValue::new(name, value));
        } else {
            self.unsent = self.unsent.saturating_add(1);
        }
    }

    /// The values logged this tick so far.
    pub fn values(&self) -> &[AgentValue] {
        &self.values
    }

    /// Publishes this tick's values as one sample, if there are any (the
    /// first time opening the publisher), and empties the log for the next
    /// tick. Call it just before the tick's command is sent: the
    /// orchestrator takes a tick's values as complete when the next frame
    /// comes. It waits while the orchestrator's buffer for this robot is
    /// full (it holds more ticks than the world may run ahead of the
    /// orchestrator), so a value is never lost.
    pub fn publish(
        &mut self,
        services: &Services<S>,
        robot: RobotId,
        run: u64,
        tick: u64,
    ) -> Result<(), ServiceError> {
        // Nothing is unsent unless the sample is full.
        if self.values.is_empty() {
            return Ok(());
        }
        let header = AgentValuesHeader {
            run,
            tick,
            robot,
            unsent: std::mem::take(&mut self.unsent),
        };
        let publisher = match &mut self.publisher {
            Some(p) => p,
            None => self.publisher.insert(services.agent_values_publisher()?),
        };
        let sent = crate::services::send_agent_values(publisher, header, &self.values);
        self.values.clear();
        sent
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_name_is_kept_only_when_it_is_short_utf8_and_not_empty() {
        assert_eq!(AgentValue::new(b"estimate", 1.0).name(), Ok("estimate"));
        assert_eq!(
            AgentValue::new("é".repeat(16).as_bytes(), 1.0)
                .name()
                .map(str::len),
            Ok(32)
        );
        assert_eq!(AgentValue::new(b"", 1.0).name(), Err(BadName::Empty));
        let long = [b'a'; 40];
        let v = AgentValue::new(&long, 1.0);
        assert_eq!((v.name_len, v.name()), (40, Err(BadName::TooLong(40))));
        assert_eq!(
            AgentValue::new(b"\xff\xfe", 1.0).name(),
            Err(BadName::NotUtf8)
        );
        // A name cut in the middle of a character is not UTF-8 either way.
        assert_eq!(
            AgentValue::new(&"é".as_bytes()[..1], 1.0).name(),
            Err(BadName::NotUtf8)
        );
    }

    #[test]
    fn a_tick_keeps_one_value_per_name_in_the_order_first_logged() {
        let mut log = AgentLog::<Ipc>::new();
        log.log("b", 1.0);
        log.log("a", 2.0);
        log.log("b", 3.0);
        let kept: Vec<(&str, f64)> = log
            .values()
            .iter()
            .map(|v| (v.name().unwrap(), v.value))
            .collect();
        assert_eq!(kept, [("b", 3.0), ("a", 2.0)]);
        for i in 0..20 {
            log.log(&format!("n{i}"), f64::from(i));
        }
        assert_eq!(log.values().len(), MAX_VALUES_PER_TICK);
        assert_eq!(log.unsent, 6);
        // Two long names are told apart by their length too.
        let mut log = AgentLog::<Ipc>::new();
        log.log_bytes(&[b'x'; 40], 1.0);
        log.log_bytes(&[b'x'; 41], 2.0);
        assert_eq!(log.values().len(), 2);
    }
}

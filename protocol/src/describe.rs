//! The wire protocol described from its own definitions, for `swarm
//! protocol --json`: every payload's layout (from `size_of`, `align_of`,
//! `offset_of` and iceoryx2's type names), every service's spec for a given
//! N, the event ids, the codes carried as `u32`, the domain's iceoryx2
//! settings and an agent's arguments. An agent written in another language
//! checks itself against this description of the binary it runs with
//! rather than against numbers copied by hand. PROTOCOL.md explains it.

use core::mem::{align_of, offset_of, size_of};

use iceoryx2::prelude::{SignalHandlingMode, ZeroCopySend};
use serde::ser::{Serialize, SerializeMap, Serializer};
use swarm_model::{ClockMode, ControllerKind, DeathCause, LatePolicy};

use crate::agent_to_orchestrator::{MAX_NAME_BYTES, MAX_NAMES_PER_ROBOT, MAX_VALUES_PER_TICK};
use crate::domain::PREFIX_STEM;
use crate::process_args::AGENT_ARGUMENTS;
use crate::services::{
    HISTORY, SIGNAL_HANDLING, Service, Spec, VERSION_ATTRIBUTE, control, deaths_event_id,
    radar_ready_id, world_ready_id,
};
use crate::{
    AgentValue, AgentValuesHeader, BodyState, Command, CommandStatus, DeathNotice, DelaySpec,
    Detection, DetectionHeader, Domain, FailureSpec, ForwardedCommand, FrameHeader, InboxHeader,
    MessageHeader, PROTOCOL_VERSION, RADIO_VARIABLE, RadioHeader, RadioTally, RadioTallyHeader,
    RobotSetup, RunConfig, RunTag, SenseControl, Steer, Steered, TickHeader,
};

/// Everything `swarm protocol --json` prints, for a run of `robots` robots.
#[derive(Debug, Clone, serde::Serialize)]
pub struct Description {
    pub protocol_version: u32,
    pub version_attribute: VersionAttribute,
    pub robots: u32,
    pub types: Vec<TypeLayout>,
    pub services: Vec<ServiceDescription>,
    pub events: Events,
    pub sense_control: Codes,
    pub command_status: Codes,
    pub controller_codes: Codes,
    pub clock_mode_codes: Codes,
    pub late_policy_codes: Codes,
    pub death_cause_codes: Codes,
    pub agent_values: AgentValueBounds,
    pub radio: RadioBounds,
    pub domain: DomainDescription,
    pub agent_arguments: Vec<&'static str>,
    pub endianness: &'static str,
}

/// What the orchestrator keeps of an agent's own values
/// (`swarm/agents/values`): more is dropped and counted.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct AgentValueBounds {
    pub max_values_per_tick: usize,
    pub max_names_per_robot: usize,
    pub max_name_bytes: usize,
}

/// The radio's limits and the inbox's layout (`[radio]` only; PROTOCOL.md
/// "The radio").
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct RadioBounds {
    /// The variable that carries `[radio]` as JSON; unset: no radio.
    pub environment: &'static str,
    pub default_max_bytes: usize,
    pub largest_max_bytes: usize,
    /// Each inbox record (a `swarm::MessageHeader`, then its payload) is
    /// padded to a multiple of this many bytes.
    pub record_align: usize,
    /// An inbox sample has room for a record of `max_bytes` from each of
    /// the N − 1 others.
    pub inbox_records: &'static str,
}

/// The attribute every service is created with and every opener requires.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct VersionAttribute {
    pub key: &'static str,
    pub value: String,
}

/// One `#[repr(C)]` type as it lies in shared memory.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct TypeLayout {
    /// iceoryx2's name of the type (`ZeroCopySend::type_name`).
    pub name: &'static str,
    pub size: usize,
    pub align: usize,
    /// In declaration order, which `#[repr(C)]` keeps in memory.
    pub fields: Vec<FieldLayout>,
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct FieldLayout {
    /// The Rust field's name.
    pub name: &'static str,
    /// iceoryx2's name of the field's type: `u64`, `[f64; 3]`, or a nested
    /// payload type's name.
    #[serde(rename = "type")]
    pub type_name: &'static str,
    /// Bytes from the start of the type.
    pub offset: usize,
    #[serde(skip)]
    pub size: usize,
    #[serde(skip)]
    pub align: usize,
}

impl FieldLayout {
    /// The field at `offset` of an `S` that `get` reads (it only names the
    /// field, so that its type is the struct's, never typed again here).
    fn of<S, T: ZeroCopySend>(name: &'static str, offset: usize, _get: fn(&S) -> &T) -> Self {
        Self {
            name,
            // SAFETY: type_name only returns a static string.
            type_name: unsafe { <T as ZeroCopySend>::type_name() },
            offset,
            size: size_of::<T>(),
            align: align_of::<T>(),
        }
    }
}

impl TypeLayout {
    fn of<T: ZeroCopySend>(fields: Vec<FieldLayout>) -> Self {
        Self {
            // SAFETY: type_name only returns a static string.
            name: unsafe { <T as ZeroCopySend>::type_name() },
            size: size_of::<T>(),
            align: align_of::<T>(),
            fields,
        }
    }

    /// Bytes between and after the fields (alignment padding).
    pub fn padding(&self) -> usize {
        self.size - self.fields.iter().map(|f| f.size).sum::<usize>()
    }
}

/// The layout of a struct whose fields are listed once: their offsets and
/// types come from the struct, and the pattern fails to compile unless
/// every field is listed.
macro_rules! layout {
    ($t:ident { $($field:ident),* $(,)? }) => {{
        let _every_field_is_listed = |v: &$t| {
            let $t { $($field: _),* } = v;
        };
        TypeLayout::of::<$t>(vec![
            $(FieldLayout::of(stringify!($field), offset_of!($t, $field), |v: &$t| &v.$field)),*
        ])
    }};
}

/// Every payload and user header of the protocol, then `()` (the user
/// header of the services that have none).
pub fn types() -> Vec<TypeLayout> {
    vec![
        layout!(Command {
            run,
            tick,
            velocity_km_s,
            next_range_km
        }),
        layout!(DetectionHeader {
            run,
            tick,
            range_km,
            control,
            _reserved
        }),
        layout!(Detection { relative_km }),
        layout!(RunConfig {
            run,
            seed,
            robots,
            anchor,
            dt_s,
            max_time_s,
            rendezvous_km,
            workspace_km,
            max_speed_km_s,
            process_noise_km,
            initial_range_km,
            max_range_km,
            radar_noise_km,
            range_step_km,
            controller,
            n_min,
            lambda_steps,
            clamp_to_target,
            robot_timeout_ms,
            clock_mode,
            late_policy,
            planar,
            time_scale,
        }),
        layout!(RobotSetup {
            position_km,
            id,
            placed,
            delay,
            task_value
        }),
        layout!(DelaySpec {
            fixed_ms,
            mean_ms,
            std_ms,
            median_ms,
            sigma,
            spike_probability,
            spike_ms,
            from_tick,
            distribution,
            spend,
        }),
        layout!(FailureSpec {
            tick,
            kind,
            target,
            count,
            fallback_random,
            repeat,
            center,
            until_tick,
            center_km,
            radius_km
        }),
        layout!(RunTag { run }),
        layout!(DeathNotice { run, robot, cause }),
        layout!(TickHeader {
            run,
            tick,
            lost_wakeups,
            _reserved
        }),
        layout!(ForwardedCommand {
            velocity_km_s,
            next_range_km,
            status,
            wrong_tick,
            extra,
            late,
            latency_us,
            late_latency_us,
        }),
        layout!(FrameHeader {
            run,
            tick,
            published_ns,
            scheduled_ns,
            commands_due_ns,
            status,
            robots,
            no_cut_vertex,
            overrun,
            lost_wakeups,
            realtime_priority,
        }),
        layout!(Steer {
            run,
            seq,
            action,
            count,
            rate_hz,
            kind,
            target,
            center,
            _reserved,
            jam_seq,
            center_km,
            radius_km,
        }),
        layout!(Steered {
            run,
            seq,
            tick,
            at_ns,
            outcome,
            destroyed,
            first_destroyed,
            _reserved,
            center_km,
        }),
        layout!(BodyState {
            position_km,
            range_km,
            alive,
            nonfinite_commands,
            overspeed_commands,
            invalid_range_commands,
            wrong_tick_commands,
            flood_commands,
            death_cause,
            missed_ticks,
            late_commands,
            latency_us,
            late_latency_us,
            jammed,
            velocity_km_s,
        }),
        layout!(RadioHeader { run, tick }),
        layout!(InboxHeader {
            run,
            tick,
            messages,
            _reserved
        }),
        layout!(MessageHeader {
            sender,
            len,
            sent_tick,
            relative_km
        }),
        layout!(RadioTallyHeader { run, tick }),
        layout!(RadioTally {
            sent,
            heard,
            lost,
            refused,
            late,
            _reserved
        }),
        layout!(AgentValuesHeader {
            run,
            tick,
            robot,
            unsent
        }),
        layout!(AgentValue {
            value,
            name_len,
            _reserved,
            name
        }),
        // The radio's payloads are bytes.
        TypeLayout::of::<u8>(Vec::new()),
        TypeLayout::of::<()>(Vec::new()),
    ]
}

/// One service, per-robot ones once with `{id}` in the name.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(untagged)]
pub enum ServiceDescription {
    PubSub(PubSubDescription),
    Event(EventDescription),
}

impl ServiceDescription {
    pub fn name(&self) -> &str {
        match self {
            Self::PubSub(s) => &s.name,
            Self::Event(s) => &s.name,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct PubSubDescription {
    pub name: String,
    /// `publish_subscribe`.
    pub pattern: &'static str,
    pub payload: &'static str,
    pub slice: bool,
    pub user_header: &'static str,
    pub max_slice_len: usize,
    pub publishers: usize,
    pub subscribers: usize,
    pub nodes: usize,
    pub history: usize,
    pub subscriber_max_buffer: usize,
    pub subscriber_buffer: usize,
    pub safe_overflow: bool,
    pub per_robot: bool,
    pub written_by: &'static str,
    pub read_by: &'static str,
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct EventDescription {
    pub name: String,
    /// `event`.
    pub pattern: &'static str,
    pub notifiers: usize,
    pub listeners: usize,
    pub nodes: usize,
    pub event_id_max: usize,
    pub per_robot: bool,
    pub written_by: &'static str,
    pub read_by: &'static str,
    pub event_ids: Vec<EventIdMeaning>,
}

/// An event id a service carries and what it means.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct EventIdMeaning {
    pub id: EventIdValue,
    pub meaning: &'static str,
}

/// A number, or in words: `any` (the listener takes whatever came), or a
/// range such as `1..=10`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
#[serde(untagged)]
pub enum EventIdValue {
    Id(usize),
    Words(String),
}

/// Who opens a service's sending and its receiving ports (in
/// world-server/, radar-emulator/, robot-agent/ and the orchestrator's
/// pool).
fn ends(service: Service) -> (&'static str, &'static str) {
    match service {
        Service::Frame => ("world", "radar, orchestrator"),
        Service::FrameReady => ("world", "radar"),
        Service::Commands => ("radar", "world"),
        Service::CommandsReady => ("radar", "world"),
        Service::CommandReady => ("every robot, orchestrator", "radar"),
        Service::Ready => ("every robot, world, radar", "orchestrator"),
        Service::Control => ("orchestrator", "world"),
        Service::Config => ("orchestrator", "world, radar, every robot"),
        Service::Failures => ("orchestrator", "world"),
        Service::Deaths => ("orchestrator", "radar"),
        Service::Steer => ("orchestrator", "world"),
        Service::Steered => ("world", "orchestrator"),
        Service::AgentValues => ("every robot that logs", "orchestrator"),
        Service::Command(_) => ("robot {id}", "radar"),
        Service::Detections(_) => ("radar", "robot {id}"),
        Service::DetectionsReady(_) => ("radar", "robot {id}"),
        Service::RadioTallies => ("radar", "orchestrator"),
        Service::Radio(_) => ("robot {id}", "radar"),
        Service::Inbox(_) => ("radar", "robot {id}"),
    }
}

fn event_ids(service: Service, robots: u32) -> Vec<EventIdMeaning> {
    let id = |id: usize, meaning| EventIdMeaning {
        id: EventIdValue::Id(id),
        meaning,
    };
    let words = |words: String, meaning| EventIdMeaning {
        id: EventIdValue::Words(words),
        meaning,
    };
    let robot_ids = format!("1..={robots}");
    match service {
        Service::FrameReady => vec![words(
            "any".into(),
            "a frame is out: receive from swarm/world/frame",
        )],
        Service::CommandsReady => vec![words(
            "any".into(),
            "the tick's gathered commands are out: receive from swarm/radar/commands",
        )],
        Service::DetectionsReady(_) => vec![words(
            "any".into(),
            "detections (or a stop) are out: receive from swarm/robot/{id}/detections",
        )],
        Service::CommandReady => vec![
            words(
                robot_ids,
                "that robot's command is in: receive from swarm/robot/{id}/command",
            ),
            id(
                deaths_event_id(robots),
                "the orchestrator: a robot's process died, receive from swarm/run/deaths",
            ),
        ],
        Service::Ready => vec![
            words(
                robot_ids,
                "that robot's ports exist (it opened its config subscriber)",
            ),
            id(world_ready_id(robots), "the world's ports exist"),
            id(radar_ready_id(robots), "the radar's ports exist"),
        ],
        Service::Control => vec![
            id(
                control::START,
                "start the run whose config was just published",
            ),
            id(control::SHUTDOWN, "shut down"),
            id(
                control::STEER,
                "a steering request waits, receive from swarm/run/steer",
            ),
        ],
        Service::Frame
        | Service::Commands
        | Service::Config
        | Service::Failures
        | Service::Deaths
        | Service::Steer
        | Service::Steered
        | Service::AgentValues
        | Service::Command(_)
        | Service::Detections(_)
        | Service::RadioTallies
        | Service::Radio(_)
        | Service::Inbox(_) => Vec::new(),
    }
}

/// A service of a run of `robots` robots, described.
pub fn service(service: Service, robots: u32) -> ServiceDescription {
    let name = service.name_template().to_string();
    let per_robot = service.robot().is_some();
    let (written_by, read_by) = ends(service);
    match (service.spec(robots), service.carries()) {
        (Spec::PubSub(spec), Some(carries)) => ServiceDescription::PubSub(PubSubDescription {
            name,
            pattern: "publish_subscribe",
            payload: carries.payload,
            slice: carries.slice,
            user_header: carries.user_header,
            max_slice_len: spec.max_slice_len,
            publishers: spec.publishers,
            subscribers: spec.subscribers,
            nodes: spec.nodes,
            history: HISTORY,
            subscriber_max_buffer: spec.max_buffer,
            subscriber_buffer: spec.buffer,
            safe_overflow: spec.safe_overflow,
            per_robot,
            written_by,
            read_by,
        }),
        (Spec::Event(spec), None) => ServiceDescription::Event(EventDescription {
            name,
            pattern: "event",
            notifiers: spec.notifiers,
            listeners: spec.listeners,
            nodes: spec.nodes,
            event_id_max: spec.max_event_id,
            per_robot,
            written_by,
            read_by,
            event_ids: event_ids(service, robots),
        }),
        _ => unreachable!(
            "{} has a payload exactly when it is publish-subscribe",
            name
        ),
    }
}

/// Every service of a run of `robots` robots, each per-robot one once (as
/// robot 1's, with `{id}` in its name), the radio's last (a run has them
/// only with `[radio]`).
pub fn services(robots: u32) -> Vec<ServiceDescription> {
    Service::all(robots.max(1))
        .chain(Service::radio(robots.max(1)))
        .filter(|s| s.robot().is_none_or(|id| id == 1))
        .map(|s| service(s, robots))
        .collect()
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct Events {
    pub control: ControlEvents,
    pub ready: ReadyEvents,
    pub command_ready: CommandReadyEvents,
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct ControlEvents {
    pub start: usize,
    pub shutdown: usize,
    pub steer: usize,
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct ReadyEvents {
    pub robot: &'static str,
    pub world: usize,
    pub radar: usize,
}

#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct CommandReadyEvents {
    pub robot: &'static str,
    pub deaths: usize,
}

/// Names and the `u32` codes that stand for them on the wire, serialized
/// as one JSON object in this order.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Codes(pub Vec<(&'static str, u32)>);

impl Codes {
    pub fn code(&self, name: &str) -> Option<u32> {
        self.0.iter().find(|(n, _)| *n == name).map(|(_, c)| *c)
    }
}

impl Serialize for Codes {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        let mut map = serializer.serialize_map(Some(self.0.len()))?;
        for (name, code) in &self.0 {
            map.serialize_entry(name, code)?;
        }
        map.end()
    }
}

/// The iceoryx2 configuration of every run's domain
/// ([`Domain::iceoryx_config`]); the prefix and root path are the
/// process's `--domain` and `--root`.
#[derive(Debug, Clone, PartialEq, Eq, serde::Serialize)]
pub struct DomainDescription {
    pub prefix_stem: &'static str,
    pub node_cleanup_dead_nodes_on_creation: bool,
    pub node_cleanup_dead_nodes_on_destruction: bool,
    pub service_cleanup_dead_nodes_on_open: bool,
    pub signal_handling: &'static str,
    pub root_path: &'static str,
    pub prefix: &'static str,
}

fn domain() -> DomainDescription {
    // Any valid domain: the settings are the same for every one.
    let config = Domain::new(format!("{PREFIX_STEM}describe_"), "/describe")
        .expect("a valid domain")
        .iceoryx_config();
    DomainDescription {
        prefix_stem: PREFIX_STEM,
        node_cleanup_dead_nodes_on_creation: config.global.node.cleanup_dead_nodes_on_creation,
        node_cleanup_dead_nodes_on_destruction: config
            .global
            .node
            .cleanup_dead_nodes_on_destruction,
        service_cleanup_dead_nodes_on_open: config.global.service.cleanup_dead_nodes_on_open,
        signal_handling: match SIGNAL_HANDLING {
            SignalHandlingMode::Disabled => "disabled",
            SignalHandlingMode::HandleTerminationRequests => "handle_termination_requests",
        },
        root_path: "the --root argument, with a trailing '/'",
        prefix: "the --domain argument",
    }
}

/// The protocol of a run of `robots` robots (at least 1).
pub fn describe(robots: u32) -> Description {
    Description {
        protocol_version: PROTOCOL_VERSION,
        version_attribute: VersionAttribute {
            key: VERSION_ATTRIBUTE,
            value: PROTOCOL_VERSION.to_string(),
        },
        robots,
        types: types(),
        services: services(robots),
        events: Events {
            control: ControlEvents {
                start: control::START,
                shutdown: control::SHUTDOWN,
                steer: control::STEER,
            },
            ready: ReadyEvents {
                robot: "its id (1..=N)",
                world: world_ready_id(robots),
                radar: radar_ready_id(robots),
            },
            command_ready: CommandReadyEvents {
                robot: "its id",
                deaths: deaths_event_id(robots),
            },
        },
        sense_control: Codes(
            SenseControl::ALL
                .iter()
                .map(|c| (c.as_str(), c.code()))
                .collect(),
        ),
        command_status: Codes(
            CommandStatus::ALL
                .iter()
                .map(|s| (s.as_str(), s.code()))
                .collect(),
        ),
        controller_codes: Codes(
            ControllerKind::ALL
                .iter()
                .map(|k| (k.as_str(), k.code()))
                .collect(),
        ),
        clock_mode_codes: Codes(
            ClockMode::ALL
                .iter()
                .map(|m| (m.as_str(), m.code()))
                .collect(),
        ),
        late_policy_codes: Codes(
            LatePolicy::ALL
                .iter()
                .map(|p| (p.as_str(), p.code()))
                .collect(),
        ),
        death_cause_codes: Codes(
            DeathCause::ALL
                .iter()
                .map(|c| (c.as_str(), c.code()))
                .collect(),
        ),
        agent_values: AgentValueBounds {
            max_values_per_tick: MAX_VALUES_PER_TICK,
            max_names_per_robot: MAX_NAMES_PER_ROBOT,
            max_name_bytes: MAX_NAME_BYTES,
        },
        radio: RadioBounds {
            environment: RADIO_VARIABLE,
            default_max_bytes: swarm_model::radio::DEFAULT_MAX_BYTES,
            largest_max_bytes: swarm_model::radio::MAX_MAX_BYTES,
            record_align: 8,
            inbox_records: "N - 1",
        },
        domain: domain(),
        agent_arguments: AGENT_ARGUMENTS.to_vec(),
        endianness: if cfg!(target_endian = "little") {
            "little"
        } else {
            "big"
        },
    }
}

impl Description {
    pub fn type_layout(&self, name: &str) -> Option<&TypeLayout> {
        self.types.iter().find(|t| t.name == name)
    }

    pub fn service(&self, name: &str) -> Option<&ServiceDescription> {
        self.services.iter().find(|s| s.name() == name)
    }

    /// A few lines for people: the types with their sizes, the services.
    pub fn text(&self) -> String {
        use std::fmt::Write;
        let mut out = String::new();
        let _ = writeln!(
            out,
            "swarm protocol {} (attribute {} = {:?}), N = {}, {}-endian, #[repr(C)]",
            self.protocol_version,
            self.version_attribute.key,
            self.version_attribute.value,
            self.robots,
            self.endianness
        );
        let _ = writeln!(out, "\ntypes (size, align in bytes):");
        for t in &self.types {
            let _ = writeln!(out, "  {:<24} {:>4} {:>2}", t.name, t.size, t.align);
        }
        let _ = writeln!(out, "\nservices ({{id}}: each robot's id, 1..=N):");
        for s in &self.services {
            let _ = match s {
                ServiceDescription::PubSub(p) => writeln!(
                    out,
                    "  {:<34} pub-sub {}{}{} + {}: {} -> {}",
                    p.name,
                    if p.slice { "[" } else { "" },
                    p.payload,
                    if p.slice { "]" } else { "" },
                    p.user_header,
                    p.written_by,
                    p.read_by
                ),
                ServiceDescription::Event(e) => writeln!(
                    out,
                    "  {:<34} event   ids up to {}: {} -> {}",
                    e.name, e.event_id_max, e.written_by, e.read_by
                ),
            };
        }
        let _ = writeln!(
            out,
            "\nevery fact, as JSON: swarm protocol --json; explained in PROTOCOL.md"
        );
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_field_is_accounted_for_by_size_and_padding() {
        // A primitive (the radio's bytes) has no fields to account for.
        for t in types().into_iter().filter(|t| t.name != "u8") {
            let mut end = 0usize;
            for f in &t.fields {
                // Each field lies where C puts it: at the first offset after
                // the one before that its alignment allows.
                assert_eq!(
                    f.offset,
                    end.next_multiple_of(f.align),
                    "{}.{}",
                    t.name,
                    f.name
                );
                end = f.offset + f.size;
            }
            assert_eq!(t.size, end.next_multiple_of(t.align), "{}", t.name);
            assert_eq!(
                t.fields.iter().map(|f| f.size).sum::<usize>() + t.padding(),
                t.size
            );
            // The protocol's types spell their padding out (`_reserved`).
            assert_eq!(t.padding(), 0, "{} has implicit padding", t.name);
        }
    }

    /// The inbox's records are aligned to this.
    fn d_align() -> usize {
        describe(2).radio.record_align
    }

    #[test]
    fn types_are_named_as_iceoryx2_names_them() {
        let types = types();
        let names: Vec<&str> = types.iter().map(|t| t.name).collect();
        assert_eq!(
            names,
            [
                "swarm::Command",
                "swarm::DetectionHeader",
                "swarm::Detection",
                "swarm::RunConfig",
                "swarm::RobotSetup",
                "swarm::DelaySpec",
                "swarm::FailureSpec",
                "swarm::RunTag",
                "swarm::DeathNotice",
                "swarm::TickHeader",
                "swarm::ForwardedCommand",
                "swarm::FrameHeader",
                "swarm::Steer",
                "swarm::Steered",
                "swarm::BodyState",
                "swarm::RadioHeader",
                "swarm::InboxHeader",
                "swarm::MessageHeader",
                "swarm::RadioTallyHeader",
                "swarm::RadioTally",
                "swarm::AgentValuesHeader",
                "swarm::AgentValue",
                "u8",
                "()",
            ]
        );
        let command = &types[0];
        let fields: Vec<(&str, &str, usize)> = command
            .fields
            .iter()
            .map(|f| (f.name, f.type_name, f.offset))
            .collect();
        assert_eq!(
            fields,
            [
                ("run", "u64", 0),
                ("tick", "u64", 8),
                ("velocity_km_s", "[f64; 3]", 16),
                ("next_range_km", "f64", 40)
            ]
        );
        let setup = types
            .iter()
            .find(|t| t.name == "swarm::RobotSetup")
            .unwrap();
        assert_eq!(setup.fields[3].type_name, "swarm::DelaySpec");
        let unit = types.last().unwrap();
        assert_eq!((unit.size, unit.align, unit.fields.len()), (0, 1, 0));
        let message = types
            .iter()
            .find(|t| t.name == "swarm::MessageHeader")
            .unwrap();
        assert_eq!(message.size, crate::inbox::HEADER_BYTES);
        assert_eq!(message.size % d_align(), 0);
        // Every type a service carries is described.
        for s in services(3) {
            if let ServiceDescription::PubSub(p) = s {
                assert!(names.contains(&p.payload), "{}", p.payload);
                assert!(names.contains(&p.user_header), "{}", p.user_header);
            }
        }
    }

    #[test]
    fn every_service_appears_once_per_robot_service_with_its_id_as_a_placeholder() {
        let described = services(5);
        let mut expected: Vec<String> = Service::all(5)
            .chain(Service::radio(5))
            .map(|s| s.name_template().to_string())
            .collect();
        expected.sort();
        expected.dedup();
        let mut names: Vec<String> = described.iter().map(|s| s.name().to_string()).collect();
        names.sort();
        assert_eq!(names, expected);
        assert_eq!(described.len(), 19);
        for s in &described {
            let (per_robot, written_by, read_by) = match s {
                ServiceDescription::PubSub(p) => (p.per_robot, p.written_by, p.read_by),
                ServiceDescription::Event(e) => (e.per_robot, e.written_by, e.read_by),
            };
            assert_eq!(per_robot, s.name().contains("{id}"), "{}", s.name());
            assert_eq!(
                per_robot,
                written_by.contains("{id}") || read_by.contains("{id}"),
                "{}",
                s.name()
            );
        }
        // Sizes follow N.
        let ServiceDescription::PubSub(config) = service(Service::Config, 7) else {
            panic!("config is publish-subscribe");
        };
        assert_eq!((config.subscribers, config.max_slice_len), (9, 7));
    }

    #[test]
    fn event_ids_follow_n() {
        let d = describe(7);
        assert_eq!((d.events.ready.world, d.events.ready.radar), (8, 9));
        assert_eq!(d.events.command_ready.deaths, 8);
        assert_eq!((d.events.control.start, d.events.control.shutdown), (1, 2));
        let Some(ServiceDescription::Event(ready)) = d.service("swarm/run/ready") else {
            panic!("ready is an event service");
        };
        assert_eq!(ready.event_id_max, 9);
        assert_eq!(ready.event_ids[0].id, EventIdValue::Words("1..=7".into()));
    }

    /// The description, against what iceoryx2 itself holds for every
    /// service of a run created from the specs: nothing described is
    /// typed twice.
    #[test]
    fn the_description_is_what_iceoryx2_holds_for_a_created_run() {
        use crate::Services;
        use iceoryx2::prelude::{CallbackProgression, SemanticString, ipc};
        use iceoryx2::service::Service as _;
        use iceoryx2::service::attribute::AttributeKey;
        use iceoryx2::service::static_config::message_type_details::{TypeDetail, TypeVariant};

        let robots = 3;
        let d = describe(robots);
        let domain = Domain::unique(None, Some("pdescribe")).unwrap();
        let _lock = domain.create_root().unwrap();
        {
            let config = domain.iceoryx_config();
            let creator = Services::new("describer", &config, robots).unwrap();
            let _all = creator.create_all().unwrap();
            let _radio = creator.create_radio().unwrap();
            let mut live = Vec::new();
            ipc::Service::list(&config, |details| {
                live.push(details.static_details);
                CallbackProgression::Continue
            })
            .unwrap();
            let every = || Service::all(robots).chain(Service::radio(robots));
            assert_eq!(live.len(), every().count());
            let key = AttributeKey::new(VERSION_ATTRIBUTE.as_bytes()).unwrap();
            let layout_is = |detail: &TypeDetail, name: &str| {
                let layout = d.type_layout(name).unwrap();
                assert_eq!(detail.type_name().to_string(), name);
                assert_eq!(
                    (detail.size(), detail.alignment()),
                    (layout.size, layout.align),
                    "{name}"
                );
            };
            for service in every() {
                let name = service.name();
                let held = live
                    .iter()
                    .find(|c| c.name().as_str() == name)
                    .unwrap_or_else(|| panic!("{name} was not created"));
                let version = held.attributes().key_value(&key, 0).unwrap();
                assert_eq!(version.to_string(), d.version_attribute.value, "{name}");
                match d.service(service.name_template()).unwrap() {
                    ServiceDescription::PubSub(p) => {
                        let ps = held.publish_subscribe();
                        assert_eq!(
                            (
                                ps.max_publishers(),
                                ps.max_subscribers(),
                                ps.max_nodes(),
                                ps.history_size(),
                                ps.subscriber_max_buffer_size(),
                                ps.has_safe_overflow()
                            ),
                            (
                                p.publishers,
                                p.subscribers,
                                p.nodes,
                                p.history,
                                p.subscriber_max_buffer,
                                p.safe_overflow
                            ),
                            "{name}"
                        );
                        let types = ps.message_type_details();
                        layout_is(&types.payload, p.payload);
                        layout_is(&types.user_header, p.user_header);
                        let variant = if p.slice {
                            TypeVariant::Dynamic
                        } else {
                            TypeVariant::FixedSize
                        };
                        assert_eq!(types.payload.variant(), variant, "{name}");
                    }
                    ServiceDescription::Event(e) => {
                        let ev = held.event();
                        assert_eq!(
                            (
                                ev.max_notifiers(),
                                ev.max_listeners(),
                                ev.max_nodes(),
                                ev.event_id_max_value()
                            ),
                            (e.notifiers, e.listeners, e.nodes, e.event_id_max),
                            "{name}"
                        );
                    }
                }
            }
        }
        domain.remove().unwrap();
    }

    #[test]
    fn codes_are_the_wire_codes() {
        let d = describe(3);
        assert_eq!(
            d.sense_control.code("stop"),
            Some(SenseControl::Stop as u32)
        );
        assert_eq!(
            d.command_status.code("timed_out"),
            Some(CommandStatus::TimedOut as u32)
        );
        assert_eq!(d.controller_codes.code("static"), Some(2));
        assert_eq!(d.clock_mode_codes.code("realtime"), Some(1));
        assert_eq!(d.late_policy_codes.code("hold"), Some(1));
        assert_eq!(d.death_cause_codes.code("timeout"), Some(5));
        assert!(!d.domain.node_cleanup_dead_nodes_on_creation);
        assert_eq!(d.domain.signal_handling, "disabled");
        assert_eq!(d.endianness, "little");
    }
}

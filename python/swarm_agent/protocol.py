"""The wire protocol, as ctypes structures: the same layouts, type names and
services as the Rust definitions in `protocol/src/` (PROTOCOL.md).

Every structure is `#[repr(C)]` on the Rust side: C field order, natural
alignment, little-endian. `tests/test_layout.py` checks each one against
`swarm protocol --json`, which prints the facts from the Rust binary itself.
"""

import ctypes

#: Bumped on the Rust side whenever a payload's layout or meaning changes.
PROTOCOL_VERSION = 7
#: Every service carries the version under this attribute; openers require it.
VERSION_ATTRIBUTE = "swarm-protocol"

u8 = ctypes.c_uint8
u32 = ctypes.c_uint32
u64 = ctypes.c_uint64
f64 = ctypes.c_double
Vec3 = ctypes.c_double * 3


class _Payload(ctypes.Structure):
    """A payload whose iceoryx2 type name is its Rust `#[type_name]`."""

    _type_name = ""

    @classmethod
    def type_name(cls):
        # iceoryx2's Python bindings call this to name the type.
        return cls._type_name


class Command(_Payload):
    """robot -> radar: v_i(k) and S_i(k+1), for the run and tick it answers."""

    _type_name = "swarm::Command"
    _fields_ = [
        ("run", u64),
        ("tick", u64),
        ("velocity_km_s", Vec3),
        ("next_range_km", f64),
    ]


class DetectionHeader(_Payload):
    """Header of a robot's detections: the tick, the range sensed with, and
    whether to sense (0) or stop (1)."""

    _type_name = "swarm::DetectionHeader"
    _fields_ = [
        ("run", u64),
        ("tick", u64),
        ("range_km", f64),
        ("control", u32),
        ("_reserved", u32),
    ]


class Detection(_Payload):
    """One detected robot: its noisy position relative to the detector."""

    _type_name = "swarm::Detection"
    _fields_ = [("relative_km", Vec3)]


class DelaySpec(_Payload):
    _type_name = "swarm::DelaySpec"
    _fields_ = [
        ("fixed_ms", f64),
        ("mean_ms", f64),
        ("std_ms", f64),
        ("median_ms", f64),
        ("sigma", f64),
        ("spike_probability", f64),
        ("spike_ms", f64),
        ("from_tick", u64),
        ("distribution", u32),
        ("spend", u32),
    ]


class RunConfig(_Payload):
    """Header of the run-config sample: the next run's settings."""

    _type_name = "swarm::RunConfig"
    _fields_ = [
        ("run", u64),
        ("seed", u64),
        ("robots", u32),
        ("anchor", u32),
        ("dt_s", f64),
        ("max_time_s", f64),
        ("rendezvous_km", f64),
        ("workspace_km", f64),
        ("max_speed_km_s", f64),
        ("process_noise_km", f64),
        ("initial_range_km", f64),
        ("max_range_km", f64),
        ("radar_noise_km", f64),
        ("range_step_km", f64),
        ("controller", u32),
        ("n_min", u32),
        ("lambda_steps", u32),
        ("clamp_to_target", u32),
        ("robot_timeout_ms", u32),
        ("clock_mode", u32),
        ("late_policy", u32),
        # 1: planar mode (MODEL.md): every robot keeps its z.
        ("planar", u32),
        ("time_scale", f64),
    ]


class RobotSetup(_Payload):
    """One robot's setup; the run-config payload has one per robot (id - 1)."""

    _type_name = "swarm::RobotSetup"
    _fields_ = [
        ("position_km", Vec3),
        ("id", u32),
        ("placed", u32),
        ("delay", DelaySpec),
        # The value the run's task gives it at start (the consensus's
        # initial value; 0 for a task that gives none).
        ("task_value", f64),
    ]


class FailureSpec(_Payload):
    _type_name = "swarm::FailureSpec"
    _fields_ = [
        ("tick", u64),
        ("kind", u32),
        ("target", u32),
        ("count", u32),
        ("fallback_random", u32),
        ("repeat", u32),
        ("center", u32),
        ("until_tick", u64),
        ("center_km", Vec3),
        ("radius_km", f64),
    ]


class Steer(_Payload):
    """orchestrator -> world (an agent never opens it; mirrored for completeness)."""

    _type_name = "swarm::Steer"
    _fields_ = [
        ("run", u64),
        ("seq", u64),
        ("action", u32),
        ("count", u32),
        ("rate_hz", f64),
        ("kind", u32),
        ("target", u32),
        ("center", u32),
        ("_reserved", u32),
        ("jam_seq", u64),
        ("center_km", Vec3),
        ("radius_km", f64),
    ]


class Steered(_Payload):
    """world -> orchestrator (an agent never opens it; mirrored for completeness)."""

    _type_name = "swarm::Steered"
    _fields_ = [
        ("run", u64),
        ("seq", u64),
        ("tick", u64),
        ("at_ns", u64),
        ("outcome", u32),
        ("destroyed", u32),
        ("first_destroyed", u32),
        ("_reserved", u32),
        ("center_km", Vec3),
    ]


class RunTag(_Payload):
    _type_name = "swarm::RunTag"
    _fields_ = [("run", u64)]


class DeathNotice(_Payload):
    _type_name = "swarm::DeathNotice"
    _fields_ = [("run", u64), ("robot", u32), ("cause", u32)]


class TickHeader(_Payload):
    _type_name = "swarm::TickHeader"
    _fields_ = [("run", u64), ("tick", u64), ("lost_wakeups", u32), ("_reserved", u32)]


class ForwardedCommand(_Payload):
    _type_name = "swarm::ForwardedCommand"
    _fields_ = [
        ("velocity_km_s", Vec3),
        ("next_range_km", f64),
        ("status", u32),
        ("wrong_tick", u32),
        ("extra", u32),
        ("late", u32),
        ("latency_us", u32),
        ("late_latency_us", u32),
    ]


class FrameHeader(_Payload):
    _type_name = "swarm::FrameHeader"
    _fields_ = [
        ("run", u64),
        ("tick", u64),
        ("published_ns", u64),
        ("scheduled_ns", u64),
        ("commands_due_ns", u64),
        ("status", u32),
        ("robots", u32),
        ("no_cut_vertex", u32),
        ("overrun", u32),
        ("lost_wakeups", u32),
        ("realtime_priority", u32),
    ]


class BodyState(_Payload):
    _type_name = "swarm::BodyState"
    _fields_ = [
        ("position_km", Vec3),
        ("range_km", f64),
        ("alive", u32),
        ("nonfinite_commands", u32),
        ("overspeed_commands", u32),
        ("invalid_range_commands", u32),
        ("wrong_tick_commands", u32),
        ("flood_commands", u32),
        ("death_cause", u32),
        ("missed_ticks", u32),
        ("late_commands", u32),
        ("latency_us", u32),
        ("late_latency_us", u32),
        ("jammed", u32),
        ("velocity_km_s", Vec3),
    ]


#: The most values one sample carries; more in a tick are counted, not sent.
MAX_VALUES_PER_TICK = 16
#: The most names a robot may use in a run (the orchestrator drops the rest).
MAX_NAMES_PER_ROBOT = 16
#: The longest name, in bytes of UTF-8.
MAX_NAME_BYTES = 32


class AgentValuesHeader(_Payload):
    """robot -> orchestrator: the run, tick and robot of a tick's own values,
    and how many were logged beyond the MAX_VALUES_PER_TICK a sample holds."""

    _type_name = "swarm::AgentValuesHeader"
    _fields_ = [("run", u64), ("tick", u64), ("robot", u32), ("unsent", u32)]


class AgentValue(_Payload):
    """One named value: `name_len` bytes of UTF-8 in `name` (the first
    MAX_NAME_BYTES when longer, which the orchestrator drops)."""

    _type_name = "swarm::AgentValue"
    _fields_ = [
        ("value", f64),
        ("name_len", u32),
        ("_reserved", u32),
        ("name", u8 * MAX_NAME_BYTES),
    ]


# The radio (`[radio]` only, MODEL.md "The radio"): robot i publishes its
# message of a tick on `radio_service(i)` (a slice of u8, RadioHeader) just
# before the tick's command; the radar, the medium, publishes the messages
# robot i hears at a tick on `inbox_service(i)` (a slice of u8,
# InboxHeader) just before that tick's detections.

#: The environment variable the run's `[radio]` comes in, as one JSON
#: object; unset: the run has no radio and no radio service exists.
RADIO_VARIABLE = "SWARM_RADIO"
#: `radio.max_bytes` when `[radio]` does not set it.
DEFAULT_MAX_BYTES = 128
#: The largest `radio.max_bytes` a scenario may set (the radio service's
#: max slice length).
LARGEST_MAX_BYTES = 1024
#: Every record of an inbox starts at a multiple of this many bytes.
RECORD_ALIGN = 8
#: An inbox sample has room for a record from each of the N - 1 others.
INBOX_RECORDS = "N - 1"


def inbox_bytes(robots, max_bytes):
    """The bytes of an inbox sample of a run of `robots` robots whose
    messages hold at most `max_bytes` (the radar's publisher's size)."""
    return max(robots - 1, 1) * record_bytes(max_bytes)


class RadioHeader(_Payload):
    """robot -> radar: header of a robot's radio message; the payload is
    the message's bytes (at most `radio.max_bytes`). It names no sender:
    the medium stamps the sender with the service's robot."""

    _type_name = "swarm::RadioHeader"
    # tick: the tick it is sent at, the tick of the command it goes with.
    _fields_ = [("run", u64), ("tick", u64)]


class InboxHeader(_Payload):
    """radar -> robot: header of a robot's inbox of tick `tick`; the
    payload is `messages` records, each a MessageHeader then its `len`
    bytes of payload, zero-padded to a multiple of RECORD_ALIGN bytes."""

    _type_name = "swarm::InboxHeader"
    _fields_ = [
        ("run", u64),
        ("tick", u64),
        ("messages", u32),
        ("_reserved", u32),
    ]


class MessageHeader(_Payload):
    """One message heard, as a record of an inbox: the sender's id (stamped
    by the medium), the payload's length, the tick it was sent at, and
    where the sender seemed to be relative to the receiver (km, noisy)."""

    _type_name = "swarm::MessageHeader"
    _fields_ = [
        ("sender", u32),
        ("len", u32),
        ("sent_tick", u64),
        ("relative_km", Vec3),
    ]


class RadioTallyHeader(_Payload):
    """radar -> orchestrator (an agent never opens it; mirrored for completeness)."""

    _type_name = "swarm::RadioTallyHeader"
    _fields_ = [("run", u64), ("tick", u64)]


class RadioTally(_Payload):
    """One robot's radio at one tick (an agent never opens it; mirrored for
    completeness): messages sent, heard, lost, refused and late."""

    _type_name = "swarm::RadioTally"
    _fields_ = [
        ("sent", u32),
        ("heard", u32),
        ("lost", u32),
        ("refused", u32),
        ("late", u32),
        ("_reserved", u32),
    ]


#: A MessageHeader's bytes in an inbox record.
MESSAGE_HEADER_BYTES = ctypes.sizeof(MessageHeader)


def record_bytes(length):
    """Bytes an inbox record of `length` bytes of payload takes: the header,
    then the payload padded to a multiple of RECORD_ALIGN."""
    return MESSAGE_HEADER_BYTES + -(-length // RECORD_ALIGN) * RECORD_ALIGN


def push_record(out, sender, sent_tick, relative_km, payload):
    """Appends one inbox record to the bytearray `out` (as the radar writes
    them; for tests and other bindings)."""
    payload = bytes(payload)
    header = MessageHeader(sender=sender, len=len(payload), sent_tick=sent_tick, relative_km=Vec3(*relative_km))
    out += bytes(header)
    out += payload
    out += bytes(record_bytes(len(payload)) - MESSAGE_HEADER_BYTES - len(payload))


def records(data):
    """The records of an inbox's bytes, in order, as (MessageHeader, payload
    bytes) pairs; a record cut short ends the reading (as the Rust
    `inbox::records`)."""
    data = bytes(data)
    out = []
    at = 0
    end = len(data)
    while at + MESSAGE_HEADER_BYTES <= end:
        header = MessageHeader.from_buffer_copy(data, at)
        start = at + MESSAGE_HEADER_BYTES
        stop = start + header.len
        if stop > end:
            break
        out.append((header, data[start:stop]))
        at += record_bytes(header.len)
    return out


#: Every payload and header of the protocol.
PAYLOADS = [
    Command,
    DetectionHeader,
    Detection,
    RunConfig,
    RobotSetup,
    DelaySpec,
    FailureSpec,
    RunTag,
    DeathNotice,
    TickHeader,
    ForwardedCommand,
    FrameHeader,
    Steer,
    Steered,
    BodyState,
    AgentValuesHeader,
    AgentValue,
    RadioHeader,
    InboxHeader,
    MessageHeader,
    RadioTallyHeader,
    RadioTally,
]

#: `DetectionHeader.control`.
SENSE = 0
STOP = 1

#: `RunConfig.controller`.
CONTROLLER_P = 0
CONTROLLER_R = 1
CONTROLLER_STATIC = 2

#: `RunConfig.clock_mode`.
LOCKSTEP = 0
REALTIME = 1


def command_service(robot_id):
    """robot i -> radar: its command (payload Command, user header ())."""
    return f"swarm/robot/{robot_id}/command"


def detections_service(robot_id):
    """radar -> robot i: its detections (slice of Detection, DetectionHeader)."""
    return f"swarm/robot/{robot_id}/detections"


def detections_ready_service(robot_id):
    """radar -> robot i: the event that detections are out."""
    return f"swarm/robot/{robot_id}/detections-ready"


#: Every robot -> radar: "my command is in", event id = the robot's id.
COMMAND_READY_SERVICE = "swarm/robots/command-ready"
#: Every process -> orchestrator: "I am ready", event id = the robot's id.
READY_SERVICE = "swarm/run/ready"
#: Orchestrator -> everyone: the next run's settings (slice of RobotSetup, RunConfig).
CONFIG_SERVICE = "swarm/run/config"
#: Every robot that logs -> orchestrator: a tick's own values (slice of
#: AgentValue, AgentValuesHeader), just before the tick's command.
AGENT_VALUES_SERVICE = "swarm/agents/values"

#: radar -> orchestrator: what the radio did at a tick (`[radio]` only; an
#: agent never opens it).
RADIO_TALLIES_SERVICE = "swarm/radar/radio"


def radio_service(robot_id):
    """robot i -> radar: its radio message of a tick (slice of u8,
    RadioHeader; `[radio]` only)."""
    return f"swarm/robot/{robot_id}/radio"


def inbox_service(robot_id):
    """radar -> robot i: the messages it heard at a tick (slice of u8,
    InboxHeader; `[radio]` only)."""
    return f"swarm/robot/{robot_id}/inbox"

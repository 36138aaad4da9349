"""A robot agent's side of a run: connect to the run's services, then
serve ticks until the radar says stop. `run_agent(decide)` is all most
controllers need; `Connection` is the same thing in parts."""

import ctypes
import gc
import os
import re
import sys
import time

import iceoryx2 as iox2

from . import protocol
from .domain import AgentArgumentError, parse_args
from .phases import Phases
from .values import AgentLog
from .protocol import (
    AgentValue,
    AgentValuesHeader,
    Command,
    Detection,
    DetectionHeader,
    InboxHeader,
    RadioHeader,
    RobotSetup,
    RunConfig,
)

#: The shortest wait for detections before looking anyway (a wake-up can be
#: lost when many notifications arrive at once).
POLL_S = 0.05


class ConnectError(Exception):
    """The run's services refused this agent, or are not there."""


class RadioSendError(ValueError):
    """`context.send` refused a message: the run has no radio, the message
    is over `radio.max_bytes`, or this tick's message is already sent."""


class Message:
    """One radio message heard: `sender` (its id, stamped by the medium,
    never by the sender), `payload` (bytes), `tick` (the tick it was sent
    at) and `position` ((x, y, z) in km: where its sender seemed to be at
    this tick relative to this robot, noisy like a detection, which ties a
    message to a detection)."""

    __slots__ = ("sender", "payload", "tick", "position")

    def __init__(self, sender, payload, tick, position):
        self.sender = sender
        self.payload = payload
        self.tick = tick
        self.position = position

    def __repr__(self):
        return (
            f"Message(sender={self.sender!r}, payload={self.payload!r}, tick={self.tick!r}, "
            f"position={self.position!r})"
        )

    def __eq__(self, other):
        if not isinstance(other, Message):
            return NotImplemented
        return (self.sender, self.payload, self.tick, self.position) == (
            other.sender,
            other.payload,
            other.tick,
            other.position,
        )

    __hash__ = None


def parse_inbox(data):
    """The messages of an inbox sample's bytes (records of a MessageHeader
    and its payload, each padded to 8 bytes), in order; a record cut short
    ends the reading, as in Rust's `inbox::records`."""
    return [
        Message(h.sender, payload, h.sent_tick, (h.relative_km[0], h.relative_km[1], h.relative_km[2]))
        for h, payload in protocol.records(data)
    ]


class Context:
    """What a controller may know besides its detections and its range:
    `id`, `tick`, `config` (the run's settings, a copy of the RunConfig
    header, with `.params`, the [[agent]]'s parameters: a dict, and
    `.task`, the run's task: a dict with `kind` and its `[task]` keys),
    `setup` (this robot's start, its injected delay, `task_value`), and in
    a run with `[radio]` its radio: `inbox` (the Messages heard this tick,
    in the order (tick sent, sender); empty without a radio), `send(payload)`
    and `radio_max_bytes`. A plain class, not a dataclass: importing
    dataclasses (and inspect with it) was a fifth of a Python agent's
    start-up CPU (BENCHMARKS.md "Python agents")."""

    __slots__ = ("id", "tick", "config", "setup", "inbox", "_log", "_radio_max_bytes", "_outgoing")

    def __init__(self, id, tick, config, setup, inbox=None, radio_max_bytes=None):
        self.id = id
        self.tick = tick
        self.config = config
        self.setup = setup
        #: The messages heard this tick (a list of Message).
        self.inbox = [] if inbox is None else inbox
        #: `[radio] max_bytes`, None in a run without a radio.
        self._radio_max_bytes = radio_max_bytes
        #: What `log` collects this tick.
        self._log = AgentLog()
        #: The message `send` gave this tick (bytes), or None.
        self._outgoing = None

    def __repr__(self):
        return (
            f"Context(id={self.id!r}, tick={self.tick!r}, config={self.config!r}, setup={self.setup!r}, "
            f"inbox={self.inbox!r})"
        )

    @property
    def radio_max_bytes(self):
        """`[radio] max_bytes` (an int), or None in a run without a radio."""
        return self._radio_max_bytes

    def send(self, payload):
        """Broadcasts `payload` (bytes, bytearray, memoryview or any other
        bytes-like object) over the run's radio with this tick's command:
        every live robot in range hears it at the next tick (MODEL.md "The
        radio"), if the loss draws let it through. One message a tick, of
        at most `radio_max_bytes` bytes. Raises TypeError for a payload that
        is not bytes-like and RadioSendError (a ValueError) in a run without
        `[radio]`, for a message over the limit, or for a second message in
        the same tick. Only `decide` sends: a message given in `on_run`
        goes with no command, and is dropped, as in a Rust agent."""
        try:
            data = bytes(memoryview(payload))
        except TypeError:
            raise TypeError(
                f"context.send: a message is bytes-like (bytes, bytearray, memoryview), not {type(payload).__name__}"
            ) from None
        limit = self._radio_max_bytes
        if limit is None:
            raise RadioSendError("context.send: this run has no radio: the scenario has no [radio]")
        if len(data) > limit:
            raise RadioSendError(
                f"context.send: a message of {len(data)} bytes is over the run's radio.max_bytes = {limit}"
            )
        if self._outgoing is not None:
            raise RadioSendError("context.send: one message a tick: this tick's is already sent")
        self._outgoing = data

    @property
    def is_anchor(self):
        return self.id == self.config.anchor

    def log(self, name, value):
        """Logs a value of this tick under `name` (a str; a value is any
        number): it goes to the run's agent_values.csv, the recording's
        /agents/ID/values and, when kept, a campaign's agent-values/.
        Logging a name again in the same tick replaces its value. The
        orchestrator keeps finite values under names of 1 to 32 bytes of
        UTF-8, up to 16 names a robot per run, and counts what it drops in
        the summary (`dropped_agent_values`)."""
        self._log.log(name, value)

    @property
    def params(self):
        """The [[agent]]'s `params` (a dict: name -> int, float, str or
        bool), the same for every run of the process."""
        return self.config.params

    @property
    def task(self):
        """The run's task (a dict: `kind`, "rendezvous", "flocking",
        "dispersion" or "consensus", and every `[task]` key of it, resolved), from
        SWARM_TASK; the same for every run of the process."""
        return self.config.task


class AgentParamsError(Exception):
    """SWARM_PARAMS is not the JSON object of an [[agent]]'s parameters."""


def read_params(environ=None):
    """The [[agent]]'s `params`, from the SWARM_PARAMS JSON object the
    orchestrator gives its program (PROTOCOL.md): {} when it is unset. A
    number with a fraction or an exponent is a float, one without an int."""
    environ = os.environ if environ is None else environ
    text = environ.get("SWARM_PARAMS")
    if text is None or text == "{}":
        return {}
    # Only here: most agents have no params, and each import is start-up.
    import json

    try:
        params = json.loads(text)
    except ValueError as e:
        raise AgentParamsError(f"SWARM_PARAMS is not JSON: {e}") from None
    if not isinstance(params, dict):
        raise AgentParamsError(f"SWARM_PARAMS is not a JSON object: {text!r}")
    for name, value in params.items():
        if not isinstance(value, (bool, int, float, str)):
            raise AgentParamsError(
                f"SWARM_PARAMS: parameter {name!r} is {type(value).__name__}, not a number, a string or a boolean"
            )
    return params


#: SWARM_TASK when the run is the paper's rendezvous.
_RENDEZVOUS = '{"kind":"rendezvous"}'


def read_task(environ=None):
    """The run's task, from the SWARM_TASK JSON object the orchestrator
    gives every process (PROTOCOL.md): a dict with `kind` and the task's
    keys; {"kind": "rendezvous"} when it is unset."""
    environ = os.environ if environ is None else environ
    text = environ.get("SWARM_TASK")
    if text is None or text == _RENDEZVOUS:
        return {"kind": "rendezvous"}
    import json

    try:
        task = json.loads(text)
    except ValueError as e:
        raise AgentParamsError(f"SWARM_TASK is not JSON: {e}") from None
    if not isinstance(task, dict) or not isinstance(task.get("kind"), str):
        raise AgentParamsError(f"SWARM_TASK is not a task's JSON object with a kind: {text!r}")
    return task


def read_radio(environ=None):
    """The run's `[radio]`, from the SWARM_RADIO JSON object the orchestrator
    gives every process of a run with a radio (a dict; `max_bytes` is
    filled in with its default, 128, when the object has none), or None
    when it is unset: the run has no radio, and no radio service exists."""
    environ = os.environ if environ is None else environ
    text = environ.get(protocol.RADIO_VARIABLE)
    if text is None:
        return None
    import json

    name = protocol.RADIO_VARIABLE
    shown = text[:200]
    try:
        radio = json.loads(text)
    except ValueError as e:
        raise AgentParamsError(f"{name} is not [radio]'s JSON object ({e}): {shown}") from None
    if not isinstance(radio, dict):
        raise AgentParamsError(f"{name} is not [radio]'s JSON object (not an object): {shown}")
    max_bytes = radio.setdefault("max_bytes", protocol.DEFAULT_MAX_BYTES)
    if isinstance(max_bytes, bool) or not isinstance(max_bytes, int) or max_bytes < 0:
        raise AgentParamsError(
            f"{name} is not [radio]'s JSON object (max_bytes {max_bytes!r} is not a whole number of bytes): {shown}"
        )
    return radio


#: Connection(args)'s radio when none is given: SWARM_RADIO's.
_FROM_ENVIRONMENT = object()


def _verifier():
    key = iox2.AttributeKey.new(protocol.VERSION_ATTRIBUTE)
    value = iox2.AttributeValue.new(str(protocol.PROTOCOL_VERSION))
    return iox2.AttributeVerifier.new().require(key, value)


_DATA = re.compile(r'data: "([^"]*)"')


def _service_facts(config, name):
    """The attributes and payload/user header type details of the existing
    service `name`, read from its description (the 0.10 bindings expose no
    accessors for them): (version or None, {"payload": (name, size, align),
    "user_header": (...)})."""
    for details in iox2.Service.list(config, iox2.ServiceType.Ipc):
        text = str(details)
        names = _DATA.findall(text)
        if name not in names:
            continue
        version = None
        attribute = re.search(
            r'data: "' + re.escape(protocol.VERSION_ATTRIBUTE) + r'".*?value: FixedString \{ value: StaticString<\d+> \{ len: \d+, data: "([^"]*)"',
            text,
            re.S,
        )
        if attribute:
            version = attribute.group(1)
        types = {}
        for part in ("user_header", "payload"):
            m = re.search(
                part + r': TypeDetail \{\s*variant: (\w+),\s*type_name: [^"]*"([^"]*)" \},\s*size: (\d+),\s*alignment: (\d+)',
                text,
            )
            if m:
                types[part] = (m.group(2), int(m.group(3)), int(m.group(4)), m.group(1))
        return version, types
    return None, {}


def _type_facts(t):
    if t is None:
        return ("()", 0, 1)
    if hasattr(t, "type_name"):
        return (t.type_name(), ctypes.sizeof(t), ctypes.alignment(t))
    # A primitive (the radio's u8): named as iceoryx2's bindings name it.
    from iceoryx2.type_name import get_type_name

    return (get_type_name(t), ctypes.sizeof(t), ctypes.alignment(t))


def _copy_header(sample, header_type):
    """A copy of `sample`'s user header, which outlives the sample."""
    return header_type.from_buffer_copy(
        ctypes.string_at(sample.user_header_ptr, ctypes.sizeof(header_type))
    )


def quiet_iceoryx():
    """iceoryx2 logs only fatal errors in this process, as in every process
    of a run, unless IOX2_LOG_LEVEL says otherwise (the orchestrator gives
    each agent its own level: `swarm run --verbose` asks for debug). Its
    warnings, such as whole port structures dumped when a run stops during
    start-up, are not for the user."""
    iox2.set_log_level_from_env_or(iox2.LogLevel.Fatal)


class Connection:
    """One robot's ports in a run's domain, opened in the order the protocol
    asks (PROTOCOL.md "Start"): detections, their wake-up, the command and
    its notifier, the run config and, in a run with `[radio]`, its radio
    publisher and inbox subscriber; `ready()` then tells the orchestrator.
    `radio` is the run's `[radio]` (a dict as `read_radio` returns it, or
    None for none); by default SWARM_RADIO's."""

    def __init__(self, args, radio=_FROM_ENVIRONMENT):
        quiet_iceoryx()
        self.args = args
        self.id = args.id
        if radio is _FROM_ENVIRONMENT:
            radio = read_radio()
        #: The run's `[radio]` (a dict), or None.
        self.radio = radio
        #: `[radio] max_bytes`, or None without a radio.
        self.radio_max_bytes = None if radio is None else radio.get("max_bytes", protocol.DEFAULT_MAX_BYTES)
        self.outgoing = None
        self.inbox = None
        #: (run, tick, bytes) of an inbox that came before its tick.
        self._inbox_ahead = None
        self.config = args.iceoryx_config()
        try:
            self.node = (
                iox2.NodeBuilder.new()
                .name(iox2.NodeName.new(f"robot-{self.id}"))
                .config(self.config)
                .signal_handling_mode(iox2.SignalHandlingMode.Disabled)
                .create(iox2.ServiceType.Ipc)
            )
        except Exception as e:  # noqa: BLE001 - named in the message
            raise ConnectError(f"robot {self.id}: cannot create its iceoryx2 node: {e!r}") from e
        i = self.id
        self.detections = self._pubsub(
            protocol.detections_service(i), iox2.Slice[Detection], DetectionHeader
        ).subscriber_builder().create()
        self.wake = self._event(protocol.detections_ready_service(i)).listener_builder().create()
        self.command = (
            self._pubsub(protocol.command_service(i), Command, None)
            .publisher_builder()
            .max_loaned_samples(1)
            .create()
        )
        self.command_ready = self._event(protocol.COMMAND_READY_SERVICE).notifier_builder().create()
        # Opened at the first tick with values: a robot that never logs
        # opens nothing.
        self.values = None
        # It must exist before this robot says it is ready: the config is
        # published once, with no history.
        self.configs = self._pubsub(
            protocol.CONFIG_SERVICE, iox2.Slice[RobotSetup], RunConfig
        ).subscriber_builder().create()
        if radio is not None:
            # As the Rust agent's: a publisher of messages up to the largest
            # max_bytes a scenario may set (the medium refuses what is over
            # the run's), one loaned at a time; the inbox subscriber before
            # ready, since the radar publishes with no history.
            self.outgoing = (
                self._pubsub(protocol.radio_service(i), iox2.Slice[ctypes.c_uint8], RadioHeader)
                .publisher_builder()
                .initial_max_slice_len(protocol.LARGEST_MAX_BYTES)
                .allocation_strategy(iox2.AllocationStrategy.Static)
                .max_loaned_samples(1)
                .create()
            )
            self.inbox = self._pubsub(
                protocol.inbox_service(i), iox2.Slice[ctypes.c_uint8], InboxHeader
            ).subscriber_builder().create()
        self._own_event = iox2.EventId.new(i)

    def _refused(self, name, error, payload, header):
        kind = error.args[0] if getattr(error, "args", None) else repr(error)
        kind = str(kind)
        version, types = _service_facts(self.config, name)
        ours = protocol.PROTOCOL_VERSION
        if "IncompatibleAttributes" in kind:
            theirs = f"swarm-protocol = {version}" if version else "another (or no) swarm-protocol attribute"
            return ConnectError(
                f"robot {self.id}: the run refused this agent at {name!r}: protocol version mismatch: "
                f"this agent speaks swarm-protocol = {ours}, the run's services carry {theirs}; "
                "use the swarm_agent package of the same swarm version"
            )
        if "IncompatibleTypes" in kind:
            mismatches = []
            for part, t in (("payload", payload), ("user_header", header)):
                want = _type_facts(t)
                have = types.get(part)
                if have is None or have[:3] != want:
                    have_text = f"{have[0]!r} ({have[1]} bytes, align {have[2]})" if have else "unknown"
                    mismatches.append(
                        f"{part} type: this agent has {want[0]!r} ({want[1]} bytes, align {want[2]}), "
                        f"the run has {have_text}"
                    )
            detail = "; ".join(mismatches) or "the payload or user header type differs"
            return ConnectError(f"robot {self.id}: the run refused this agent at {name!r}: {detail}")
        if "DoesNotExist" in kind:
            return ConnectError(
                f"robot {self.id}: service {name!r} does not exist in domain {self.args.domain!r} "
                f"(root {self.args.root!r}): start the agent through `swarm run`, which passes the run's domain"
            )
        return ConnectError(f"robot {self.id}: cannot open service {name!r}: {kind}")

    def _pubsub(self, name, payload, header):
        builder = self.node.service_builder(iox2.ServiceName.new(name)).publish_subscribe(payload)
        if header is not None:
            builder = builder.user_header(header)
        try:
            return builder.open_with_attributes(_verifier())
        except iox2.PublishSubscribeOpenError as e:
            element = payload
            if hasattr(payload, "__args__"):
                element = payload.__args__[0]
            raise self._refused(name, e, element, header) from None

    def _event(self, name):
        try:
            return self.node.service_builder(iox2.ServiceName.new(name)).event().open_with_attributes(_verifier())
        except iox2.EventOpenError as e:
            raise self._refused(name, e, None, None) from None

    def ready(self):
        """Tells the orchestrator this robot is ready (event id = its id)."""
        notifier = self._event(protocol.READY_SERVICE).notifier_builder().create()
        notifier.notify_with_custom_event_id(self._own_event)
        notifier.delete()

    def wait(self, timeout_s):
        """Waits for the detections' wake-up, at most `timeout_s`."""
        self.wake.timed_wait(iox2.Duration.from_secs_f64(timeout_s))

    def newest_detections(self):
        """Drains this robot's detections: (header, [(x, y, z), ...]) of the
        newest sense sample, ("stop", None) when told to stop, or None."""
        newest = None
        while True:
            sample = self.detections.receive()
            if sample is None:
                return newest
            header = _copy_header(sample, DetectionHeader)
            if header.control == protocol.STOP:
                sample.delete()
                return ("stop", None)
            if header.control == protocol.SENSE:
                # Not `payload().len()`: in the 0.10 bindings it counts bytes
                # (iceoryx2 issue #1533). The header has the element count.
                count = sample.header.number_of_elements
                flat = (ctypes.c_double * (3 * count)).from_address(sample.payload_ptr)
                values = list(flat)
                newest = (header, [tuple(values[k : k + 3]) for k in range(0, 3 * count, 3)])
            sample.delete()

    def run_config(self, run):
        """The config of run `run` and this robot's setup in it, or None."""
        found = None
        while True:
            sample = self.configs.receive()
            if sample is None:
                return found
            config = _copy_header(sample, RunConfig)
            if config.run == run:
                count = sample.header.number_of_elements
                setup = RobotSetup()
                if self.id <= count:
                    setups = (RobotSetup * count).from_address(sample.payload_ptr)
                    setup = RobotSetup.from_buffer_copy(setups[self.id - 1])
                found = (config, setup)
            sample.delete()

    def inbox_messages(self, run, tick):
        """Drains this robot's inbox: the Messages of the newest sample of
        (run, tick) (older ones missed their tick), or [] (none, or a run
        without a radio)."""
        if self.inbox is None:
            return []
        newest = None
        # An inbox of a later tick (the radar ran ahead while this robot
        # read its detections) is kept for that tick, not thrown away.
        ahead = self._inbox_ahead
        if ahead is not None and (ahead[0], ahead[1]) == (run, tick):
            newest = ahead[2]
        if ahead is not None and (ahead[0] != run or ahead[1] <= tick):
            self._inbox_ahead = None
        while True:
            sample = self.inbox.receive()
            if sample is None:
                break
            header = _copy_header(sample, InboxHeader)
            if header.run == run and header.tick >= tick:
                # The element count is the byte count (a slice of u8).
                data = ctypes.string_at(sample.payload_ptr, sample.header.number_of_elements)
                if header.tick == tick:
                    newest = data
                else:
                    self._inbox_ahead = (run, header.tick, data)
            sample.delete()
        if newest is None:
            return []
        return parse_inbox(newest)

    def send_radio(self, run, tick, payload):
        """Publishes one radio message for (run, tick) as it is, unchecked
        (the medium refuses one over `radio.max_bytes` or beyond one a
        tick, and counts it); it must go before the tick's command, which
        the radar takes it with. For tests and other bindings: an agent
        sends with `context.send`, which checks it and sends it in order."""
        if self.outgoing is None:
            raise RadioSendError(f"robot {self.id}: this run has no radio: the scenario has no [radio]")
        data = bytes(memoryview(payload))
        sample = self.outgoing.loan_slice_uninit(len(data))
        header = RadioHeader(run=run, tick=tick)
        ctypes.memmove(sample.user_header_ptr, ctypes.byref(header), ctypes.sizeof(header))
        if data:
            ctypes.memmove(sample.payload_ptr, data, len(data))
        sample.assume_init().send()

    def send(self, run, tick, velocity_km_s, next_range_km):
        """Sends the command for (run, tick) and wakes the radar."""
        command = Command(
            run=run,
            tick=tick,
            velocity_km_s=protocol.Vec3(*velocity_km_s),
            next_range_km=next_range_km,
        )
        self.command.send_copy(command)
        self.command_ready.notify_with_custom_event_id(self._own_event)

    def send_values(self, run, tick, log):
        """Sends the tick's values, if any, as one sample (just before the
        tick's command: the orchestrator takes a tick's values as complete
        once the next frame exists). The publisher waits rather than drop a
        sample when the orchestrator's buffer for this robot is full."""
        if not len(log):
            return
        if self.values is None:
            self.values = (
                self._pubsub(protocol.AGENT_VALUES_SERVICE, iox2.Slice[AgentValue], AgentValuesHeader)
                .publisher_builder()
                .initial_max_slice_len(protocol.MAX_VALUES_PER_TICK)
                .backpressure_strategy(iox2.BackpressureStrategy.RetryUntilDelivered)
                .max_loaned_samples(1)
                .create()
            )
        header, payload, count = log.take(run, tick, self.id)
        sample = self.values.loan_slice_uninit(count)
        ctypes.memmove(sample.user_header_ptr, header, len(header))
        ctypes.memmove(sample.payload_ptr, payload, len(payload))
        sample.assume_init().send()

    def close(self):
        """Releases every port and the node (a process that exits without
        this leaves its node for the orchestrator to remove)."""
        # Ports first, then the node (which the bindings release when the
        # last reference goes: it has no delete()).
        for port in ("inbox", "outgoing", "values", "configs", "command_ready", "command", "wake", "detections", "node"):
            obj = getattr(self, port, None)
            if obj is not None and hasattr(obj, "delete"):
                obj.delete()
            setattr(self, port, None)


class _Patience:
    """How long to wait before looking anyway, as robot-agent does: in
    lockstep twice the last interval between detections within [50 ms, a
    quarter of the robot deadline]; in realtime until a quarter period past
    when the next detections are due, then every quarter period (200 us to
    50 ms), so a lost wake-up costs no tick and the agent wakes once a tick."""

    def __init__(self):
        self.poll = POLL_S
        self.longest = POLL_S
        self.period = None
        self.last = None

    def for_run(self, config):
        if config.clock_mode == protocol.REALTIME:
            self.period = config.dt_s / config.time_scale
            self.poll = min(max(self.period / 4, 200e-6), POLL_S)
        else:
            self.period = None
            self.longest = max(config.robot_timeout_ms / 4000.0, POLL_S)

    def detections_came(self):
        now = time.monotonic()
        if self.last is not None and self.period is None:
            self.poll = min(max(2 * (now - self.last), POLL_S), self.longest)
        self.last = now

    def timeout(self):
        if self.period is not None and self.last is not None:
            due = self.last + self.period + self.poll
            return max(due - time.monotonic(), self.poll)
        return self.poll


class _WakeTimes:
    """With SWARM_AGENT_TIMES=DIR, each tick's time from the wake-up to the
    command sent (ns), written to DIR/ID.txt at stop, as robot-agent does
    (scripts/python_agents_bench.py compares them)."""

    def __init__(self, robot_id):
        self.id = robot_id
        self.dir = os.environ.get("SWARM_AGENT_TIMES")
        self.ns = []

    def record(self, woke):
        if self.dir:
            self.ns.append(time.perf_counter_ns() - woke)

    def write(self):
        if self.dir:
            with open(os.path.join(self.dir, f"{self.id}.txt"), "w") as f:
                f.writelines(f"{ns}\n" for ns in self.ns)


def serve(connection, decide, on_run=None, params=None, task=None):
    """Serves ticks until the radar says stop; returns the ticks answered.

    `decide(detections, range_km, context)` gets this robot's detections
    (relative positions (x, y, z) in km, self at the origin, no ids) and
    its current radar range S_i(k), and returns (velocity (vx, vy, vz) in
    km/s, next range S_i(k+1) in km). The anchor (`context.is_anchor`) runs
    no controller: it keeps still and keeps its range, as robot-agent's
    does, without calling `decide`. In a run with `[radio]`, `context.inbox`
    holds the messages heard this tick, and the message `decide` gave to
    `context.send` is published after it returns, after the tick's values
    and before its command. `on_run(context)`, if given, is called
    at the start of every run the process serves, the first included,
    before that run's first `decide` (the anchor's too). `params` (a dict)
    becomes `context.config.params`, `task` (a dict) `context.config.task`."""
    params = {} if params is None else params
    task = {"kind": "rendezvous"} if task is None else task
    answered = 0
    times = _WakeTimes(connection.id)
    run = 0
    config = RunConfig()
    setup = RobotSetup()
    patience = _Patience()
    while True:
        connection.wait(patience.timeout())
        woke = time.perf_counter_ns()
        got = connection.newest_detections()
        if got is None:
            continue
        header, detections = got
        if header == "stop":
            times.write()
            return answered
        patience.detections_came()
        if header.run != run:
            found = connection.run_config(header.run)
            if found is None:
                raise RuntimeError(
                    f"robot {connection.id}: detections of run {header.run} came without that run's config"
                )
            config, setup = found
            config.params = params
            config.task = task
            run = header.run
            patience.for_run(config)
            if on_run is not None:
                on_run(
                    Context(
                        id=connection.id,
                        tick=header.tick,
                        config=config,
                        setup=setup,
                        radio_max_bytes=connection.radio_max_bytes,
                    )
                )
        context = Context(
            id=connection.id,
            tick=header.tick,
            config=config,
            setup=setup,
            inbox=connection.inbox_messages(run, header.tick),
            radio_max_bytes=connection.radio_max_bytes,
        )
        if context.is_anchor:
            velocity, next_range = (0.0, 0.0, 0.0), header.range_km
        else:
            velocity, next_range = decide(detections, header.range_km, context)
        # The values first: the orchestrator takes a tick's values as
        # complete when the next frame comes, which this command starts.
        connection.send_values(run, header.tick, context._log)
        # The message before the command: the radar takes it with it.
        if context._outgoing is not None:
            connection.send_radio(run, header.tick, context._outgoing)
        connection.send(run, header.tick, velocity, next_range)
        times.record(woke)
        answered += 1


def prefer_batch_scheduling():
    """Runs this process under SCHED_BATCH, as robot-agent does: a robot
    woken by its detections then does not preempt the radar in the middle
    of its fan-out, which made a lockstep tick markedly cheaper on 2 cores
    (BENCHMARKS.md). Needs no privilege; where it fails, nothing changes."""
    try:
        os.sched_setscheduler(0, os.SCHED_BATCH, os.sched_param(0))
    except (AttributeError, OSError):
        pass


def run_agent(decide, argv=None, *, on_run=None):
    """The whole agent: reads the protocol's arguments (`sys.argv`, or the
    SWARM_* environment), the [[agent]]'s params (SWARM_PARAMS), the
    run's task (SWARM_TASK) and its radio (SWARM_RADIO),
    connects, says ready, serves every run of the processes' life and
    leaves cleanly. `on_run(context)` is called at the start of every run,
    before its first `decide`: reset a controller's state there (campaigns
    reuse the process across runs). Missing protocol arguments, bad params,
    task or radio, and a connection the run refuses are printed and exit
    with status 2."""
    if callable(argv):
        raise TypeError("run_agent(decide, on_run=...): give the new-run hook by its name")
    phases = Phases()
    phases.mark("imported")
    prefer_batch_scheduling()
    try:
        args, _rest = parse_args(sys.argv[1:] if argv is None else argv)
        params = read_params()
        task = read_task()
        radio = read_radio()
        connection = Connection(args, radio=radio)
        connection.ready()
    except (AgentArgumentError, AgentParamsError, ConnectError) as e:
        print(f"swarm_agent: {e}", file=sys.stderr, flush=True)
        sys.exit(2)
    phases.mark("ready")
    try:
        answered = serve(connection, decide, on_run=on_run, params=params, task=task)
        phases.mark("stopped")
        return answered
    finally:
        connection.close()
        phases.mark("closed")
        phases.write(connection.id)
        leave_lightly()


def leave_lightly():
    """Lets the interpreter's exit skip its garbage collection over every
    object alive now (the imports' above all): that collection was 20 ms
    of CPU per agent, which 29 agents leaving at once on a loaded core
    paid in seconds, past the orchestrator's deadline (BENCHMARKS.md
    "Python agents"). Everything else of the exit still happens: atexit
    handlers run, files are flushed, the modules are torn down; only
    objects in reference cycles are left to the process's end, which
    Python never promised to finalize at exit anyway."""
    gc.freeze()

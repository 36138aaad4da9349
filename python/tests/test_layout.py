"""The package's structures, services and codes against the Rust binary's
own description of the protocol (`swarm protocol --json`)."""

import ctypes
import json
import os
import shutil
import subprocess
import unittest
from pathlib import Path

from swarm_agent import protocol


def swarm_binary():
    """SWARM_BIN, else `swarm` on PATH, else the repository's release build."""
    if os.environ.get("SWARM_BIN"):
        return os.environ["SWARM_BIN"]
    found = shutil.which("swarm")
    if found:
        return found
    repo = Path(__file__).resolve().parents[2]
    return str(repo / "target" / "release" / "swarm")


def describe(robots=10):
    out = subprocess.run(
        [swarm_binary(), "protocol", "--json", "--robots", str(robots)],
        check=True,
        capture_output=True,
        text=True,
    )
    return json.loads(out.stdout)


def ctype_name(t):
    """A ctypes field type in the description's notation."""
    if hasattr(t, "type_name"):
        return t.type_name()
    if issubclass(t, ctypes.Array):
        return f"[{ctype_name(t._type_)}; {t._length_}]"
    return {ctypes.c_uint64: "u64", ctypes.c_uint32: "u32", ctypes.c_uint8: "u8", ctypes.c_double: "f64"}[t]


#: The primitive payloads the description lists (a slice of them is a
#: service's payload), as the iceoryx2 bindings name a ctypes type.
PRIMITIVES = {"u8": ctypes.c_uint8}


class LayoutTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.facts = describe()
        cls.types = {t["name"]: t for t in cls.facts["types"]}

    def test_the_protocol_version_and_its_attribute_match(self):
        self.assertEqual(self.facts["protocol_version"], protocol.PROTOCOL_VERSION)
        self.assertEqual(
            self.facts["version_attribute"],
            {"key": protocol.VERSION_ATTRIBUTE, "value": str(protocol.PROTOCOL_VERSION)},
        )

    def test_every_payload_has_the_rust_name_size_alignment_and_fields(self):
        rust_payloads = {name for name in self.types if name != "()" and name not in PRIMITIVES}
        ours = {t.type_name() for t in protocol.PAYLOADS}
        self.assertEqual(ours, rust_payloads, "a payload is missing on one side")
        for t in protocol.PAYLOADS:
            rust = self.types[t.type_name()]
            with self.subTest(type=t.type_name()):
                self.assertEqual(ctypes.sizeof(t), rust["size"])
                self.assertEqual(ctypes.alignment(t), rust["align"])
                fields = [
                    {"name": name, "type": ctype_name(ft), "offset": getattr(t, name).offset}
                    for name, ft in t._fields_
                ]
                self.assertEqual(fields, rust["fields"])

    def test_the_primitive_payloads_have_the_bindings_name_size_and_alignment(self):
        from iceoryx2.type_name import get_type_name

        described = {name for name, t in self.types.items() if not t["fields"] and not name.startswith("swarm::")}
        self.assertEqual(described - {"()"}, set(PRIMITIVES))
        for name, t in PRIMITIVES.items():
            with self.subTest(type=name):
                self.assertEqual(get_type_name(t), name)
                rust = self.types[name]
                self.assertEqual((ctypes.sizeof(t), ctypes.alignment(t)), (rust["size"], rust["align"]))

    def test_the_radio_services_exist_with_these_types_and_limits(self):
        services = {s["name"]: s for s in self.facts["services"]}
        radio = services[protocol.radio_service("{id}")]
        self.assertEqual(
            (radio["pattern"], radio["payload"], radio["slice"], radio["user_header"]),
            ("publish_subscribe", "u8", True, protocol.RadioHeader.type_name()),
        )
        self.assertEqual(radio["max_slice_len"], protocol.LARGEST_MAX_BYTES)
        self.assertEqual((radio["publishers"], radio["subscribers"], radio["safe_overflow"]), (1, 2, True))
        inbox = services[protocol.inbox_service("{id}")]
        self.assertEqual(
            (inbox["pattern"], inbox["payload"], inbox["slice"], inbox["user_header"]),
            ("publish_subscribe", "u8", True, protocol.InboxHeader.type_name()),
        )
        robots = self.facts["robots"]
        self.assertEqual(inbox["max_slice_len"], protocol.inbox_bytes(robots, protocol.DEFAULT_MAX_BYTES))
        self.assertEqual((inbox["subscribers"], inbox["subscriber_buffer"], inbox["safe_overflow"]), (1, 2, True))
        tallies = services[protocol.RADIO_TALLIES_SERVICE]
        self.assertEqual(
            (tallies["payload"], tallies["user_header"]),
            (protocol.RadioTally.type_name(), protocol.RadioTallyHeader.type_name()),
        )

    def test_the_radio_facts_match(self):
        self.assertEqual(
            self.facts["radio"],
            {
                "environment": protocol.RADIO_VARIABLE,
                "default_max_bytes": protocol.DEFAULT_MAX_BYTES,
                "largest_max_bytes": protocol.LARGEST_MAX_BYTES,
                "record_align": protocol.RECORD_ALIGN,
                "inbox_records": protocol.INBOX_RECORDS,
            },
        )
        self.assertEqual(protocol.MESSAGE_HEADER_BYTES, self.types["swarm::MessageHeader"]["size"])

    def test_the_services_an_agent_opens_exist_with_these_types(self):
        services = {s["name"]: s for s in self.facts["services"]}
        expected = {
            protocol.command_service("{id}"): ("swarm::Command", False, "()"),
            protocol.detections_service("{id}"): ("swarm::Detection", True, "swarm::DetectionHeader"),
            protocol.CONFIG_SERVICE: ("swarm::RobotSetup", True, "swarm::RunConfig"),
            protocol.AGENT_VALUES_SERVICE: ("swarm::AgentValue", True, "swarm::AgentValuesHeader"),
        }
        for name, (payload, is_slice, header) in expected.items():
            with self.subTest(service=name):
                s = services[name]
                self.assertEqual(s["pattern"], "publish_subscribe")
                self.assertEqual((s["payload"], s["slice"], s["user_header"]), (payload, is_slice, header))
        for name in (
            protocol.detections_ready_service("{id}"),
            protocol.COMMAND_READY_SERVICE,
            protocol.READY_SERVICE,
        ):
            self.assertEqual(services[name]["pattern"], "event", name)

    def test_the_bounds_on_an_agents_values_match(self):
        self.assertEqual(
            self.facts["agent_values"],
            {
                "max_values_per_tick": protocol.MAX_VALUES_PER_TICK,
                "max_names_per_robot": protocol.MAX_NAMES_PER_ROBOT,
                "max_name_bytes": protocol.MAX_NAME_BYTES,
            },
        )

    def test_codes_match(self):
        self.assertEqual(self.facts["sense_control"], {"sense": protocol.SENSE, "stop": protocol.STOP})
        self.assertEqual(self.facts["domain"]["prefix_stem"], "iox2_sw_")
        self.assertEqual(self.facts["endianness"], "little")
        robots = self.facts["robots"]
        self.assertEqual(self.facts["events"]["ready"]["world"], robots + 1)
        self.assertEqual(self.facts["events"]["ready"]["radar"], robots + 2)


if __name__ == "__main__":
    unittest.main()

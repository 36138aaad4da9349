"""The radio (protocol 7, `[radio]` only): an inbox's records as the radar
writes them, `context.send`'s refusals, SWARM_RADIO, the loop's order
(the message after `decide`, before the command) and the consensus law
with robot-agent's arithmetic (robot-agent/src/controllers/consensus.rs)."""

import struct
import unittest

from swarm_agent import (
    AgentParamsError,
    Context,
    Message,
    RadioSendError,
    parse_inbox,
    protocol,
    read_radio,
    serve,
)
from swarm_agent import controllers as c
from swarm_agent.protocol import DetectionHeader, RobotSetup, RunConfig

# A MessageHeader as Rust's `inbox::push` writes it: sender u32, len u32,
# sent_tick u64, relative_km [f64; 3], native (little) endian.
_HEADER = struct.Struct("<IIQddd")


def record(sender, sent_tick, position, payload):
    pad = (-len(payload)) % 8
    return _HEADER.pack(sender, len(payload), sent_tick, *position) + payload + bytes(pad)


def context(radio_max_bytes=None):
    return Context(id=1, tick=0, config=RunConfig(), setup=RobotSetup(), radio_max_bytes=radio_max_bytes)


class InboxTest(unittest.TestCase):
    def test_records_read_back_as_written_each_header_aligned(self):
        data = record(3, 9, (1.0, -2.0, 0.5), b"hello") + record(7, 9, (0.25, 0.0, -4.0), b"")
        self.assertEqual(len(data), 48 + 40, "5 bytes of payload padded to 8")
        self.assertEqual(
            parse_inbox(data),
            [
                Message(sender=3, payload=b"hello", tick=9, position=(1.0, -2.0, 0.5)),
                Message(sender=7, payload=b"", tick=9, position=(0.25, 0.0, -4.0)),
            ],
        )
        m = parse_inbox(data)[0]
        self.assertIsInstance(m.payload, bytes)
        self.assertIsInstance(m.sender, int)
        self.assertEqual(type(m.position), tuple)

    def test_the_package_writes_what_it_reads_as_rust_does(self):
        out = bytearray()
        protocol.push_record(out, 3, 9, (1.0, -2.0, 0.5), b"hello")
        protocol.push_record(out, 7, 9, (0.25, 0.0, -4.0), b"")
        self.assertEqual(bytes(out), record(3, 9, (1.0, -2.0, 0.5), b"hello") + record(7, 9, (0.25, 0.0, -4.0), b""))
        self.assertEqual(protocol.record_bytes(0), 40)
        self.assertEqual(protocol.record_bytes(1), 48)
        self.assertEqual(protocol.record_bytes(8), 48)
        self.assertEqual(protocol.record_bytes(9), 56)

    def test_an_empty_inbox_has_no_messages(self):
        self.assertEqual(parse_inbox(b""), [])

    def test_a_record_cut_short_ends_the_reading(self):
        data = record(3, 9, (1.0, -2.0, 0.5), b"hello") + record(7, 9, (0.0, 0.0, 0.0), b"abc")
        # Rust's own test: the first 50 bytes hold one whole record.
        self.assertEqual([m.sender for m in parse_inbox(data[:50])], [3])
        # A header without all of its payload is not read.
        self.assertEqual([m.sender for m in parse_inbox(data[: 48 + 40 + 2])], [3])
        # A header cut short is not read either.
        self.assertEqual(parse_inbox(data[:39]), [])
        # Only the padding missing: the payload is all there, so it is read.
        self.assertEqual([m.payload for m in parse_inbox(data[: 48 + 43])], [b"hello", b"abc"])

    def test_many_records_in_order(self):
        data = b"".join(record(i, 4, (float(i), 0.0, 0.0), bytes([i]) * i) for i in range(1, 20))
        got = parse_inbox(data)
        self.assertEqual([m.sender for m in got], list(range(1, 20)))
        self.assertEqual([m.payload for m in got], [bytes([i]) * i for i in range(1, 20)])


class SendTest(unittest.TestCase):
    def test_a_run_without_radio_refuses(self):
        ctx = context()
        self.assertIsNone(ctx.radio_max_bytes)
        self.assertEqual(ctx.inbox, [])
        with self.assertRaisesRegex(RadioSendError, r"no radio.*\[radio\]"):
            ctx.send(b"x")
        self.assertIsNone(ctx._outgoing)

    def test_over_the_limit_is_refused_and_the_limit_itself_is_not(self):
        ctx = context(radio_max_bytes=3)
        self.assertEqual(ctx.radio_max_bytes, 3)
        with self.assertRaisesRegex(ValueError, "4 bytes is over the run's radio.max_bytes = 3"):
            ctx.send(b"four")
        self.assertIsNone(ctx._outgoing, "a refused message is not kept")
        ctx.send(b"abc")
        self.assertEqual(ctx._outgoing, b"abc")

    def test_one_message_a_tick(self):
        ctx = context(radio_max_bytes=128)
        ctx.send(b"first")
        with self.assertRaisesRegex(RadioSendError, "one message a tick"):
            ctx.send(b"a")
        self.assertEqual(ctx._outgoing, b"first")

    def test_a_payload_is_bytes_like(self):
        ctx = context(radio_max_bytes=128)
        for bad in ("text", 5, [1, 2], None, 1.5):
            with self.subTest(payload=bad), self.assertRaisesRegex(TypeError, "bytes-like"):
                ctx.send(bad)
        # Even without a radio, a wrong type is a TypeError.
        with self.assertRaises(TypeError):
            context().send("text")
        ctx.send(bytearray(b"ab"))
        self.assertEqual(ctx._outgoing, b"ab")
        self.assertIsInstance(ctx._outgoing, bytes, "a copy: the caller may change its bytearray")
        other = context(radio_max_bytes=128)
        other.send(memoryview(b"xyz")[1:])
        self.assertEqual(other._outgoing, b"yz")
        empty = context(radio_max_bytes=128)
        empty.send(b"")
        self.assertEqual(empty._outgoing, b"")

    def test_refusals_are_value_errors(self):
        self.assertTrue(issubclass(RadioSendError, ValueError))


class RadioEnvTest(unittest.TestCase):
    def test_unset_is_no_radio_and_the_object_reads_back_with_its_default(self):
        self.assertIsNone(read_radio({}))
        radio = read_radio({"SWARM_RADIO": '{"max_bytes":64,"loss_probability":0.2,"delay_ticks":1}'})
        self.assertEqual(radio, {"max_bytes": 64, "loss_probability": 0.2, "delay_ticks": 1})
        self.assertEqual(read_radio({"SWARM_RADIO": '{"loss_probability":0.0}'})["max_bytes"], protocol.DEFAULT_MAX_BYTES)

    def test_an_agent_started_with_a_bad_one_says_so_and_exits_2(self):
        import os
        import subprocess
        import sys

        env = dict(os.environ, SWARM_RADIO='{"max_bytes":')
        env.pop("SWARM_TASK", None)
        out = subprocess.run(
            [
                sys.executable,
                "-c",
                "from swarm_agent import run_agent; run_agent(lambda d, r, c: ((0.0, 0.0, 0.0), r))",
                "--domain", "iox2_sw_test_", "--root", "/nonexistent/swarm-test", "--robots", "2", "--id", "1",
            ],
            env=env,
            capture_output=True,
            text=True,
            timeout=60,
        )
        self.assertEqual(out.returncode, 2, out.stderr)
        self.assertIn("SWARM_RADIO is not [radio]'s JSON object", out.stderr)

    def test_anything_else_is_refused_naming_the_variable(self):
        for text in ("{", "[1]", '{"max_bytes": "many"}', '{"max_bytes": -1}', '{"max_bytes": 1.5}', '{"max_bytes": true}'):
            with self.subTest(text=text), self.assertRaisesRegex(AgentParamsError, "SWARM_RADIO"):
                read_radio({"SWARM_RADIO": text})


class _FakeConnection:
    """What `serve` uses of a Connection, recording the order of what it sends."""

    id = 2

    def __init__(self, ticks, inboxes, radio_max_bytes=128):
        self.radio_max_bytes = radio_max_bytes
        self.ticks = list(ticks)
        self.inboxes = inboxes
        self.sent = []

    def wait(self, timeout_s):
        pass

    def newest_detections(self):
        if not self.ticks:
            return ("stop", None)
        tick = self.ticks.pop(0)
        return DetectionHeader(run=1, tick=tick, range_km=5.0, control=protocol.SENSE), [(1.0, 0.0, 0.0)]

    def run_config(self, run):
        return RunConfig(run=run, anchor=0), RobotSetup(id=self.id, task_value=0.5)

    def inbox_messages(self, run, tick):
        self.sent.append(("inbox", run, tick))
        return self.inboxes.get(tick, [])

    def send_values(self, run, tick, log):
        if len(log):
            self.sent.append(("values", run, tick))

    def send_radio(self, run, tick, payload):
        self.sent.append(("radio", run, tick, payload))

    def send(self, run, tick, velocity, next_range):
        self.sent.append(("command", run, tick))


class LoopTest(unittest.TestCase):
    def test_the_inbox_is_the_ticks_and_the_message_goes_after_the_values_before_the_command(self):
        heard = [Message(3, b"hi", 0, (1.0, 0.0, 0.0))]
        fake = _FakeConnection([0, 1], {1: heard})
        seen = []

        def on_run(ctx):
            self.assertEqual(ctx.inbox, [])
            # Only decide sends: this goes with no command.
            ctx.send(b"from on_run")

        def decide(detections, range_km, ctx):
            seen.append((ctx.tick, ctx.inbox, ctx.radio_max_bytes, ctx.setup.task_value))
            ctx.log("v", 1.0)
            if ctx.tick == 1:
                ctx.send(b"tick 1")
            return (0.0, 0.0, 0.0), range_km

        self.assertEqual(serve(fake, decide, on_run=on_run), 2)
        self.assertEqual(seen, [(0, [], 128, 0.5), (1, heard, 128, 0.5)])
        self.assertEqual(
            fake.sent,
            [
                ("inbox", 1, 0),
                ("values", 1, 0),
                ("command", 1, 0),
                ("inbox", 1, 1),
                ("values", 1, 1),
                ("radio", 1, 1, b"tick 1"),
                ("command", 1, 1),
            ],
        )

    def test_without_radio_nothing_is_sent_and_send_raises_in_decide(self):
        fake = _FakeConnection([0], {}, radio_max_bytes=None)

        def decide(detections, range_km, ctx):
            self.assertIsNone(ctx.radio_max_bytes)
            with self.assertRaises(ValueError):
                ctx.send(b"x")
            return (0.0, 0.0, 0.0), range_km

        serve(fake, decide)
        self.assertEqual(fake.sent, [("inbox", 1, 0), ("command", 1, 0)])


class ConsensusTest(unittest.TestCase):
    def test_messages_read_back_and_others_are_ignored(self):
        payload = c.consensus_encode(0.25, 3)
        self.assertEqual(payload, struct.pack("<dd", 0.25, 3.0))
        self.assertEqual(len(payload), 16)
        self.assertEqual(c.consensus_decode(payload), (0.25, 3.0))
        self.assertIsNone(c.consensus_decode(b"short"))
        self.assertIsNone(c.consensus_decode(payload + b"\0"))
        self.assertIsNone(c.consensus_decode(payload[:15]))
        self.assertIsNone(c.consensus_decode(b""))

    def test_a_sender_that_heard_nobody_and_non_finite_values_do_not_count(self):
        self.assertEqual(c.consensus_update(0.5, []), 0.5)
        self.assertEqual(c.consensus_update(0.5, [(0.9, 0.0)]), 0.5)
        self.assertEqual(c.consensus_update(0.5, [(0.9, 0.5)]), 0.5)
        nan, inf = float("nan"), float("inf")
        self.assertEqual(c.consensus_update(0.5, [(nan, 2.0), (inf, 2.0), (0.9, inf), (0.9, nan)]), 0.5)

    def test_the_weights_are_metropolis_in_robot_agents_order(self):
        # d = 2 messages heard; d_j = 1 and 3: weights 1/(1+2) and 1/(1+3).
        value = 0.1
        got = c.consensus_update(value, [(0.7, 1.0), (0.4, 3.0)])
        expected = value
        expected += (0.7 - value) / (1.0 + 2.0)
        expected += (0.4 - value) / (1.0 + 3.0)
        self.assertEqual(got, expected)
        # Bit for bit the sum in the messages' order.
        self.assertEqual(
            struct.pack("<d", got), struct.pack("<d", (0.1 + (0.7 - 0.1) / 3.0) + (0.4 - 0.1) / 4.0)
        )
        # A message that does not count still counts in d.
        self.assertEqual(
            c.consensus_update(value, [(0.7, 1.0), (0.4, 0.0)]), value + (0.7 - value) / (1.0 + 2.0)
        )

    def test_a_connected_path_keeps_its_average_and_converges(self):
        # A path 0 - 1 - 2, everyone hearing its neighbours.
        x = [0.0, 0.3, 0.9]
        mean = sum(x) / 3.0
        neighbours = [[1], [0, 2], [1]]
        for _ in range(200):
            degree = [float(len(n)) for n in neighbours]
            x = [c.consensus_update(x[i], [(x[j], degree[j]) for j in neighbours[i]]) for i in range(3)]
        for v in x:
            self.assertLess(abs(v - mean), 1e-9, f"{x} against {mean}")

    def test_over_the_wire_the_path_still_converges(self):
        # The same path through messages: each robot sends (value, heard),
        # the first round heard from nobody, as a run's tick 0.
        x = [0.0, 0.3, 0.9]
        mean = sum(x) / 3.0
        neighbours = [[1], [0, 2], [1]]
        sent = [c.consensus_encode(v, 0) for v in x]
        for _ in range(300):
            heard = [[c.consensus_decode(sent[j]) for j in neighbours[i]] for i in range(3)]
            x = [c.consensus_update(x[i], heard[i]) for i in range(3)]
            sent = [c.consensus_encode(x[i], len(heard[i])) for i in range(3)]
        for v in x:
            self.assertLess(abs(v - mean), 1e-9, f"{x} against {mean}")


if __name__ == "__main__":
    unittest.main()

"""`context.log`: what a tick's values become on the wire (the orchestrator
reads them back with the Rust layout; tests/e2e checks the whole way)."""

import ctypes
import math
import unittest

from swarm_agent import Context, protocol
from swarm_agent.protocol import AgentValue, AgentValuesHeader, RobotSetup, RunConfig
from swarm_agent.values import AgentLog


def decoded(log, run=3, tick=7, robot=2):
    header, payload, count = log.take(run, tick, robot)
    h = AgentValuesHeader.from_buffer_copy(header)
    values = (AgentValue * count).from_buffer_copy(payload) if count else []
    return h, [(bytes(v.name[: min(v.name_len, protocol.MAX_NAME_BYTES)]), v.name_len, v.value) for v in values]


class AgentLogTest(unittest.TestCase):
    def test_values_go_in_the_order_first_logged_and_a_repeat_replaces(self):
        log = AgentLog()
        log.log("b", 1)
        log.log("a", 2.5)
        log.log("b", True)
        header, values = decoded(log)
        self.assertEqual((header.run, header.tick, header.robot, header.unsent), (3, 7, 2, 0))
        self.assertEqual(values, [(b"b", 1, 1.0), (b"a", 1, 2.5)])
        self.assertEqual(len(log), 0, "taken: the next tick starts empty")

    def test_beyond_a_samples_values_are_counted_not_sent(self):
        log = AgentLog()
        for i in range(protocol.MAX_VALUES_PER_TICK + 3):
            log.log(f"n{i}", i)
        log.log("n0", -1.0)
        header, values = decoded(log)
        self.assertEqual(header.unsent, 3)
        self.assertEqual(len(values), protocol.MAX_VALUES_PER_TICK)
        self.assertEqual(values[0], (b"n0", 2, -1.0))

    def test_what_the_orchestrator_judges_is_sent_as_it_is(self):
        log = AgentLog()
        long = "x" * (protocol.MAX_NAME_BYTES + 8)
        log.log(long, math.nan)
        log.log("\ud800", 1.0)
        log.log("big", 10**400)
        _, values = decoded(log)
        self.assertEqual(values[0][:2], (b"x" * protocol.MAX_NAME_BYTES, len(long)))
        self.assertTrue(math.isnan(values[0][2]))
        self.assertEqual(values[1][:2], (b"\xed\xa0\x80", 3), "a lone surrogate: not UTF-8")
        self.assertEqual(values[2][2], math.inf)

    def test_a_name_is_a_str_and_a_value_a_number(self):
        log = AgentLog()
        with self.assertRaisesRegex(TypeError, "a name is a str"):
            log.log(b"bytes", 1.0)
        with self.assertRaisesRegex(TypeError, r"context.log\('x', ...\): a value is a number, not str"):
            log.log("x", "1.0")
        self.assertEqual(len(log), 0)

    def test_a_context_made_by_hand_logs_too(self):
        context = Context(id=1, tick=0, config=RunConfig(), setup=RobotSetup())
        context.log("estimate", 0.5)
        self.assertEqual(len(context._log), 1)
        self.assertEqual(ctypes.sizeof(AgentValue), 48)


if __name__ == "__main__":
    unittest.main()

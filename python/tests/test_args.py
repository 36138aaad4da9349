"""An agent's arguments: from argv or the environment, with clear errors."""

import unittest

from swarm_agent import AgentArgumentError, parse_args


class ArgsTest(unittest.TestCase):
    def test_protocol_arguments_after_the_agents_own(self):
        args, rest = parse_args(
            ["--gain", "2", "--domain", "iox2_sw_1p0_", "--root", "/dev/shm/swarm/1p0", "--robots", "10", "--id", "3"],
            environ={},
        )
        self.assertEqual((args.domain, args.root, args.robots, args.id), ("iox2_sw_1p0_", "/dev/shm/swarm/1p0", 10, 3))
        self.assertEqual(rest, ["--gain", "2"])

    def test_either_form_of_an_option_and_the_last_one_counts(self):
        args, rest = parse_args(
            ["--id=2", "--domain=d_", "--root", "/r", "--robots", "5", "--id", "4"],
            environ={},
        )
        self.assertEqual((args.domain, args.root, args.robots, args.id), ("d_", "/r", 5, 4))
        self.assertEqual(rest, [])

    def test_the_agents_own_words_are_left_in_order(self):
        env = {"SWARM_DOMAIN": "d_", "SWARM_ROOT": "/r", "SWARM_ROBOTS": "4", "SWARM_ID": "4"}
        _, rest = parse_args(["--ids", "2", "-v", "--idx=3", "file", "--", "--x"], environ=env)
        self.assertEqual(rest, ["--ids", "2", "-v", "--idx=3", "file", "--", "--x"])

    def test_the_environment_fills_in(self):
        env = {"SWARM_DOMAIN": "d_", "SWARM_ROOT": "/r", "SWARM_ROBOTS": "4", "SWARM_ID": "4"}
        args, _ = parse_args([], environ=env)
        self.assertEqual(args.id, 4)

    def test_bad_or_missing_arguments_are_named(self):
        with self.assertRaisesRegex(AgentArgumentError, "--domain"):
            parse_args([], environ={})
        env = {"SWARM_DOMAIN": "d_", "SWARM_ROOT": "/r", "SWARM_ROBOTS": "4"}
        with self.assertRaisesRegex(AgentArgumentError, "--id 5 is outside 1..=4"):
            parse_args(["--id", "5"], environ=env)
        with self.assertRaisesRegex(AgentArgumentError, "--robots 'ten'"):
            parse_args(["--robots", "ten", "--id", "1"], environ=env)
        with self.assertRaisesRegex(AgentArgumentError, "--id needs a value"):
            parse_args(["--robots", "4", "--id"], environ=env)


if __name__ == "__main__":
    unittest.main()

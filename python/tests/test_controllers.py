"""The Python controllers on the cases robot-agent's Rust tests use."""

import unittest
from types import SimpleNamespace

from swarm_agent import controllers as c


def context(**config):
    base = dict(
        max_speed_km_s=0.2,
        dt_s=1.0,
        lambda_steps=10,
        clamp_to_target=0,
        n_min=5,
        range_step_km=5.0,
        max_range_km=50.0,
        anchor=0,
    )
    base.update(config)
    return SimpleNamespace(id=2, tick=1, config=SimpleNamespace(**base))


class ControllerTest(unittest.TestCase):
    def test_target_is_the_per_axis_midpoint_including_self(self):
        self.assertEqual(c.target([(4.0, 0.0, 0.0)]), (2.0, 0.0, 0.0))
        dets = [(4.0, -1.0, 2.0), (-2.0, 3.0, 1.0), (1.0, 1.0, 5.0)]
        self.assertEqual(c.target(dets), (1.0, 1.0, 2.5))
        self.assertEqual(c.target([]), (0.0, 0.0, 0.0))

    def test_a_neighbour_behind_forbids_the_full_step(self):
        # |lambda - (-4.5)| < 5 <=> lambda < 0.5, strictly.
        self.assertEqual(c.largest_feasible_lambda((1.0, 0.0, 0.0), [(-4.5, 0.0, 0.0)], 5.0, 10), 0.4)
        self.assertEqual(c.largest_feasible_lambda((0.2, 0.0, 0.0), [(1.0, 0.0, 0.0)], 5.0, 10), 1.0)

    def test_step_has_no_direction_at_zero_or_non_finite(self):
        self.assertIsNone(c.step((0.0, 0.0, 0.0), 0.2, False))
        self.assertIsNone(c.step((float("nan"), 0.0, 0.0), 0.2, False))
        self.assertEqual(c.step((0.1, 0.0, 0.0), 0.2, True), (0.1, 0.0, 0.0))

    def test_p_moves_and_grows_its_range_when_lonely(self):
        v, s = c.p([(4.0, 0.0, 0.0)], 5.0, context())
        self.assertEqual(v, (0.2, 0.0, 0.0))
        self.assertEqual(s, 10.0)
        self.assertEqual(c.p([(1.0, 0.0, 0.0)] * 5, 5.0, context())[1], 5.0)
        self.assertEqual(c.p([], 48.0, context()), ((0.0, 0.0, 0.0), 50.0))

    def test_r_moves_like_p_and_keeps_its_range(self):
        dets = [(4.0, 0.0, 0.0)]
        self.assertEqual(c.r(dets, 5.0, context()), (c.p(dets, 5.0, context())[0], 5.0))


if __name__ == "__main__":
    unittest.main()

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


# The tasks' defaults (model/src/task/): in Python only for these tests; an
# agent gets its keys from the run.
FLOCKING = dict(
    spacing_km=5.0,
    range_ratio=1.2,
    epsilon=0.1,
    bump_h=0.2,
    a=5.0,
    b=5.0,
    gain=0.01,
    migration_km_s=(0.0, 0.0, 0.0),
)
DISPERSION = dict(k=3, range_km=10.0, gain=0.05, safety=0.8)


def east(d):
    return (d, 0.0, 0.0)


class FlockingTest(unittest.TestCase):
    def test_a_neighbour_at_the_spacing_exerts_nothing(self):
        v = c.flocking_velocity([east(5.0)], FLOCKING, 0.2)
        self.assertLess(abs(v[0]), 1e-15)

    def test_too_close_repels_too_far_attracts_beyond_r_nothing(self):
        self.assertLess(c.flocking_velocity([east(3.0)], FLOCKING, 0.2)[0], 0.0)
        self.assertGreater(c.flocking_velocity([east(5.5)], FLOCKING, 0.2)[0], 0.0)
        self.assertEqual(c.flocking_velocity([east(6.5)], FLOCKING, 0.2), (0.0, 0.0, 0.0))

    def test_no_neighbour_migrates_and_the_range_is_r(self):
        p = dict(FLOCKING, migration_km_s=(0.05, 0.0, 0.0))
        self.assertEqual(c.flocking_decide([], p, 0.2, 50.0), ((0.05, 0.0, 0.0), 6.0))
        self.assertEqual(c.flocking_decide([], p, 0.2, 4.0)[1], 4.0)


class DispersionTest(unittest.TestCase):
    def test_with_enough_neighbours_it_moves_away(self):
        v = c.dispersion_velocity([east(2.0)], dict(DISPERSION, k=1), 0.2, 1.0, 10)
        self.assertEqual(v, (-0.2, 0.0, 0.0))

    def test_it_never_leaves_its_kth_neighbour_beyond_the_safe_radius(self):
        p = dict(DISPERSION, k=1)
        v = c.dispersion_velocity([east(7.9)], p, 0.2, 1.0, 10)
        self.assertAlmostEqual(v[0], -0.105 * 0.9, places=12)
        self.assertEqual(c.dispersion_velocity([east(8.0)], p, 0.2, 1.0, 10), (0.0, 0.0, 0.0))

    def test_with_too_few_it_gathers_to_their_centroid(self):
        v = c.dispersion_velocity([east(2.0), east(9.0)], DISPERSION, 0.2, 1.0, 10)
        self.assertEqual(v, (0.2, 0.0, 0.0))

    def test_nothing_seen_stays_and_the_range_is_its_own(self):
        self.assertEqual(c.dispersion_decide([], DISPERSION, 0.2, 1.0, 10, 50.0), ((0.0, 0.0, 0.0), 10.0))


if __name__ == "__main__":
    unittest.main()

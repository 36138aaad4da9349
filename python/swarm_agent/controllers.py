"""The paper's controllers (MODEL.md "Controllers"), in plain Python: the
same arithmetic, in the same order, as robot-agent's Rust, so that a run of
Python agents gives the same trajectory bit for bit.

Vectors are (x, y, z) tuples in km (or km/s)."""

import math


def _length(v):
    # As glam's DVec3::length: (x*x + y*y) + z*z, then a correctly rounded sqrt.
    return math.sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2])


def target(detections):
    """T: per axis, the midpoint of the minimum and maximum over {0} and the
    detections."""
    lo = [0.0, 0.0, 0.0]
    hi = [0.0, 0.0, 0.0]
    for r in detections:
        for a in range(3):
            if r[a] < lo[a]:
                lo[a] = r[a]
            if r[a] > hi[a]:
                hi[a] = r[a]
    return tuple((lo[a] + hi[a]) * 0.5 for a in range(3))


def step(t, max_step_km, clamp_to_target):
    """Q: the full step towards T (None without a direction)."""
    distance = _length(t)
    if not math.isfinite(distance) or distance == 0.0:
        return None
    if clamp_to_target and distance < max_step_km:
        return t
    k = max_step_km / distance
    return (t[0] * k, t[1] * k, t[2] * k)


def _keeps_all_in_range(d, detections, range_km):
    return all(_length((d[0] - r[0], d[1] - r[1], d[2] - r[2])) < range_km for r in detections)


def largest_feasible_lambda(q, detections, range_km, steps):
    """The largest lambda in {1/M, ..., 1} that keeps every detection inside
    the range, or None."""
    for i in range(steps, 0, -1):
        lam = float(i) / float(steps)
        if _keeps_all_in_range((q[0] * lam, q[1] * lam, q[2] * lam), detections, range_km):
            return lam
    return None


def circumcenter_velocity(detections, range_km, max_speed_km_s, dt_s, steps, clamp_to_target):
    """v_i(k) of the parallel circumcenter controller."""
    if not detections:
        return (0.0, 0.0, 0.0)
    q = step(target(detections), max_speed_km_s * dt_s, clamp_to_target)
    if q is None:
        return (0.0, 0.0, 0.0)
    lam = largest_feasible_lambda(q, detections, range_km, steps)
    if lam is None:
        return (0.0, 0.0, 0.0)
    return ((q[0] * lam) / dt_s, (q[1] * lam) / dt_s, (q[2] * lam) / dt_s)


def next_range(neighbours, range_km, n_min, step_km, max_range_km):
    """S_i(k+1) of the adaptive range: up by beta below N_min, at most S_u."""
    if neighbours < n_min:
        return min(range_km + step_km, max_range_km)
    return range_km


def _velocity(detections, range_km, config):
    return circumcenter_velocity(
        detections,
        range_km,
        config.max_speed_km_s,
        config.dt_s,
        config.lambda_steps,
        config.clamp_to_target != 0,
    )


def p(detections, range_km, context):
    """[P]: parallel circumcenter with the adaptive range."""
    c = context.config
    return _velocity(detections, range_km, c), next_range(
        len(detections), range_km, c.n_min, c.range_step_km, c.max_range_km
    )


def r(detections, range_km, context):
    """[R]: parallel circumcenter, the range kept as it is."""
    return _velocity(detections, range_km, context.config), range_km

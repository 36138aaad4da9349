"""The paper's controllers (MODEL.md "Controllers"), in plain Python: the
same arithmetic, in the same order, as robot-agent's Rust, so that a run of
Python agents gives the same trajectory bit for bit.

Vectors are (x, y, z) tuples in km (or km/s)."""

import math
import struct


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


# The tasks' own laws (MODEL.md "Tasks"): `params` is a mapping with the
# task's `[task]` keys (spacing_km, range_ratio, ... for flocking; k,
# range_km, ... for dispersion). The same arithmetic, in the same order, as
# robot-agent's controllers/flocking.rs and controllers/dispersion.rs.


def _clamp_speed(w, max_speed_km_s):
    speed = _length(w)
    if speed > max_speed_km_s:
        k = max_speed_km_s / speed
        return (w[0] * k, w[1] * k, w[2] * k)
    return w


def _sigma_norm(n2, epsilon):
    return (math.sqrt(1.0 + epsilon * n2) - 1.0) / epsilon


def _bump(x, h):
    if x < h:
        return 1.0
    if x <= 1.0:
        return (1.0 + math.cos(math.pi * ((x - h) / (1.0 - h)))) / 2.0
    return 0.0


def flocking_velocity(detections, params, max_speed_km_s):
    """Olfati-Saber's gradient term times the gain, plus the migration
    velocity, clamped to Ms."""
    eps, a, b, h = params["epsilon"], params["a"], params["b"], params["bump_h"]
    d = params["spacing_km"]
    r = params["range_ratio"] * d
    r_alpha = _sigma_norm(r * r, eps)
    d_alpha = _sigma_norm(d * d, eps)
    c = abs(a - b) / math.sqrt(4.0 * a * b)
    u = [0.0, 0.0, 0.0]
    for det in detections:
        s = math.sqrt(1.0 + eps * (det[0] * det[0] + det[1] * det[1] + det[2] * det[2]))
        z = (s - 1.0) / eps
        y = z - d_alpha + c
        phi = ((a + b) * (y / math.sqrt(1.0 + y * y)) + (a - b)) / 2.0
        action = _bump(z / r_alpha, h) * phi
        for i in range(3):
            u[i] = u[i] + (det[i] / s) * action
    gain, m = params["gain"], params["migration_km_s"]
    return _clamp_speed(tuple(u[i] * gain + m[i] for i in range(3)), max_speed_km_s)


def flocking_decide(detections, params, max_speed_km_s, max_range_km):
    """(velocity, next range): the interaction range r = kappa * d, at most S_u."""
    r = params["range_ratio"] * params["spacing_km"]
    return flocking_velocity(detections, params, max_speed_km_s), min(r, max_range_km)


def _within(frm, detections, radius):
    return sum(
        1 for det in detections if _length((frm[0] - det[0], frm[1] - det[1], frm[2] - det[2])) <= radius
    )


def dispersion_velocity(detections, params, max_speed_km_s, dt_s, steps):
    """Springs away from the neighbours while k are within safety * range,
    the centroid of the detections while fewer; the largest step of the
    line search that keeps min(k, those close) within it."""
    if not detections:
        return (0.0, 0.0, 0.0)
    rng, k = params["range_km"], params["k"]
    safe = params["safety"] * rng
    close = _within((0.0, 0.0, 0.0), detections, safe)
    u = [0.0, 0.0, 0.0]
    if close >= k:
        for det in detections:
            d = _length(det)
            if d > 0.0 and d < rng:
                f = (d - rng) / d
                for i in range(3):
                    u[i] = u[i] + det[i] * f
    else:
        for det in detections:
            for i in range(3):
                u[i] = u[i] + det[i]
        n = float(len(detections))
        u = [u[i] / n for i in range(3)]
    gain = params["gain"]
    w = _clamp_speed((u[0] * gain, u[1] * gain, u[2] * gain), max_speed_km_s)
    keep = min(close, k)
    for i in range(steps, 0, -1):
        lam = float(i) / float(steps)
        step = ((w[0] * lam) * dt_s, (w[1] * lam) * dt_s, (w[2] * lam) * dt_s)
        if _within(step, detections, safe) >= keep:
            return (w[0] * lam, w[1] * lam, w[2] * lam)
    return (0.0, 0.0, 0.0)


def dispersion_decide(detections, params, max_speed_km_s, dt_s, steps, max_range_km):
    """(velocity, next range): the law's range, at most S_u."""
    velocity = dispersion_velocity(detections, params, max_speed_km_s, dt_s, steps)
    return velocity, min(params["range_km"], max_range_km)


# Consensus (MODEL.md "Tasks: consensus"): average consensus with
# Metropolis's weights over the radio, the same arithmetic, in the same
# order, as robot-agent's controllers/consensus.rs. A message is 16 bytes:
# the sender's value, then how many messages it heard, two little-endian
# f64s; the robot holds still at the task's radar range.

_CONSENSUS = struct.Struct("<dd")


def consensus_encode(value, heard):
    """A consensus message's 16 bytes: `value`, then `heard` (how many
    messages this robot heard this tick), little-endian f64s."""
    return _CONSENSUS.pack(value, float(heard))


def consensus_decode(payload):
    """A message's (value, count heard), or None when it is not 16 bytes
    (a message of another law, which the robot ignores)."""
    if len(payload) != _CONSENSUS.size:
        return None
    return _CONSENSUS.unpack(bytes(payload))


def consensus_update(value, heard):
    """x <- x + sum_j (x_j - x) / (1 + max(d, d_j)) over `heard`, the
    decoded messages (x_j, d_j) in their order (d: how many this robot
    heard). A sender that had heard nobody yet (d_j < 1, every robot's
    first message) and a non-finite x_j or d_j do not count."""
    d = float(len(heard))
    nxt = value
    for x, d_j in heard:
        if math.isfinite(x) and math.isfinite(d_j) and d_j >= 1.0:
            nxt += (x - value) / (1.0 + max(d, d_j))
    return nxt

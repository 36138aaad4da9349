"""A robot agent to start from: copy this file, change `decide`, and name it
in a scenario's [[agent]] (README "Write your own agent").

Each tick the radar sends this robot the noisy relative positions of the
robots within its range (no ids), and the robot answers with a velocity for
this step and the radar range for the next one."""

import math

from swarm_agent import run_agent


def decide(detections, range_km, context):
    """detections: [(x, y, z), ...] in km, relative to this robot.
    range_km: the radar range this tick was sensed with.
    context: .id, .tick, .config (the run's settings: dt_s, max_speed_km_s,
    max_range_km, ...), .setup (this robot's start).
    Returns ((vx, vy, vz) in km/s, the next range in km)."""
    config = context.config
    if not detections:
        # Alone: look further next tick, stay put.
        return (0.0, 0.0, 0.0), min(range_km * 2, config.max_range_km)
    # Head for the mean of what we see, at full speed (the world clamps to
    # max_speed_km_s anyway and counts an over-speed command).
    n = len(detections)
    mean = [sum(d[a] for d in detections) / n for a in range(3)]
    distance = math.sqrt(sum(c * c for c in mean))
    if distance == 0.0:
        return (0.0, 0.0, 0.0), range_km
    speed = min(config.max_speed_km_s, distance / config.dt_s)
    return tuple(c / distance * speed for c in mean), range_km


if __name__ == "__main__":
    run_agent(decide)

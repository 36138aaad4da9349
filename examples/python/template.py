"""A robot agent to start from: copy this file, change `decide`, and name it
in a scenario's [[agent]] (README "Write your own agent"):

    [[agent]]
    robots = ["2-10"]                    # or id = 2 for one robot
    command = ["python3", "my_agent.py"]
    params = { gain = 1.0, patience = 3 }

Each tick the radar sends this robot the noisy relative positions of the
robots within its range (no ids), and the robot answers with a velocity for
this step and the radar range for the next one."""

import math

from swarm_agent import run_agent

# State kept between ticks. One process serves every run of a campaign
# (while N stays the same), so whatever is kept here must be reset when a
# run begins: in on_run, never at import.
state = {"alone": 0}


def on_run(context):
    """Called at the start of every run, the first included, before its
    first decide: reset the state here."""
    state["alone"] = 0


def decide(detections, range_km, context):
    """detections: [(x, y, z), ...] in km, relative to this robot.
    range_km: the radar range this tick was sensed with.
    context: .id, .tick, .config (the run's settings: dt_s, max_speed_km_s,
    max_range_km, ...), .params (the [[agent]]'s params, a dict), .setup
    (this robot's start), .log(name, number) (a value of your own).
    Returns ((vx, vy, vz) in km/s, the next range in km)."""
    config = context.config
    gain = context.params.get("gain", 1.0)
    if not detections:
        # Alone for `patience` ticks in a row: look further, stay put.
        state["alone"] += 1
        if state["alone"] >= context.params.get("patience", 1):
            return (0.0, 0.0, 0.0), min(range_km * 2, config.max_range_km)
        return (0.0, 0.0, 0.0), range_km
    state["alone"] = 0
    # A value of your own, per tick, beside the ground truth: it reaches
    # agent_values.csv, the recording's /agents/ID/values and the live view.
    context.log("seen", len(detections))
    # Head for the mean of what we see (gain = 1: all the way in one tick),
    # at most max_speed_km_s (the world clamps to it anyway and counts an
    # over-speed command).
    n = len(detections)
    mean = [sum(d[a] for d in detections) / n for a in range(3)]
    distance = math.sqrt(sum(c * c for c in mean))
    if distance == 0.0:
        return (0.0, 0.0, 0.0), range_km
    speed = min(config.max_speed_km_s, gain * distance / config.dt_s)
    return tuple(c / distance * speed for c in mean), range_km


if __name__ == "__main__":
    run_agent(decide, on_run=on_run)

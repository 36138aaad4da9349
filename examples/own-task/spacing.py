"""A controller of your own (README "Your own task"): each robot keeps
`spacing_km` from its nearest neighbour, backing away when closer and
closing in when farther, at `gain` km/s per km of error. From anonymous
noisy relative positions alone, as every controller here."""

import math

from swarm_agent import run_agent


def decide(detections, range_km, context):
    if not detections:
        return (0.0, 0.0, 0.0), range_km
    spacing = context.params["spacing_km"]
    gain = context.params["gain"]
    nearest = min(detections, key=lambda d: math.sqrt(d[0] ** 2 + d[1] ** 2 + d[2] ** 2))
    distance = math.sqrt(sum(c * c for c in nearest))
    if distance == 0.0:
        return (0.0, 0.0, 0.0), range_km
    # Positive: too far, move toward it; negative: too close, move away.
    speed = gain * (distance - spacing)
    limit = context.config.max_speed_km_s
    speed = max(-limit, min(limit, speed))
    context.log("nearest_km", distance)
    return tuple(c / distance * speed for c in nearest), range_km


if __name__ == "__main__":
    run_agent(decide)

"""The flocking task's law (MODEL.md "Tasks: flocking") as a Python agent:
Olfati-Saber's alpha-lattice on the robot's own detections, the same
arithmetic as robot-agent's, so an all-Python run equals the Rust one bit
for bit. Its keys come from the scenario's [task] (`context.task`):

    [task]
    kind = "flocking"
    [[agent]]
    robots = ["1-20"]
    command = ["python3", "flocking.py"]
"""

from swarm_agent import controllers, run_agent


def decide(detections, range_km, context):
    c = context.config
    return controllers.flocking_decide(detections, context.task, c.max_speed_km_s, c.max_range_km)


if __name__ == "__main__":
    run_agent(decide)

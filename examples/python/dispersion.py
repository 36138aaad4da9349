"""The dispersion task's law (MODEL.md "Tasks: dispersion") as a Python
agent: spread out while keeping k neighbours within the safe range, the
same arithmetic as robot-agent's, so an all-Python run equals the Rust one
bit for bit. Its keys come from the scenario's [task] (`context.task`):

    [task]
    kind = "dispersion"
    [[agent]]
    robots = ["1-20"]
    command = ["python3", "dispersion.py"]
"""

from swarm_agent import controllers, run_agent


def decide(detections, range_km, context):
    c = context.config
    return controllers.dispersion_decide(
        detections, context.task, c.max_speed_km_s, c.dt_s, c.lambda_steps, c.max_range_km
    )


if __name__ == "__main__":
    run_agent(decide)

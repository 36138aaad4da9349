"""The consensus task's law (MODEL.md "Tasks: consensus") as a Python
agent: average consensus with Metropolis's weights over the radio, the
same arithmetic as robot-agent's, so an all-Python run equals the Rust one
bit for bit. Each robot starts from its setup's `task_value`, holds still
at the task's radar range, and each tick updates its value on the
messages it heard, logs it under the task's `value` name (and the count
of messages heard under `heard`) and broadcasts it with how many it heard. Its keys come from the scenario's [task]
(`context.task`); the messages need a [radio]:

    [task]
    kind = "consensus"
    [radio]
    [[agent]]
    robots = ["1-20"]
    command = ["python3", "consensus.py"]
"""

from swarm_agent import controllers, protocol, run_agent

# The value of the run being served: reset by on_run (one process serves
# every run of a campaign).
state = {"value": 0.0}


def on_run(context):
    state["value"] = context.setup.task_value


def decide(detections, range_km, context):
    heard = []
    for message in context.inbox:
        got = controllers.consensus_decode(message.payload)
        if got is not None:
            heard.append(got)
    value = controllers.consensus_update(state["value"], heard)
    state["value"] = value
    task = context.task
    context.log(task["value"], value)
    # How many messages it heard (every one, decodable or not), as robot-agent logs it.
    context.log("heard", len(context.inbox))
    try:
        context.send(controllers.consensus_encode(value, len(heard)))
    except ValueError:
        # No [radio] (or a max_bytes under 16): the message is refused and
        # the value stays, as robot-agent's.
        pass
    if context.config.controller not in (protocol.CONTROLLER_P, protocol.CONTROLLER_R):
        # A static robot (robot-agent's for an unknown code too) keeps its range.
        return (0.0, 0.0, 0.0), range_km
    return (0.0, 0.0, 0.0), task["range_km"]


if __name__ == "__main__":
    run_agent(decide, on_run=on_run)

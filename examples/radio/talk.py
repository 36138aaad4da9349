"""Robots that talk (README "Robots that talk"): a leader election by
gossip. Every robot broadcasts the smallest robot id it has heard of (its
own at first) with how far it is from the robot it heard it from, and
keeps still; it logs `leader` and `heard`. A split shows as two leaders.

Each message carries its sender's id, stamped by the medium, the tick it
was sent, its bytes, and where its sender seemed to be (`.position`, km,
relative, noisy like a detection): enough to tie it to a detection.
"""

import math

from swarm_agent import run_agent

# The leader known so far in the run being served (on_run resets it: one
# process serves every run of a campaign).
state = {"leader": 0}


def on_run(context):
    state["leader"] = context.id


def decide(detections, range_km, context):
    for message in context.inbox:
        if len(message.payload) >= 4:
            state["leader"] = min(state["leader"], int.from_bytes(message.payload[:4], "little"))
    nearest = min((math.dist((0, 0, 0), m.position) for m in context.inbox), default=0.0)
    context.log("leader", state["leader"])
    context.log("heard", len(context.inbox))
    context.log("nearest_speaker_km", nearest)
    # Four bytes of id; at most [radio] max_bytes, one message a tick.
    context.send(state["leader"].to_bytes(4, "little"))
    return (0.0, 0.0, 0.0), range_km


if __name__ == "__main__":
    run_agent(decide, on_run=on_run)

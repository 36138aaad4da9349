"""Robot agents for the swarm emulator, in Python.

A controller is one function::

    from swarm_agent import run_agent

    def decide(detections, range_km, context):
        return (0.0, 0.0, 0.0), range_km   # velocity (km/s), next range (km)

    run_agent(decide)

`context.params` holds the [[agent]]'s `params`, `context.task` the run's
task (a dict with `kind`); `run_agent(decide,
on_run=reset)` calls `reset(context)` at the start of every run. In a run
with `[radio]`, `context.inbox` holds the messages heard this tick and
`context.send(payload)` broadcasts one with this tick's command.

See PROTOCOL.md for the wire protocol underneath, and `examples/python/`.
"""

from . import controllers, protocol
from .agent import (
    AgentParamsError,
    ConnectError,
    Connection,
    Context,
    Message,
    RadioSendError,
    parse_inbox,
    read_params,
    read_radio,
    read_task,
    run_agent,
    serve,
)
from .domain import AgentArgs, AgentArgumentError, parse_args
from .protocol import PROTOCOL_VERSION

__all__ = [
    "AgentArgs",
    "AgentArgumentError",
    "AgentParamsError",
    "ConnectError",
    "Connection",
    "Context",
    "Message",
    "PROTOCOL_VERSION",
    "RadioSendError",
    "controllers",
    "parse_args",
    "parse_inbox",
    "protocol",
    "read_params",
    "read_radio",
    "read_task",
    "run_agent",
    "serve",
]

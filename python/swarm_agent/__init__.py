"""Robot agents for the swarm emulator, in Python.

A controller is one function::

    from swarm_agent import run_agent

    def decide(detections, range_km, context):
        return (0.0, 0.0, 0.0), range_km   # velocity (km/s), next range (km)

    run_agent(decide)

See PROTOCOL.md for the wire protocol underneath, and `examples/python/`.
"""

from . import controllers, protocol
from .agent import ConnectError, Connection, Context, run_agent, serve
from .domain import AgentArgs, AgentArgumentError, parse_args
from .protocol import PROTOCOL_VERSION

__all__ = [
    "AgentArgs",
    "AgentArgumentError",
    "ConnectError",
    "Connection",
    "Context",
    "PROTOCOL_VERSION",
    "controllers",
    "parse_args",
    "protocol",
    "run_agent",
    "serve",
]
